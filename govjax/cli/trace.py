"""``govjax trace``: GVO and frequency over a window (paper Figures 4 and 8)."""

from __future__ import annotations

from .options import (CLIError, add_data_options, add_force_option, add_numerics_options,
                      add_plant_options, add_settings_options, check_outputs, emit, plant_from,
                      settings_from, study_from)
from .stability import check_linear, check_result


def register(sub, common) -> None:
    p = sub.add_parser("trace", help="GVO and frequency over a window (paper Figures 4 and 8)")
    p.add_argument("--at", type=float, default=0.0, metavar="S",
                   help="window start, seconds from the record's (or --start's) start")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="window length (default 3600 s, or up to the record's end when it is "
                        "shorter)")
    p.add_argument("--out", metavar="PNG", help="write the plot here")
    p.add_argument("--csv", metavar="CSV", help="write the traces here")
    add_data_options(p), add_settings_options(p), add_numerics_options(p), common(p)
    add_plant_options(p), add_force_option(p)
    p.set_defaults(func=run)


def run(args):
    from ..model.plant import plant_dict
    from ..report import figures as plots
    from ..report.text import period_text, settings_text

    check_outputs(args, files={"--csv": args.csv}, images={"--out": args.out})
    if not (abs(args.at) < float("inf")):
        raise CLIError(f"--at {args.at}: give the window's start in seconds from the record's "
                       "start (e.g. --at 3600)")
    plant = plant_from(args)
    p = settings_from(args, plant)
    study = study_from(args, plant=plant)
    duration = window_length(args, study)
    stability = check_linear(study, p)
    tr = study.trace(p, start_s=args.at, duration_s=duration)
    info = study.summary()
    if study.segmented:
        seg = tr["segment"]
        info["segment_used"] = (f"segment from {seg['start']} ({seg['duration_s']:g} s) of "
                                f"{len(study.segments)}; simulated from its first sample")
    res = dict(settings={k: float(v) for k, v in p._asdict().items()},
               numerics=study.numerics_info(), data=info,
               window=dict(start_s=args.at, duration_s=duration),
               plant=plant_dict(plant), stable=True,
               stability=stability, freq_std_hz=tr["freq_std_hz"])
    check_result(res)
    if args.out:
        plots.trace(tr, args.out, start=study.record.start,
                    title=f"{info['source']}; {settings_text(p)}\ndata: "
                          f"{period_text(tr['start'], duration)}")
        res["files"] = [args.out]
    if args.csv:
        plots.write_csv(tr, args.csv)
        res.setdefault("files", []).append(args.csv)
    del res["freq_std_hz"]
    emit(args, res, f"traced {duration:.0f} s from {args.at:.0f} s"
         + (f"; wrote {', '.join(res.get('files', []))}" if res.get("files") else ""))
    return res


def window_length(args, study) -> float:
    """--duration, checked against the record (which spans (n - 1) intervals from its first
    sample to its last, gaps counted): without --duration, 3600 s or up to the record's end."""
    rec = study.record
    span = study.summary()["duration_s"] if not study.segmented else (
        (rec.segments[-1].start - rec.segments[0].start).total_seconds()
        + rec.segments[-1].duration_s if rec.start is not None else study.duration_s)
    iv = rec.interval_s
    if not (args.at >= 0 and args.at < span):
        raise CLIError(f"--at {args.at:g} s: the record spans 0 to {span:g} s ({rec.n} samples "
                       f"every {iv:g} s): choose --at from 0 to below {span:g}")
    if args.duration is None:
        return min(3600.0, span - args.at)
    if not (args.duration >= iv):
        raise CLIError(f"--duration {args.duration:g}: give at least one sample interval "
                       f"({iv:g} s)")
    if args.at + args.duration > span + 1e-9:
        raise CLIError(f"the window --at {args.at:g} s + --duration {args.duration:g} s ends "
                       f"after the record, which spans 0 to {span:g} s ({rec.n} samples every "
                       f"{iv:g} s): choose --duration {span - args.at:g} or less")
    return float(args.duration)
