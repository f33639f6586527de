"""``govjax trace``: GVO and frequency over a window (paper Figures 4 and 8)."""

from __future__ import annotations

from .options import (CLIError, add_data_options, add_numerics_options, add_settings_options, emit,
                      is_segmented, load_record, numerics_info, prepared_input, settings_from)
from .options import add_force_option, add_plant_options, check_outputs, plant_from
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
    import numpy as np

    from ..report import figures as plots
    from ..sim import drivers as simulator
    from ..paper.reproduce import settings_dict
    from ..model.plant import plant_dict, simulation_kwargs
    from ..report.text import period_text, settings_text

    check_outputs(args, files={"--csv": args.csv}, images={"--out": args.out})
    if not (abs(args.at) < float("inf")):
        raise CLIError(f"--at {args.at}: give the window's start in seconds from the record's "
                       "start (e.g. --at 3600)")
    rec = full = load_record(args)
    at = args.at
    if is_segmented(rec):
        rec, at, why = segment_at(rec, args.at, args.duration or rec.interval_s)
    df, numerics, info = prepared_input(args, rec)
    if is_segmented(full):
        info["segment_used"] = why
    plant = plant_from(args)
    p = settings_from(args, plant)
    args.duration = window_length(args, at, rec)
    stability = check_linear(p, plant, numerics.dt)
    tr = simulator.trace(df, p, start_s=at, duration_s=args.duration,
                         interval_s=rec.interval_s, numerics=numerics, **simulation_kwargs(plant))
    res = dict(settings=settings_dict(p), numerics=numerics_info(numerics, info), data=info,
               window=dict(start_s=args.at, duration_s=args.duration),
               plant=plant_dict(plant), stable=True, stability=stability)
    check_result({"freq_std_hz": float(np.std(tr["f_cl_hz"])) if np.all(np.isfinite(
        tr["f_cl_hz"])) else float("nan")})
    if args.out:
        import datetime as dt

        t0 = None if rec.start is None else rec.start + dt.timedelta(seconds=float(at))
        plots.trace(tr, args.out, start=rec.start,
                    title=f"{info['source']}; {settings_text(p)}\ndata: "
                          f"{period_text(t0, args.duration)}")
        res["files"] = [args.out]
    if args.csv:
        import pandas as pd

        pd.DataFrame(tr).to_csv(args.csv, index=False)
        res.setdefault("files", []).append(args.csv)
    emit(args, res, f"traced {args.duration:.0f} s from {args.at:.0f} s"
         + (f"; wrote {', '.join(res.get('files', []))}" if res.get("files") else ""))
    return res


def window_length(args, at_s: float, rec) -> float:
    """--duration, checked against the record (which spans (n - 1) intervals from its first
    sample to its last): without --duration, 3600 s or up to the record's end."""
    span = (rec.n - 1) * rec.interval_s
    if not (at_s >= 0 and at_s < span):
        raise CLIError(f"--at {args.at:g} s: the record spans 0 to {span:g} s ({rec.n} samples "
                       f"every {rec.interval_s:g} s): choose --at from 0 to below {span:g}")
    if args.duration is None:
        return min(3600.0, span - at_s)
    if not (args.duration >= rec.interval_s):
        raise CLIError(f"--duration {args.duration:g}: give at least one sample interval "
                       f"({rec.interval_s:g} s)")
    if at_s + args.duration > span + 1e-9:
        raise CLIError(f"the window --at {args.at:g} s + --duration {args.duration:g} s ends "
                       f"after the record, which spans 0 to {span:g} s ({rec.n} samples every "
                       f"{rec.interval_s:g} s): choose --duration {span - at_s:g} or less")
    return float(args.duration)


def segment_at(rec, at_s: float, duration_s: float):
    """(segment, window start within it [s], why) for a window [at_s, at_s + duration_s)
    given in seconds from the start of a segmented record (gaps counted)."""
    t0 = rec.start
    for s in rec.segments:
        off = 0.0 if t0 is None else (s.start - t0).total_seconds()
        if off <= at_s and at_s + duration_s <= off + (s.n - 1) * s.interval_s:
            return s, at_s - off, (f"segment from {s.start} ({s.duration_s:g} s) of "
                                   f"{len(rec.segments)}; simulated from its start")
    raise CLIError(f"the window {at_s:g} s + {duration_s:g} s does not lie inside one segment of "
                   "this record (long gaps split it: "
                   + ", ".join(f"{s.start} {s.duration_s:g} s" for s in rec.segments[:6])
                   + "): choose --at/--duration inside one")
