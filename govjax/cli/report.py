"""``govjax report``: one readable page of a record's results."""

from __future__ import annotations

import argparse
import shlex

from ..report.page import build_report
from .options import add_data_options, add_plant_options, emit, load_record, plant_from


def command_line(parser: argparse.ArgumentParser, args) -> str:
    """The command line that gives ``args`` (the options that differ from their defaults), for
    the report's header."""
    words = ["govjax", "report"]
    for a in parser._actions:
        if not a.option_strings or a.dest in ("help",):
            continue
        v = getattr(args, a.dest, None)
        if v == a.default or v is None:
            continue
        flag = max(a.option_strings, key=len)
        if a.nargs == 0:
            words.append(flag)
        else:
            words += [flag] + [str(x) for x in (v if isinstance(v, (list, tuple)) else [v])]
    return " ".join(shlex.quote(w) for w in words)


def run(args):
    rec = load_record(args)
    res = build_report(rec, args.out, fmt=args.format_out, quick=args.quick,
                       progress=args.progress, interp=args.input_interp, pareto=args.pareto,
                       plant=plant_from(args), recommend=not args.no_tune,
                       command=command_line(args.report_parser, args))
    emit(args, res, f"wrote {', '.join(res['files'])} in {res['elapsed_s']:.0f} s")
    return res


def register(sub, common) -> None:
    p = sub.add_parser("report", help="one self-contained page: the data, the recommended "
                                      "setting and its FCR checks, the Pareto front (interactive),"
                                      " wear, Tables 3 and 4 against the paper, spectrum, traces")
    p.add_argument("--out", metavar="DIR", default="govjax_report",
                   help="folder to write into (default govjax_report)")
    p.add_argument("--format-out", choices=["html", "md"], default="html",
                   help="one self-contained HTML page (default) or Markdown + PNG files")
    p.add_argument("--quick", action="store_true",
                   help="the first day only; the front, the recommended setting and the wear "
                        "on its first 6 h at dt 0.05 s (the report says so)")
    p.add_argument("--pareto", metavar="JSON", help="Pareto front of the tuner to include "
                                                    "(the output of govjax pareto --json)")
    p.add_argument("--no-tune", action="store_true",
                   help="leave the tuner out: no recommended setting, and a front only from "
                        "--pareto (a report in seconds instead of minutes)")
    p.add_argument("--input-interp", choices=["auto", "hold", "linear", "change-point"],
                   default="auto", help="input between samples (default auto)")
    add_data_options(p), common(p)
    add_plant_options(p)
    p.set_defaults(func=run, report_parser=p)
