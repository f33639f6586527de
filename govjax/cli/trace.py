"""``govjax trace``: GVO and frequency over a window (paper Figures 4 and 8)."""

from __future__ import annotations

from ..report.text import period_text, settings_text
from .options import (CLIError, add_data_options, add_numerics_options, add_settings_options, emit,
                      is_segmented, load_record, numerics_info, prepared_input, settings_from)
from ..model.plant import simulation_kwargs
from .options import add_plant_options, plant_from


def register(sub, common) -> None:
    p = sub.add_parser("trace", help="GVO and frequency over a window (paper Figures 4 and 8)")
    p.add_argument("--at", type=float, default=0.0, metavar="S",
                   help="window start, seconds from the record's (or --start's) start")
    p.add_argument("--duration", type=float, default=3600.0, metavar="S", help="window length (3600 s)")
    p.add_argument("--out", metavar="PNG", help="write the plot here")
    p.add_argument("--csv", metavar="CSV", help="write the traces here")
    add_data_options(p), add_settings_options(p), add_numerics_options(p), common(p)
    add_plant_options(p)
    p.set_defaults(func=run)


def run(args):
    from ..report import figures as plots
    from ..sim import drivers as simulator
    from ..paper.reproduce import settings_dict
    from ..model.plant import plant_dict

    rec = load_record(args)
    at = args.at
    if is_segmented(rec):
        rec, at, why = segment_at(rec, args.at, args.duration)
    df, numerics, info = prepared_input(args, rec)
    if args.at != at:
        info["segment_used"] = why
    plant = plant_from(args)
    p = settings_from(args, plant)
    tr = simulator.trace(df, p, start_s=at, duration_s=args.duration,
                         interval_s=rec.interval_s, numerics=numerics, **simulation_kwargs(plant))
    res = dict(settings=settings_dict(p), numerics=numerics_info(numerics, info), data=info,
               window=dict(start_s=args.at, duration_s=args.duration),
               plant=plant_dict(plant))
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
