"""``govjax gvo``: a measured GVO record's movement against the threshold, and simulated against measured."""

from __future__ import annotations

from typing import Optional

from .. import defaults as D
from .options import (add_alignment_options, add_data_options, add_numerics_options,
                      add_settings_options, check_alignment_options, emit, settings_from,
                      study_from)
from .options import (GVO_FLAGS, CLIError, add_force_option, add_gvo_options, add_plant_options,
                      check_outputs, cli_words)


def _thresholds(text: Optional[str]):
    from ..analysis.gvo import DEFAULT_THRESHOLDS
    from ..data.records import DataError

    if not text:
        return DEFAULT_THRESHOLDS
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise DataError(f"--thresholds {text!r}: give numbers separated by commas, e.g. "
                        "0,1e-5,1e-4,1e-3") from None


def run(args):
    from ..analysis.gvo import compare, gvo_summary
    from ..model.plant import plant_dict
    from ..report.figures import plot_compare, plot_sweep

    check_outputs(args, images={"--plot": args.plot, "--compare-plot": args.compare_plot})
    check_alignment_options(args)
    g = read_gvo_file(args)
    res = gvo_summary(g, _thresholds(args.thresholds))
    cols, unit = g.report.get("columns", {}), g.report.get("unit", {})
    files = []
    if args.plot:
        files.append(plot_sweep(res, args.plot))
    text = (f"{res['source']}: column {cols.get('frequency')!r} read as the opening in "
            f"{unit.get('unit')} ({unit.get('how')}{': ' + unit['why'] if unit.get('why') else ''})"
            f", times from {cols.get('time')!r}\n"
            + "".join(f"warning: {cli_words(w, GVO_FLAGS)}\n" for w in g.report.get("warnings", []))
            + f"{res['samples']} samples every {res['sampling_s']:g} s "
            f"({res['duration_s'] / 3600:.2f} h, {res['segments']} segment(s)); opening "
            f"{res['mean_opening_pu'] * 100:.2f} % +- {res['std_opening_pu'] * 100:.3f} %\n"
            f"at threshold {D.PAPER_THRESHOLD_PU:g} pu: {res['at_paper_threshold']['amount']} "
            f"movements, {res['at_paper_threshold']['distance_pu']:.4f} strokes (counted at "
            f"{res['sampling_s']:g} s)\n"
            + "\n".join(f"  threshold {t:9.3g} pu: {a:8d} movements, {d:10.4f} strokes"
                        for t, a, d in zip(res["sweep"]["threshold_pu"], res["sweep"]["amount"],
                                           res["sweep"]["distance_pu"])))
    if args.data:
        study = study_from(args)
        c = compare(g, study, settings_from(args, study.plant), settle_s=args.settle,
                    jump_pu=args.jump,
                    threshold=args.threshold if args.threshold > 0 else D.PAPER_THRESHOLD_PU)
        freq = study.record
        plant = study.plant
        if args.compare_plot:
            files.append(plot_compare(c, args.compare_plot, title=freq.source))
        if not args.traces:
            c.pop("traces")
        res["compare"] = c
        res["plant"] = plant_dict(plant)
        text += (f"\nsimulated vs measured over {c['duration_s']:.0f} s from {c['start']} (the "
                 f"first {c['settle_s']:g} s of the overlap left to settle, offsets removed per "
                 f"segment between setpoint jumps): RMS "
                 f"difference {c['rms_difference_pu'] * 100:.3f} % stroke, correlation "
                 f"{c['correlation']:.2f}; movements {c['simulated']['amount']} vs "
                 f"{c['measured']['amount']}, distance {c['simulated']['distance_pu']:.4f} vs "
                 f"{c['measured']['distance_pu']:.4f} strokes")
    if files:
        res["files"] = files
        text += "\nwrote " + ", ".join(files)
    emit(args, res, text)
    return res


def register(sub, common) -> None:

    p = sub.add_parser("gvo", help="measured guide-vane opening: movement distance and amount "
                                   "against a threshold sweep (Figure 5); with --data, "
                                   "simulated against measured (Figure 4)")
    p.add_argument("file", metavar="FILE", help="measured GVO (CSV/Parquet, folder, archive)")
    g = add_gvo_options(p)
    g.add_argument("--thresholds", metavar="LIST",
                   help="thresholds [pu], comma-separated (default 0 and 1e-6..1e-2)")
    g.add_argument("--plot", metavar="PNG", help="write the threshold sweep (Figure 5) here")
    g.add_argument("--compare-plot", metavar="PNG",
                   help="with --data: write measured vs simulated GVO (Figure 4) here")
    g.add_argument("--traces", action="store_true", help="with --data: include the traces "
                                                         "in the JSON")
    add_alignment_options(g)
    add_data_options(p), add_settings_options(p), add_numerics_options(p), common(p)
    add_plant_options(p), add_force_option(p)
    p.set_defaults(func=run)


def read_gvo_file(args):
    """The measured GVO of ``govjax gvo`` and ``govjax calibrate`` (its errors name the GVO
    file's flags, not the frequency's)."""
    from ..data.gvo import read_gvo
    from ..data.records import DataError

    try:
        return read_gvo(args.file, column=args.gvo_column, time_column=args.gvo_time_column,
                        unit=args.gvo_unit, stroke=args.stroke, max_gap_s=args.gvo_max_gap,
                        start=args.gvo_start, end=args.gvo_end)
    except DataError as e:
        raise CLIError(cli_words(str(e), GVO_FLAGS)) from None
