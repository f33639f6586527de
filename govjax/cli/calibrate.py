"""``govjax calibrate``: a unit's actuator constants (and settings) fitted to its measured GVO."""

from __future__ import annotations

import math

from .. import defaults as D
from .gvo import read_gvo_file
from .options import (CLIError, add_alignment_options, add_data_options, add_force_option,
                      add_gvo_options, add_numerics_options, add_plant_options,
                      add_settings_options, check_alignment_options, check_outputs, emit,
                      settings_from, study_from)


def _names(text: str):
    from ..data.records import DataError

    names = [x.strip().replace("-", "_") for x in (text or "").split(",") if x.strip()]
    bad = [x for x in names if x not in D.FIT_NAMES]
    if not names or bad or len(set(names)) != len(names):
        raise DataError(f"--fit {text!r}: give distinct names of {','.join(D.FIT_NAMES)} "
                        "separated by commas, e.g. ty,by,td")
    return names


def _window(text):
    from ..data.records import DataError

    if not text:
        return None
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        a, b = -1.0, 0.0
    if not (math.isfinite(a) and math.isfinite(b) and a >= 0 and b > 0):
        raise DataError(f"--plot-window {text!r}: give START,LENGTH in seconds from the first "
                        "fitted sample (START >= 0, LENGTH > 0), e.g. 0,600")
    return a, b


def calibrated_plant(plant, fitted: dict, source: str):
    """The plant with the fitted constants (actuator, settings in service) and its source."""
    act = plant.actuator._replace(**{k: v for k, v in fitted.items() if k in ("ty", "by", "td")})
    st = plant.settings._replace(**{k: v for k, v in fitted.items()
                                    if k not in ("ty", "by", "td")})
    return plant._replace(actuator=act, settings=st, source=source, overrides=())


def run(args):
    from ..analysis.calibrate import FitOptions, align, calibrate
    from ..data.records import DataError
    from ..model.plant import plant_dict, plant_to_toml

    names = _names(args.fit)
    check_outputs(args, files={"--out": args.out}, images={"--plot": args.plot})
    if not args.data:
        raise DataError("give the measured frequency of the same period with --data FREQ_FILE")
    check_alignment_options(args)
    for flag, n, default in (("--starts", args.starts, D.FIT_STARTS),
                             ("--iterations", args.iterations, D.FIT_ITERATIONS)):
        if n < 1:
            raise CLIError(f"{flag} {n} must be at least 1 (default {default})")
    _window(args.plot_window)              # named before minutes of fitting
    g = read_gvo_file(args)
    study = study_from(args)
    plant = study.plant
    params = settings_from(args, plant)
    nu = study.numerics
    data = align(g, study, settle_s=args.settle, jump_pu=args.jump)
    opt = FitOptions(starts=args.starts, iterations=args.iterations)
    res = calibrate(data, names, params, plant.actuator, nu, opt)
    traces = res.pop("traces")
    new = calibrated_plant(plant._replace(settings=params), res["fitted"],
                           f"govjax calibrate: {g.source} against {study.record.source}")
    res["plant"] = plant_dict(new)
    res["numerics"] = study.numerics_info()
    res["input_interp_used"] = study.reading.why
    files = []
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(plant_to_toml(new))
        files.append(args.out)
    if args.plot:
        from ..report.calibration import plot_calibration

        files.append(plot_calibration(dict(res, traces=traces), args.plot,
                                      _window(args.plot_window), title=g.source))
    if files:
        res["files"] = files
    text = "\n".join(
        [f"calibrated on {res['data']['fitted_s']:.0f} s from {res['data']['fitted_from']} "
         f"({res['data']['samples']} samples every {nu.output_step:g} s)"]
        + [f"  {k:>18} = {v:.5g} {res['units'][k]}  (95 %: {res['ci95'][k][0]:.4g} .. "
           f"{res['ci95'][k][1]:.4g})" for k, v in res["fitted"].items()]
        + [f"RMS residual {res['rms_residual_pu'] * 100:.4f} % of stroke (starting constants: "
           f"{res['rms_before_pu'] * 100:.4f} %); {res['cost']['simulations']} simulations in "
           f"{res['cost']['seconds']:.1f} s"]
        + [f"note: {n}" for n in res["notes"]]
        + ([f"wrote {', '.join(files)}"] if files else []))
    emit(args, res, text)
    return res




def register(sub, common) -> None:
    bounds = ", ".join(f"{k} {lo:g}-{hi:g}" for k, (lo, hi) in D.FIT_BOUNDS.items())
    p = sub.add_parser("calibrate", help="fit the unit's servo lag, backlash and delay (and "
                                         "settings) to its measured GVO by gradient; write "
                                         "the calibrated plant file")
    p.add_argument("file", metavar="GVO_FILE", help="measured GVO (CSV/Parquet, folder, "
                                                    "archive)")
    add_gvo_options(p)
    c = p.add_argument_group("calibration")
    c.add_argument("--fit", default="ty,by,td", metavar="NAMES",
                   help=f"constants to fit, comma-separated, of {','.join(D.FIT_NAMES)} (default "
                        f"ty,by,td), starting from the plant's (--plant, --ty/--by/--td, the "
                        f"settings flags); search bounds: {bounds}")
    add_alignment_options(c)
    c.add_argument("--starts", type=int, default=D.FIT_STARTS,
                   help=f"starts of the gradient search (default {D.FIT_STARTS})")
    c.add_argument("--iterations", type=int, default=D.FIT_ITERATIONS,
                   help=f"Adam steps per start (default {D.FIT_ITERATIONS})")
    c.add_argument("--out", metavar="FILE.toml", help="write the calibrated plant file here")
    c.add_argument("--plot", metavar="FILE.png",
                   help="write measured vs fitted GVO and the residual here")
    c.add_argument("--plot-window", metavar="START,LENGTH",
                   help="window of the plot [s from the first fitted sample] (default 0,600)")
    add_data_options(p), add_plant_options(p), add_settings_options(p)
    add_numerics_options(p), common(p), add_force_option(p)
    p.set_defaults(func=run)
