"""``govjax spectrum``: the record's amplitude spectrum and dominant period (paper Figure 9)."""

from __future__ import annotations

from .options import (add_data_options, add_force_option, check_outputs, emit, is_segmented,
                      load_record, scan_input)


def register(sub, common) -> None:
    p = sub.add_parser("spectrum", help="single-sided amplitude spectrum (paper Figure 9)")
    p.add_argument("--out", metavar="PNG", help="write the spectrum plot here")
    add_data_options(p), common(p), add_force_option(p)
    p.set_defaults(func=run, input_interp="auto")


def run(args):
    from ..data import records as data
    from ..report import figures as plots

    check_outputs(args, images={"--out": args.out})
    rec = load_record(args)
    full = rec
    if is_segmented(rec):
        rec = rec.longest()
    df, _, info = scan_input(args, rec)
    if full is not rec:
        info["segment_used"] = (f"the longest of {len(full.segments)} segments (from "
                                f"{rec.start}, {rec.duration_s:g} s): a spectrum needs an "
                                "uninterrupted record")
    f, a = data.amplitude_spectrum(df * 50.0, rec.interval_s)
    period = data.dominant_period_s(df * 50.0, rec.interval_s)
    res = dict(dominant_period_s=period, dominant_frequency_hz=1.0 / period, data=info)
    if args.out:
        from ..report.text import period_text

        plots.spectrum(f, a, period, args.out, title=info["source"],
                       period=period_text(rec.start, rec.duration_s)
                       + (" (the longest segment)" if full is not rec else ""))
        res["files"] = [args.out]
    res["peaks"] = [dict(frequency_hz=float(fi), period_s=float(1 / fi), amplitude_hz=float(ai),
                         possible_sampling_artefact=plots.artefact_period(1 / fi) is not None)
                    for fi, ai in data.spectrum_peaks(f, a, n=5)]
    emit(args, res, f"dominant period {period:.1f} s ({1 / period:.4f} Hz)"
         + (f"; wrote {args.out}" if args.out else ""))
    return res
