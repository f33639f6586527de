"""``govjax pareto``: the front of GV travel against frequency std."""

from __future__ import annotations

import json
import sys

from .. import defaults as D
from .tune import MAX_HOURS, STEPS_PER_S, add_tuner_options, problem_from_args, tuning_cost


def register(subparsers, common=None):
    """Add ``govjax pareto`` to a CLI's sub-parsers."""
    from . import options as cli

    p = subparsers.add_parser(
        "pareto", help="Pareto front of GV distance against frequency std, with the paper's "
                       "settings",
        description="Trace the trade-off between GV movement distance and closed-loop frequency "
                    "std by epsilon constraints (warm-started along the front), re-evaluate "
                    "every point exactly on the whole data, mark the paper's settings.")
    cli.add_data_options(p)
    cli.add_settings_options(p)
    cli.add_numerics_options(p)
    cli.add_plant_options(p)
    add_tuner_options(p)
    p.set_defaults(iterations=D.PARETO_ITERATIONS)
    p.add_argument("--points", type=int, default=D.PARETO_POINTS, metavar="N",
                   help=f"front points ({D.PARETO_POINTS})")
    p.add_argument("--std-max-pct", type=float, metavar="PCT",
                   help="top of the front's std range, %% of the default's (default: 120 or the "
                        "largest paper setting's std inside the bounds, +1)")
    p.add_argument("--baselines", default="", metavar="LIST",
                   help="also run these at the front's number of full simulations: random, "
                        "nsga2 (comma-separated; nsga2 needs pymoo)")
    p.add_argument("--baseline-seed", type=int, default=0,
                   help="seed of the baselines (0)")
    p.add_argument("--plot", metavar="OUT.png", help="write the front plot here")
    p.add_argument("--json", nargs="?", const="-", metavar="OUT",
                   help="write the result as JSON to OUT (no OUT or '-': print it)")
    p.add_argument("--progress", dest="progress", action="store_true",
                   default=sys.stderr.isatty(), help="show progress bars (default: on a terminal)")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    cli.add_force_option(p)
    p.set_defaults(func=run)
    return p


MAX_POINTS = 200
"""Most points of one front (they are optimised as one vmapped batch)."""
PAPER_POINTS = 16
"""Settings simulated exactly besides the front: the default and the paper's 6 + 9."""


def cost_estimate(args, n_samples: int, interval_s: float) -> dict:
    """The front's cost before running it: a proxy member per point and an exact simulation of
    each point and of the paper's settings (:func:`.tune.tuning_cost`)."""
    return tuning_cost(args, n_samples, interval_s, args.points, args.points + PAPER_POINTS)


def check_cost(args, rec) -> dict:
    """Refuse a front that would run for hours (the estimate, the cap, the fix)."""
    from .options import CLIError

    if args.points > MAX_POINTS:
        raise CLIError(f"--points {args.points}: at most {MAX_POINTS} (all points are optimised "
                       "at once, as one batch held in memory); give fewer, e.g. --points 12")
    try:
        est = cost_estimate(args, rec.n, rec.interval_s)
    except ValueError:
        return {}          # --proxy-days is checked (and named) by the tuner
    if est["hours"] > MAX_HOURS:
        raise CLIError(f"--points {args.points} with --iterations {args.iterations}: the front "
                       f"would take about {est['hours']:.3g} h ({est['steps']:.3g} integration "
                       f"steps at ~{STEPS_PER_S:.0e} steps/s), above the {MAX_HOURS:g} h this "
                       "command allows: give fewer --points (e.g. 12), fewer --iterations, a "
                       "smaller --proxy-days or a shorter period (--start/--end)")
    return est


def run(args) -> dict:
    from ..analysis.pareto import pareto
    from ..model.plant import plant_dict
    from ..report.figures import pareto_front as plot
    from ..report.text import format_front
    from . import options as cli

    if args.points < 2:
        raise ValueError(f"--points {args.points}: a front needs at least 2 points")
    cli.check_outputs(args, files={"--json": args.json}, images={"--plot": args.plot})
    rec = cli.load_record(args)
    check_cost(args, rec)
    df, numerics, info = cli.prepared_input(args, rec)
    base_names = [b.strip() for b in args.baselines.split(",") if b.strip()]
    for b in base_names:
        if b not in ("random", "nsga2"):
            raise ValueError(f"unknown baseline {b!r} in --baselines; choose random, nsga2")
    problem, start = problem_from_args(args, df, rec.interval_s, numerics)
    res = pareto(df, n_points=args.points, iterations=args.iterations, baselines=base_names,
                 std_max_rel=None if args.std_max_pct is None else args.std_max_pct / 100,
                 seed=args.baseline_seed, problem=problem, start=start)
    res["numerics"] = cli.numerics_info(numerics, info)
    res["data"] = info
    res["plant"] = plant_dict(cli.plant_from(args))
    if args.plot:
        plot(res, args.plot, title=f"Pareto front on {info['source'][:70]}")
        res["files"] = [args.plot]
    text = format_front(res)
    if args.json and args.json != "-":
        with open(args.json, "w") as fh:
            json.dump(cli.jsonable(res), fh, indent=1, allow_nan=False)
        res.setdefault("files", []).append(args.json)
        print(text + f"\nwrote {', '.join(res['files'])}")
    elif args.json == "-":
        print(json.dumps(cli.jsonable(res), indent=1, allow_nan=False))
    else:
        print(text + (f"\nwrote {', '.join(res['files'])}" if res.get("files") else ""))
    return res
