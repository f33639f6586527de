"""``govjax pareto``: the front of GV travel against frequency std."""

from __future__ import annotations

import json
import sys

from .. import defaults as D
from .tune import add_tuner_options, check_cost, problem_from_args, proxy_from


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
                   help="also run this baseline at the front's number of full simulations: "
                        "random (a random search in the box)")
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

def run(args) -> dict:
    from ..analysis.pareto import BASELINES, pareto, pareto_cost
    from ..report.figures import pareto_front as plot
    from ..report.text import format_front
    from . import options as cli

    if args.points < 2:
        raise ValueError(f"--points {args.points}: a front needs at least 2 points")
    if args.points > MAX_POINTS:
        raise cli.CLIError(f"--points {args.points}: at most {MAX_POINTS} (all points are "
                           "optimised at once, as one batch held in memory); give fewer, e.g. "
                           "--points 12")
    cli.check_outputs(args, files={"--json": args.json}, images={"--plot": args.plot})
    base_names = [b.strip() for b in args.baselines.split(",") if b.strip()]
    for b in base_names:
        if b not in BASELINES:
            raise ValueError(f"unknown baseline {b!r} in --baselines; choose "
                             f"{', '.join(BASELINES)}")
    proxy_from(args)
    study = cli.study_from(args)
    problem, start = problem_from_args(args, study)
    est = check_cost(pareto_cost(problem, n_points=args.points, iterations=args.iterations,
                                 baselines=base_names),
                     study, f"--points {args.points} with --iterations {args.iterations}",
                     "give fewer --points (e.g. 12), fewer --iterations, a smaller "
                     "--proxy-days or a shorter period (--start/--end)")
    cli.say(args, f"pareto: about {est['full_simulation_equivalents']:.3g} full simulations "
                  f"(~{est['hours'] * 3600:.0f} s at the estimate's speed)")
    res = pareto(problem, n_points=args.points, iterations=args.iterations,
                 baselines=base_names, start=start, seed=args.baseline_seed,
                 std_max_rel=None if args.std_max_pct is None else args.std_max_pct / 100)
    res["numerics"] = study.numerics_info()
    info = res["data"] = study.summary()
    res["plant"] = cli.plant_dict(study.plant)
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
