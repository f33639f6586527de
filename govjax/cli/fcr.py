"""``govjax fcr``: Nordic FCR-N / FCR-D prequalification checks of a setting."""

from __future__ import annotations

import argparse
import json

from .._json import jsonable
from ..analysis.fcr import PRODUCTS, assess, paper_summary
from ..model.governor import Mechanics
from ..model.turbine import HydroTurbine
from ..report.fcr_text import format_report, format_summary
from ..model.plant import plant_dict
from .options import add_plant_options, add_settings_options, plant_from, settings_from


def add_arguments(p: argparse.ArgumentParser, with_json: bool = True) -> None:
    m = Mechanics()
    add_settings_options(p)
    g = p.add_argument_group("mechanics")
    g.add_argument("--by", type=float, help=f"backlash total width By [pu] (the plant's; {m.by})")
    p.add_argument("--tw", type=float, metavar="S",
                   help="turbine water time constant Tw [s] (the plant's; 1.5; 0 = ideal turbine)")
    add_plant_options(p, has_by_tw=True)
    p.add_argument("--product", choices=sorted(PRODUCTS), default="fcr-n")
    p.add_argument("--dt", type=float, default=0.01, help="integration step of the tests [s] (0.01)")
    p.add_argument("--plot", metavar="OUT.png", help="write the Nyquist / performance / test plot")
    p.add_argument("--paper-tables", action="store_true",
                   help="instead of one setting: the paper's Table 3 settings and Table 4 filters")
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
    if args.tw is not None and not args.tw >= 0:
        raise ValueError(f"--tw {args.tw} must be >= 0 s (water time constant; 0 = ideal turbine)")
    ideal = args.tw == 0
    plant = plant_from(argparse.Namespace(**dict(vars(args), tw=None)) if ideal else args)
    mech = plant.actuator
    turbine = HydroTurbine(tw=0.0 if ideal else plant.grid.tw)
    if getattr(args, "paper_tables", False):
        rows = paper_summary(args.product, mech=mech, turbine=turbine, dt=args.dt)
        res = jsonable(dict(product=args.product, rows=rows, plant=_plant_json(plant, ideal)))
        if args.json:
            print(json.dumps(res, indent=1))
        else:
            print(format_summary(rows, args.product))
        return res
    p = settings_from(args, plant)
    rep = assess(p, args.product, mech=mech, turbine=turbine, dt=args.dt,
                 keep_series=bool(args.plot))
    res = rep.as_dict()
    res["plant"] = _plant_json(plant, ideal)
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


def _plant_json(plant, ideal_turbine: bool) -> dict:
    """The ``plant`` object; with --tw 0 the tests' turbine is ideal (Tw 0 s)."""
    d = plant_dict(plant)
    if ideal_turbine:
        d["turbine"]["tw_s"] = 0.0
        d.setdefault("overrides", {})["turbine.tw_s"] = "--tw"
    return d
