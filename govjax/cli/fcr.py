"""``govjax fcr``: Nordic FCR-N / FCR-D prequalification checks of a setting."""

from __future__ import annotations

import argparse
import json

from .._json import jsonable
from ..analysis.fcr import (PRODUCTS, RAMP_READINGS, REQ4_INTEGRANDS, T_FME_S, assess,
                            paper_summary)
from ..model.governor import GovernorParams, Mechanics
from ..model.turbine import HydroTurbine
from ..report.fcr_text import format_report, format_summary
from .options import add_settings_options


def add_arguments(p: argparse.ArgumentParser, with_json: bool = True) -> None:
    m = Mechanics()
    add_settings_options(p)
    g = p.add_argument_group("mechanics")
    g.add_argument("--by", type=float, default=m.by, help="backlash total width By [pu] (0.00029)")
    p.add_argument("--tw", type=float, default=1.5, metavar="S",
                   help="turbine water time constant Tw [s] (1.5; 0 = ideal turbine)")
    p.add_argument("--product", choices=sorted(PRODUCTS), default="fcr-n")
    p.add_argument("--dt", type=float, default=0.01, help="integration step of the tests [s] (0.01)")
    p.add_argument("--plot", metavar="OUT.png", help="write the Nyquist / performance / test plot")
    p.add_argument("--paper-tables", action="store_true",
                   help="instead of one setting: the paper's Table 3 settings and Table 4 filters")
    g = p.add_argument_group("test conditions and readings of the requirements")
    g.add_argument("--t-fme", type=float, default=T_FME_S, metavar="S",
                   help="frequency-measurement lag T_FME of F_FME = 1/(1 + s T_FME), applied to "
                        "Req. 8 and 9 [s] (1.0, the default for an internally injected test "
                        "signal; 0 switches it off)")
    g.add_argument("--mode-shifting", action="store_true",
                   help="FCR-D: the unit shifts modes, so Req. 8/9 also cover the 90, 150 and "
                        "300 s sine tests (run in the high-stability mode)")
    g.add_argument("--ramp-times", choices=RAMP_READINGS, default="rate",
                   help="FCR-D ramps: 'rate' generates each ramp from its rate and target "
                        "(default), 'printed' keeps the printed end times")
    g.add_argument("--req4-integrand", choices=REQ4_INTEGRANDS, default="signed",
                   help="Req. 4: integrate the signed difference dP - ref (the formula, default) "
                        "or only its positive part (the prose)")
    g.add_argument("--rated-mw", type=float, default=None, metavar="MW",
                   help="rated power of the unit [MW]: the capacity is also given in MW")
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
    if not args.tw >= 0:
        raise ValueError(f"--tw {args.tw} must be >= 0 s (water time constant; 0 = ideal turbine)")
    mech = Mechanics(by=args.by)
    turbine = HydroTurbine(tw=args.tw)
    if not args.t_fme >= 0:
        raise ValueError(f"--t-fme {args.t_fme} must be >= 0 s (0 switches the measurement lag "
                         "off)")
    if args.rated_mw is not None and not args.rated_mw > 0:
        raise ValueError(f"--rated-mw {args.rated_mw} must be > 0 MW")
    options = dict(t_fme=args.t_fme, mode_shifting=args.mode_shifting,
                   ramp_reading=args.ramp_times, req4_integrand=args.req4_integrand,
                   rated_mw=args.rated_mw)
    if getattr(args, "paper_tables", False):
        rows = paper_summary(args.product, mech=mech, turbine=turbine, dt=args.dt, **options)
        res = jsonable(dict(product=args.product, rows=rows))
        if args.json:
            print(json.dumps(res, indent=1))
        else:
            print(format_summary(rows, args.product))
        return res
    p = GovernorParams(kp=args.kp, ki=args.ki, bp=args.bp, tf=args.tf, dead_zone=args.dead_zone,
                       floating_dead_zone=args.floating_dead_zone)
    rep = assess(p, args.product, mech=mech, turbine=turbine, dt=args.dt,
                 keep_series=bool(args.plot), **options)
    res = rep.as_dict()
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
    return res

