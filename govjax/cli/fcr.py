"""``govjax fcr``: Nordic FCR-N / FCR-D prequalification checks of a setting.

``govjax fcr evaluate LOG... --test sine|steps|ramps`` evaluates measured test logs (CSV:
time_s, frequency_hz, power_mw or power_pu) by the same code as the simulated tests;
``govjax fcr --write-logs DIR`` writes the simulated tests in that format."""

from __future__ import annotations

import argparse
import json

from .._json import jsonable
from .. import defaults as D
from .options import (add_force_option, add_plant_options, add_settings_options, check_outputs,
                      plant_from, settings_from)


def add_arguments(p: argparse.ArgumentParser, with_json: bool = True) -> None:
    add_settings_options(p)
    g = p.add_argument_group("mechanics")
    g.add_argument("--by", type=float, help="backlash total width By [pu] (the plant's; "
                   f"{D.TABLE1_ACTUATOR['by']:g})")
    p.add_argument("--tw", type=float, metavar="S",
                   help="turbine water time constant Tw [s] (the plant's; "
                        f"{D.TABLE2_GRID['tw']:g}; 0 = ideal turbine)")
    add_plant_options(p, has_by_tw=True)
    p.add_argument("--product", choices=D.FCR_PRODUCTS, default="fcr-n")
    p.add_argument("--dt", type=float, default=D.DT_S,
                   help=f"integration step of the tests [s] ({D.DT_S:g})")
    p.add_argument("--plot", metavar="OUT.png", help="write the Nyquist / performance / test plot")
    p.add_argument("--paper-tables", action="store_true",
                   help="instead of one setting: the paper's Table 3 settings and Table 4 filters")
    g = p.add_argument_group("test conditions and readings of the requirements")
    g.add_argument("--t-fme", type=float, default=D.T_FME_S, metavar="S",
                   help="frequency-measurement lag T_FME of F_FME = 1/(1 + s T_FME), applied to "
                        "Req. 8 and 9 [s] (" + f"{D.T_FME_S:g}" + ", the default for an internally injected test "
                        "signal; 0 switches it off)")
    g.add_argument("--mode-shifting", action="store_true",
                   help="FCR-D: the unit shifts modes, so Req. 8/9 also cover the 90, 150 and "
                        "300 s sine tests (run in the high-stability mode)")
    g.add_argument("--ramp-times", choices=D.RAMP_READINGS, default=D.RAMP_READINGS[0],
                   help="FCR-D ramps: 'rate' generates each ramp from its rate and target "
                        "(default), 'printed' keeps the printed end times")
    g.add_argument("--req4-integrand", choices=D.REQ4_INTEGRANDS, default=D.REQ4_INTEGRANDS[0],
                   help="Req. 4: integrate the signed difference dP - ref (the formula, default) "
                        "or only its positive part (the prose)")
    g.add_argument("--rated-mw", type=float, default=None, metavar="MW",
                   help="rated power of the unit [MW]: the capacity is also given in MW, logs "
                        "in MW are normalised by it")
    g = p.add_argument_group("test logs")
    g.add_argument("logs", nargs="*", metavar="evaluate LOG",
                   help="'evaluate' and the CSV logs of a unit's tests (time_s, frequency_hz, "
                        "power_mw or power_pu), evaluated instead of simulated tests")
    g.add_argument("--test", choices=D.FCR_LOG_TESTS, default=None,
                   help="which test the logs hold (with evaluate): sine (several files or one), "
                        "steps (FCR-N) or ramps (FCR-D)")
    g.add_argument("--write-logs", metavar="DIR",
                   help="write the simulated tests as CSV logs into DIR")
    add_force_option(p)
    if with_json:
        p.add_argument("--json", action="store_true", help="print the result as JSON")


def register(subparsers, common=None):
    """Add ``govjax fcr`` to a CLI's sub-parsers (``common(p)`` adds shared options like --json)."""
    p = subparsers.add_parser("fcr", help="Nordic FCR-N / FCR-D prequalification check",
                              description=__doc__.split("\n\n")[0])
    add_arguments(p, with_json=common is None)
    if common is not None:
        common(p)
    p.set_defaults(func=run)
    return p


def run(args) -> dict:
    """Handler of ``govjax fcr``: returns the JSON-able result; prints JSON or a table."""
    from ..analysis.fcr import assess, paper_summary
    from ..analysis.fcr import logs as fcr_logs
    from ..report.fcr_text import format_report, format_summary

    check_outputs(args, images={"--plot": args.plot},
                  dirs={"--write-logs": (args.write_logs, _logs_there(args.write_logs))})
    if args.tw is not None and not args.tw >= 0:
        raise ValueError(f"--tw {args.tw} must be >= 0 s (water time constant; 0 = ideal turbine)")
    ideal = args.tw == 0
    plant = plant_from(argparse.Namespace(**dict(vars(args), tw=None)) if ideal else args)
    if not args.t_fme >= 0:
        raise ValueError(f"--t-fme {args.t_fme} must be >= 0 s (0 switches the measurement lag "
                         "off)")
    if args.rated_mw is not None and not args.rated_mw > 0:
        raise ValueError(f"--rated-mw {args.rated_mw} must be > 0 MW")
    if args.rated_mw is None and plant.unit.rated_mw is not None:
        args.rated_mw = float(plant.unit.rated_mw)     # the plant file's rated power
    options = dict(t_fme=args.t_fme, mode_shifting=args.mode_shifting,
                   ramp_reading=args.ramp_times, req4_integrand=args.req4_integrand,
                   rated_mw=args.rated_mw)
    if args.test is not None and not args.logs:
        raise ValueError(f"--test {args.test} names the test of measured logs: give them as "
                         "'govjax fcr evaluate LOG... --test ...', or leave --test out to simulate")
    if args.logs and (args.write_logs or getattr(args, "paper_tables", False)):
        raise ValueError(f"{'--write-logs' if args.write_logs else '--paper-tables'} simulates "
                         "the tests, evaluate reads measured logs: give one or the other")
    if args.logs:
        return _evaluate_logs(args, settings_from(args, plant).bp)
    if getattr(args, "paper_tables", False):
        rows = paper_summary(args.product, plant=plant, ideal_turbine=ideal, dt=args.dt,
                             **options)
        res = jsonable(dict(product=args.product, rows=rows, plant=_plant_json(plant, ideal)))
        if args.json:
            print(json.dumps(res, indent=1))
        else:
            print(format_summary(rows, args.product))
        return res
    p = settings_from(args, plant)
    rep = assess(p, args.product, plant=plant, ideal_turbine=ideal, dt=args.dt,
                 keep_series=bool(args.plot or args.write_logs), **options)
    res = rep.as_dict()
    res["plant"] = _plant_json(plant, ideal)
    if args.write_logs:
        res["logs"] = fcr_logs.write_simulated_logs(rep, args.write_logs, args.rated_mw)
    if args.plot:
        from ..report import fcr_figures as fcr_plots

        fcr_plots.plot_report(rep, args.plot)
        res["files"] = [args.plot]
    res = jsonable(res)
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        print(format_report(rep))
        if args.plot:
            print(f"wrote {args.plot}")
        if args.write_logs:
            print(f"wrote {len(res['logs'])} logs into {args.write_logs}")
    return res


def _evaluate_logs(args, bp: float) -> dict:
    """``govjax fcr evaluate LOG...``: the requirements of measured logs, the power normalised
    by the droop ``bp`` (``--bp``, else the plant's in-service droop)."""
    from ..analysis.fcr import logs as fcr_logs
    from ..report.fcr_text import format_log_result

    if args.logs[0] != "evaluate" or len(args.logs) < 2:
        raise ValueError("give the logs as 'govjax fcr evaluate LOG... --test sine|steps|ramps'")
    if args.test is None:
        raise ValueError("say which test the logs hold: --test sine, steps or ramps")
    res = jsonable(fcr_logs.evaluate(args.logs[1:], args.product, args.test, bp,
                                     rated_mw=args.rated_mw, t_fme=args.t_fme,
                                     reading=args.ramp_times, integrand=args.req4_integrand))
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        print(format_log_result(res))
    return res


def _logs_there(folder) -> list:
    """The simulated tests' logs (sine_T*.csv, steps.csv, ramps.csv) already in ``folder``."""
    import glob
    import os

    if not folder:
        return []
    pats = ("sine_T*.csv", "steps.csv", "ramps.csv")
    return [os.path.basename(f) for pat in pats
            for f in sorted(glob.glob(os.path.join(glob.escape(folder), pat)))]


def _plant_json(plant, ideal_turbine: bool) -> dict:
    """The ``plant`` object; with --tw 0 the tests' turbine is ideal (Tw 0 s)."""
    from ..model.plant import plant_dict

    d = plant_dict(plant)
    if ideal_turbine:
        d["turbine"]["tw_s"] = 0.0
        d.setdefault("overrides", {})["turbine.tw_s"] = "--tw"
    return d
