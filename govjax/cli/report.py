"""``govjax report``: one readable page of a record's results."""

from __future__ import annotations

import argparse
import shlex

from .. import defaults as D
from .stability import check_linear, check_tables
from .options import (CLIError, add_data_options, add_force_option, add_plant_options,
                      check_outputs, emit, study_from)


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
    from ..report.page import build_report

    check_outputs(args, dirs={"--out": (args.out, _written(args.out, args.format_out))})
    study = study_from(args)
    check_linear(study, study.plant.settings, "the plant's settings in service")
    check_tables((3, 4), study)      # the report simulates every row of both tables
    period_note = check_front_period(args.pareto, study) if args.pareto else None
    res = build_report(study, args.out, fmt=args.format_out, quick=args.quick,
                       progress=args.progress, pareto=args.pareto, recommend=not args.no_tune,
                       command=command_line(args.report_parser, args))
    if period_note:
        res["pareto_period"] = period_note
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
    p.add_argument("--input-interp", choices=D.INPUT_INTERPS, default=D.INPUT_INTERP,
                   help=f"input between samples (default {D.INPUT_INTERP})")
    add_data_options(p), common(p)
    add_plant_options(p), add_force_option(p)
    p.set_defaults(func=run, report_parser=p)


def _period(info: dict) -> str:
    return (f"{info.get('source')}, from {info.get('start')} for {info.get('duration_s'):g} s"
            if info.get("duration_s") is not None else str(info.get("source")))


def check_front_period(path: str, study) -> str:
    """The front of ``govjax pareto --json`` must have been computed on the record of this
    report (same start and length); a front that does not say (hand-made) is used and said so."""
    from ..analysis.dominance import read_front

    try:
        front = read_front(path, require_points=False)
    except ValueError as e:
        raise CLIError(f"--pareto {e}") from None
    data = front.get("data")
    if data is None:
        _has_points(path)
        return "the front's file does not say on which period it was computed (not checked)"
    here = study.summary()
    same = (data.get("start") == here["start"]
            and abs(float(data.get("duration_s") or -1) - float(here["duration_s"])) <= 1.0)
    if not same:
        raise CLIError(f"--pareto {path} was computed on {_period(data)}, but this report is on "
                       f"{_period(here)}: run govjax pareto on the same --data and "
                       "--start/--end, or leave --pareto out (the report then computes its own)")
    _has_points(path)
    return f"computed on the same period ({_period(here)})"


def _has_points(path: str) -> None:
    from ..analysis.dominance import read_front

    try:
        read_front(path)
    except ValueError as e:
        raise CLIError(f"--pareto {e}") from None


def _written(folder: str, fmt: str) -> list:
    """Names of the files a report writes into ``folder`` that could be there already."""
    import glob
    import os

    pngs = [] if fmt == "html" else [os.path.basename(f) for f in
                                     sorted(glob.glob(os.path.join(glob.escape(folder),
                                                                   "report_*.png")))]
    return [f"report.{fmt}"] + pngs
