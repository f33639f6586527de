"""``govjax simulate``: one setting's GV movement and frequency quality (and sensitivities)."""

from __future__ import annotations

from .. import defaults as D
from .options import (CLIError, add_data_options, add_numerics_options, add_plant_options,
                      add_settings_options, emit, plant_from, settings_from, study_from)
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
    g.add_argument("--mode", choices=D.MODES, default=D.MODES[0],
                   help="exact (non-smooth, reproduces the paper) or smooth (differentiable)")
    g.add_argument("--temperature", type=float, default=D.TEMPERATURE_PU, metavar="PU",
                   help=f"corner width of the smooth relaxations ({D.TEMPERATURE_PU:g} pu)")
    g.add_argument("--grad", action="store_true",
                   help="add d(distance, freq std, movements)/d(kp, ki, tf, dead_zone, "
                        "floating_dead_zone) of the smooth objectives (needs --mode smooth)")
    g.add_argument("--grad-method", choices=D.GRAD_METHODS, default=D.GRAD_METHODS[0],
                   help="forward mode (memory flat in the horizon; default) or checkpointed reverse")
    g.add_argument("--wrt", default=",".join(D.GRAD_WRT), metavar="NAMES",
                   help="with --grad: what to differentiate with respect to, comma-separated: "
                        "settings (kp, ki, bp, tf, dead_zone, floating_dead_zone) and the "
                        "plant's constants (ty, by, td servo lag, backlash, delay; tw, k "
                        "turbine; m, d grid); default the five settings")
    add_wear_options(p)
    p.set_defaults(func=run)


_EXPONENTS = ",".join(f"{m:g}" for m in D.WEAR_EXPONENTS)


def add_wear_options(p) -> None:
    g = p.add_argument_group("fatigue (rainflow)")
    g.add_argument("--wear", action="store_true",
                   help="add rainflow cycle counts and damage sums of the GVO and of the unit's "
                        "power (reversals smaller than --threshold are ignored)")
    g.add_argument("--wear-exponents", default=_EXPONENTS, metavar="M,...",
                   help="S-N exponents m of the damage sums sum n_i r_i^m (default "
                        f"{_EXPONENTS}; "
                        "m = 1 gives half the travel)")


def wear_from(args):
    """The rainflow spec of --wear and --wear-exponents (None without --wear)."""
    if not args.wear:
        return None
    from ..sim.wear import WearSpec, parse_exponents

    try:
        ms = parse_exponents(args.wear_exponents)
    except ValueError as e:
        raise CLIError(f"--wear-exponents: {e}") from None
    return WearSpec(threshold=float(args.threshold), exponents=ms)


def _wear_text(wear: dict) -> str:
    lines = []
    for name, b in wear.items():
        dmg = ", ".join(f"m={m}: {v:.4g}" for m, v in b["damage_sum"].items())
        lines.append(f"rainflow {name}: {b['cycles']:g} cycles; damage sums {dmg}")
    return "\n".join(lines)


def run(args):
    plant = plant_from(args)
    p = settings_from(args, plant)
    if args.grad and args.mode != "smooth":
        raise CLIError("--grad needs --mode smooth (exact mode is not differentiable)")
    check_temperature(args)
    wear = wear_from(args)
    study = study_from(args, plant=plant)
    stability = check_linear(study, p)
    if (wear is not None or args.grad) and len(study.simulated) > 1:
        raise CLIError(f"{'--wear' if wear is not None else '--grad'} needs one uninterrupted "
                       f"record, but long gaps split this one into {len(study.segments)} "
                       "segments: choose one with --start/--end")
    r = study.simulate(p, mode=args.mode, temperature=args.temperature, wear=wear,
                       progress=args.progress)
    res = study.result_dict(r, p)
    check_result(res)
    res["stability"] = stability
    if args.mode == "smooth":
        res["temperature_pu"] = args.temperature
    if args.grad:
        from ..sim.sensitivity import UNITS

        g = study.gradients(p, temperature=args.temperature, method=args.grad_method,
                            wrt=_wrt(args.wrt, UNITS))
        res["grad"] = g["grad"]
        res["grad_units"] = g["units"]
        res["grad_method"] = g["method"]
    info = res["data"]
    nu = study.numerics
    text = (f"GV movement distance {r.distance_pu:.3f} strokes, {r.movements:.0f} movements "
            f"(threshold {nu.threshold} pu, GVO at {nu.output_step} s)\n"
            f"closed-loop frequency: 50 - mean {r.freq_mean_offset_hz:.4e} Hz, "
            f"std {r.freq_std_hz:.5f} Hz (measured, as simulated: "
            f"{r.measured_mean_offset_hz:.4e} Hz, {r.measured_std_hz:.5f} Hz); minutes outside "
            f"49.9-50.1 Hz {r.freq_minutes_outside_band:.1f} (measured "
            f"{r.measured_minutes_outside_band:.1f})\n"
            f"over {r.duration_s:.0f} s of {info['source']}; dt {nu.dt} s, input "
            f"{info['input_interp_used']}; {args.mode} mode"
            + (f"\ninput resampled {info['resampled']}" if info.get("resampled") else "")
            + (f"\n{res['segments']['simulated']} segments simulated separately, each from "
               f"the steady state at its first sample, and summed ({res['segments']['skipped']} "
               f"shorter than {args.min_segment:g} s left out)" if "segments" in res else ""))
    if "wear" in res:
        text += "\n" + _wear_text(res["wear"])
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
