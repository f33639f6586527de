"""``govjax simulate``: one setting's GV movement and frequency quality (and sensitivities)."""

from __future__ import annotations

from .options import (CLIError, add_data_options, add_numerics_options, add_settings_options, emit,
                      is_segmented, load_record, numerics_from, numerics_info, prepared_input,
                      settings_from)
from .options import add_plant_options, plant_from, result_extras
from .stability import check_linear, check_result


def register(sub, common) -> None:
    p = sub.add_parser(
        "simulate", help="simulate one setting: GV movement and frequency quality",
        description="Simulate one setting over the record. JSON: distance_pu [strokes], "
                    "movements, freq_std_hz, freq_mean_hz (closed-loop mean) and "
                    "freq_mean_offset_hz (50 Hz minus that mean), duration_s (first to last "
                    "sample), measured_* (the input as simulated; see measured_reading), "
                    "stable and stability. Exit status 3 for unstable settings.")
    add_data_options(p), add_settings_options(p), add_numerics_options(p), common(p)
    add_plant_options(p)
    g = p.add_argument_group("smooth mode and sensitivities")
    g.add_argument("--mode", choices=["exact", "smooth"], default="exact",
                   help="exact (non-smooth, reproduces the paper) or smooth (differentiable)")
    g.add_argument("--temperature", type=float, default=1e-6, metavar="PU",
                   help="corner width of the smooth relaxations (1e-6 pu)")
    g.add_argument("--grad", action="store_true",
                   help="add d(distance, freq std, movements)/d(kp, ki, tf, dead_zone, "
                        "floating_dead_zone) of the smooth objectives (needs --mode smooth)")
    g.add_argument("--grad-method", choices=["forward", "reverse"], default="forward",
                   help="forward mode (memory flat in the horizon; default) or checkpointed reverse")
    g.add_argument("--wrt", default="kp,ki,tf,dead_zone,floating_dead_zone", metavar="NAMES",
                   help="with --grad: what to differentiate with respect to, comma-separated: "
                        "settings (kp, ki, bp, tf, dead_zone, floating_dead_zone) and the "
                        "plant's constants (ty, by, td servo lag, backlash, delay; tw, k "
                        "turbine; m, d grid); default the five settings")
    p.set_defaults(func=run)


def run(args):
    from ..sim import drivers as simulator
    from ..paper.reproduce import settings_dict
    from ..model.plant import plant_dict, simulation_kwargs

    plant = plant_from(args)
    p = settings_from(args, plant)
    if args.grad and args.mode != "smooth":
        raise CLIError("--grad needs --mode smooth (exact mode is not differentiable)")
    check_temperature(args)
    stability = check_linear(p, plant, numerics_from(args, "linear").dt)
    rec = load_record(args)
    df, numerics, info = prepared_input(args, rec)
    if is_segmented(rec):
        from ..sim.segments import simulate_segments

        if args.grad:
            raise CLIError("--grad needs one uninterrupted record, but long gaps split this one "
                           f"into {len(rec.segments)} segments: choose one with --start/--end")
        sr = simulate_segments(rec, p, numerics=numerics, inputs=(df, numerics.input_interp),
                               min_segment_s=args.min_segment, mode=args.mode,
                               temperature=args.temperature, progress=args.progress,
                               **simulation_kwargs(plant))
        r = sr.total
        res = sr.as_dict()
    else:
        r = simulator.simulate(df, p, interval_s=rec.interval_s, numerics=numerics,
                               mode=args.mode, temperature=args.temperature,
                               progress=args.progress, **simulation_kwargs(plant))
        res = simulator.result_dict(r)
    check_result(res)
    res.update(settings=settings_dict(p), numerics=numerics_info(numerics, info), data=info,
               mode=args.mode, stable=True, stability=stability)
    res.update(result_extras(res, args.mode, info))
    res["plant"] = plant_dict(plant)
    if args.mode == "smooth":
        res["temperature_pu"] = args.temperature
    if args.grad:
        from ..sim import sensitivity

        g = sensitivity.gradients(df, p, interval_s=rec.interval_s, numerics=numerics,
                                  temperature=args.temperature, method=args.grad_method,
                                  wrt=_wrt(args.wrt, sensitivity.UNITS),
                                  **simulation_kwargs(plant))
        res["grad"] = g["grad"]
        res["grad_units"] = g["units"]
        res["grad_method"] = g["method"]
    text = (f"GV movement distance {r.distance_pu:.3f} strokes, {r.movements:.0f} movements "
            f"(threshold {numerics.threshold} pu, GVO at {numerics.output_step} s)\n"
            f"closed-loop frequency: 50 - mean {r.freq_mean_offset_hz:.4e} Hz, "
            f"std {r.freq_std_hz:.5f} Hz (measured, as simulated: "
            f"{r.measured_mean_offset_hz:.4e} Hz, {r.measured_std_hz:.5f} Hz)\n"
            f"over {r.duration_s:.0f} s of {info['source']}; dt {numerics.dt} s, input "
            f"{info['input_interp_used']}; {args.mode} mode"
            + (f"\ninput resampled {info['resampled']}" if info.get("resampled") else "")
            + (f"\n{res['segments']['simulated']} segments simulated separately from steady "
               f"state and summed ({res['segments']['skipped']} shorter than "
               f"{args.min_segment:g} s left out)" if "segments" in res else ""))
    if args.grad:
        text += "\nsensitivities (smooth, T = %g pu):\n" % args.temperature + "\n".join(
            f"  d {o} / d {k} = {v:+.4e} {res['grad_units'][o][k]}"
            for o, gk in res["grad"].items() for k, v in gk.items())
    emit(args, res, text)
    return res


def check_temperature(args) -> None:
    """--temperature is the corner width of smooth mode: a positive finite pu value."""
    t = args.temperature
    if args.mode == "smooth" and not (t > 0 and t < 1e300):
        raise CLIError(f"--temperature {t:g}: the corner width of smooth mode must be a "
                       "positive number of pu (e.g. --temperature 1e-6)")


def _wrt(text: str, known) -> tuple:
    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    bad = [n for n in names if n not in known]
    if bad or not names:
        raise CLIError(f"--wrt {text!r}: unknown names {bad}; choose from {', '.join(known)} "
                       "(comma-separated, e.g. --wrt kp,ki,ty)")
    return names
