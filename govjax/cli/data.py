"""``govjax data inspect``: what a frequency record holds and what cleaning did."""

from __future__ import annotations

from .. import defaults as D
from .options import add_reader_options, emit, read_options


def run(args):
    from ..data.inspect import summary, summary_text
    from ..data.readers import read_frequency

    src = args.files if len(args.files) > 1 else args.files[0]
    kw = read_options(args)
    rec = read_frequency(src, start=args.start, end=args.end, **kw)
    s = summary(rec)
    emit(args, s, summary_text(s))
    return s


def register(sub, common) -> None:
    p = sub.add_parser("data", help="measured frequency records: inspect what a file holds")
    dsub = p.add_subparsers(dest="data_command", required=True)
    q = dsub.add_parser("inspect", help="summary of a frequency record and of what cleaning did",
                        description="Summary of a frequency record and of what cleaning did. "
                        "span_s runs from the first sample to the end of the last (n samples "
                        "every sampling_s span n x sampling_s, gaps included); duration_s from "
                        "the first sample to the last, gaps excluded ((n - 1) x sampling_s per "
                        "segment), the duration_s that every simulating command reports.")
    q.add_argument("files", nargs="+", metavar="FILE",
                   help="file, folder, .zip/.7z archive, glob pattern, or several files")
    g = q.add_argument_group("reading")
    g.add_argument("--column", help="frequency column (wide files: one column per site)")
    g.add_argument("--unit", choices=("auto",) + D.FREQUENCY_UNITS,
                   default="auto", help="unit of the values (default: detected and reported)")
    g.add_argument("--start", help="start of the period (timestamp, or seconds from the start)")
    g.add_argument("--end", help="end of the period")
    g.add_argument("--max-gap", type=float, default=D.MAX_GAP_S, metavar="S",
                   help="interpolate gaps up to S seconds; longer ones split the record")
    g.add_argument("--allow-long-gaps", action="store_true",
                   help="interpolate longer gaps too (reported)")
    add_reader_options(g)
    q.set_defaults(resample="none")
    common(q)
    q.set_defaults(func=run, command="data inspect")
