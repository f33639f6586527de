"""``govjax spectrum``: the record's amplitude spectrum and dominant period (paper Figure 9)."""

from __future__ import annotations

from .options import add_data_options, add_force_option, check_outputs, emit, study_from


def register(sub, common) -> None:
    p = sub.add_parser("spectrum", help="single-sided amplitude spectrum (paper Figure 9)")
    p.add_argument("--out", metavar="PNG", help="write the spectrum plot here")
    add_data_options(p), common(p), add_force_option(p)
    p.set_defaults(func=run, input_interp="auto")


def run(args):
    from ..report import figures as plots
    from ..report.text import period_text

    check_outputs(args, images={"--out": args.out})
    study = study_from(args, plant=None)
    info = study.summary()
    sp = study.spectrum()
    if study.segmented:
        seg = sp["segment"]
        info["segment_used"] = (f"the longest of {len(study.segments)} segments (from "
                                f"{seg['start']}, {seg['duration_s']:g} s): a spectrum needs an "
                                "uninterrupted record")
    period = sp["dominant_period_s"]
    res = dict(dominant_period_s=period, dominant_frequency_hz=1.0 / period, data=info)
    res["peaks"] = [dict(pk, possible_sampling_artefact=plots.artefact_period(pk["period_s"])
                         is not None) for pk in sp["peaks"]]
    flagged = plots.artefact_period(period) is not None
    res["dominant_possible_sampling_artefact"] = flagged
    grid_peaks = [pk for pk in res["peaks"] if not pk["possible_sampling_artefact"]]
    if args.out:
        plots.spectrum(sp["frequency_hz"], sp["amplitude_hz"], period, args.out,
                       title=info["source"],
                       period=period_text(sp["segment"]["start"], sp["segment"]["duration_s"])
                       + (" (the longest segment)" if study.segmented else ""))
        res["files"] = [args.out]
    text = f"dominant period {period:.1f} s ({1 / period:.4f} Hz)"
    if flagged:
        text += (": possibly a sampling artefact of the publisher (whole minutes of resampling "
                 "or averaging), not the grid"
                 + (f"; the strongest peak elsewhere is at {grid_peaks[0]['period_s']:.1f} s"
                    if grid_peaks else ""))
    emit(args, res, text + (f"; wrote {args.out}" if args.out else ""))
    return res
