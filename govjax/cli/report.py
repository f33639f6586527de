"""``govjax report``: one readable page of a record's results."""

from __future__ import annotations

from .options import (add_data_options, add_force_option, add_plant_options, check_outputs, emit,
                      load_record, plant_from)


def run(args):
    from ..report.page import build_report

    check_outputs(args, dirs={"--out": (args.out, _written(args.out, args.format_out))})
    rec = load_record(args)
    res = build_report(rec, args.out, fmt=args.format_out, quick=args.quick,
                       progress=args.progress, interp=args.input_interp, pareto=args.pareto,
                       plant=plant_from(args))
    emit(args, res, f"wrote {', '.join(res['files'])} in {res['elapsed_s']:.0f} s")
    return res


def register(sub, common) -> None:
    p = sub.add_parser("report", help="one readable page: data summary, Tables 3 and 4 against "
                                      "the paper, spectrum, hour-long traces, Pareto front")
    p.add_argument("--out", metavar="DIR", default="govjax_report",
                   help="folder to write into (default govjax_report)")
    p.add_argument("--format-out", choices=["html", "md"], default="html",
                   help="one self-contained HTML page (default) or Markdown + PNG files")
    p.add_argument("--quick", action="store_true", help="the first day only")
    p.add_argument("--pareto", metavar="JSON", help="Pareto front of the tuner to include")
    p.add_argument("--input-interp", choices=["auto", "hold", "linear", "change-point"],
                   default="auto", help="input between samples (default auto)")
    add_data_options(p), common(p)
    add_plant_options(p), add_force_option(p)
    p.set_defaults(func=run)


def _written(folder: str, fmt: str) -> list:
    """Names of the files a report writes into ``folder`` that could be there already."""
    import glob
    import os

    pngs = [] if fmt == "html" else [os.path.basename(f) for f in
                                     sorted(glob.glob(os.path.join(glob.escape(folder),
                                                                   "report_*.png")))]
    return [f"report.{fmt}"] + pngs
