"""``govjax tune``: the least-wear setting under a bound on frequency std (or GV distance)."""

from __future__ import annotations

import argparse
import math

from . import options as cli
from .. import defaults as D
from .stability import check_linear


def add_tuner_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("tuning")
    g.add_argument("--params", default=",".join(D.DEFAULT_PARAMS),
                   help="parameters to tune, comma-separated, from " + ",".join(D.TUNABLE)
                        + f" (default {','.join(D.DEFAULT_PARAMS)}; bp only when asked)")
    g.add_argument("--bounds", metavar="NAME=LO:HI,...",
                   help="override parameter bounds, e.g. kp=0:5,ki=0.1:2 (defaults: "
                        + ", ".join(f"{k} {v[0]:g}:{v[1]:g}" for k, v in D.DEFAULT_BOUNDS.items())
                        + ")")
    g.add_argument("--max-response-time", type=float, metavar="S",
                   help="bound on the response time T_r of eq. (17) [s] (default: none)")
    g.add_argument("--fcr", choices=D.FCR_PRODUCTS,
                   help="keep only settings that pass this FCR product (linear Req. 8/9 in the "
                        "optimisation, confirmed by the simulated tests)")
    g.add_argument("--amount-weight", type=float, default=0.0, metavar="W",
                   help="wear objective = distance/default + W * movements/default (default 0)")
    g.add_argument("--iterations", type=_iterations, default=D.TUNE_ITERATIONS,
                   help=f"optimiser iterations (tune {D.TUNE_ITERATIONS}; pareto "
                        f"{D.PARETO_ITERATIONS}, in two phases)")
    g.add_argument("--proxy-dt", type=float, default=D.PROXY_DT_S, metavar="S",
                   help=f"integration step of the smooth proxy the optimiser uses "
                        f"({D.PROXY_DT_S:g} s)")
    g.add_argument("--proxy-days", default=f"{D.PROXY_DAYS:g}", metavar="D",
                   help="days of data in the proxy, in 6 h windows spread over the record "
                        f"('all' for everything; default {D.PROXY_DAYS:g})")
    add_wear_objective_options(g)


def add_wear_objective_options(g) -> None:
    g.add_argument("--objective", default=D.OBJECTIVES[0], metavar="distance|amount|damage:M",
                   help="the wear minimised: GV movement distance (default), the number of "
                        "movements, or the rainflow damage sum of the GVO with S-N exponent M "
                        "(e.g. damage:3; the optimiser follows a smooth proxy, results are "
                        "judged by the exact count)")
    g.add_argument("--max-minutes-outside", type=float, metavar="MIN",
                   help="keep only settings whose closed-loop frequency is outside "
                        "49.9-50.1 Hz for at most MIN minutes over the data (checked on the "
                        "exact results; default: no bound)")


MAX_HOURS = 3.0
"""A run estimated to take longer than this is refused (with the estimate and the fix)."""


def check_cost(estimate: dict, study, what: str, fix: str) -> dict:
    """Refuse a tuning whose estimate (``cost.estimated_full_simulation_equivalents``, made by
    the counter the run charges) is above ``MAX_HOURS`` at ``sim.cost.STEPS_PER_S``; returns
    the estimate with its hours."""
    from ..sim.cost import hours_of

    fse = estimate["full_simulation_equivalents"]
    hours = hours_of(fse, study.n_steps)
    if hours > MAX_HOURS:
        raise cli.CLIError(f"{what}: the tuning would take about {hours:.3g} h ({fse:.3g} full "
                           f"simulations of {study.n_steps:.3g} integration steps), above the "
                           f"{MAX_HOURS:g} h this command allows: {fix}")
    return dict(estimate, hours=hours)


def objective_from(args):
    """The wear objective of --objective (a one-line error naming the choices)."""
    from ..analysis.tuning.objective import parse_objective

    try:
        return parse_objective(args.objective)
    except ValueError as e:
        raise cli.CLIError(f"--objective: {e}") from None


def proxy_from(args):
    from ..analysis.tuning import Proxy

    days = None if str(args.proxy_days).lower() == "all" else float(args.proxy_days)
    if days is not None and not days > 0:
        raise ValueError(f"--proxy-days {args.proxy_days} must be > 0 or 'all'")
    if not (math.isfinite(args.proxy_dt) and args.proxy_dt > 0):
        raise ValueError(f"--proxy-dt {args.proxy_dt:g} must be > 0 s (e.g. 0.05)")
    return Proxy(dt=args.proxy_dt, days=days)


def problem_from_args(args, study):
    """The (Problem, start settings) that ``govjax tune`` and ``govjax pareto`` share: the
    settings options are the start and the untuned values; --params, --bounds, the
    constraints, the proxy, the amount weight and the objective as given."""
    from ..analysis.tuning import Constraints, Problem, Space, parse_bounds, parse_params

    start = cli.settings_from(args, study.plant)
    check_linear(study, start, "the start settings")
    space = Space.make(parse_params(args.params), parse_bounds(args.bounds), base=start)
    space.check_start(start)
    problem = Problem(study, space=space,
                      constraints=Constraints(args.max_response_time, args.fcr,
                                              max_minutes_outside=args.max_minutes_outside),
                      proxy=proxy_from(args), amount_weight=args.amount_weight,
                      progress=args.progress, objective=objective_from(args))
    return problem, start


def not_met(run):
    """``run()``, a tuning whose bound no setting may meet: ``InfeasibleError`` becomes exit
    status 4 with the best setting found (``options.NotMetError``)."""
    from ..analysis.tuning import InfeasibleError

    try:
        return run()
    except InfeasibleError as e:
        best = getattr(e, "best", None)
        raise cli.NotMetError(str(e), dict(feasible=False, reason=str(e), best=best,
                                           rounds=getattr(e, "rounds", None))) from None


def _iterations(v):
    """--iterations: a whole number of at least 1 (0 would return the start unchanged)."""
    try:
        n = int(v)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{v!r}: give a whole number of iterations, at least 1 "
                                         "(e.g. 40)")
    return n


def _bound_arg(v):
    if v is None:
        return None
    if str(v).lower() == "default":
        return "default"
    try:
        return float(v)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{v!r} is not a number (or 'default')") from None


def register(subparsers, common=None):
    """Add ``govjax tune`` to a CLI's sub-parsers."""
    p = subparsers.add_parser(
        "tune", help="the best setting under a bound on frequency std (or GV distance)",
        description="Minimise the GV movement distance subject to --max-freq-std (or the "
                    "frequency std subject to --max-distance); the result is re-evaluated in "
                    "exact mode on the whole data.")
    cli.add_data_options(p)
    cli.add_settings_options(p)
    cli.add_numerics_options(p)
    cli.add_plant_options(p)
    add_tuner_options(p)
    g = p.add_argument_group("the bound (one of)")
    m = g.add_mutually_exclusive_group(required=True)
    m.add_argument("--max-freq-std", type=_bound_arg, metavar="HZ",
                   help="closed-loop frequency std at most HZ ('default': the default "
                        "settings' std on the same data)")
    m.add_argument("--max-distance", type=_bound_arg, metavar="PU",
                   help="GV movement distance at most PU strokes ('default': the defaults')")
    p.add_argument("--holdout-days", type=float, metavar="D",
                   help="hold the last D days out of tuning and report the tuned and default "
                        "settings' exact figures on them")
    if common is not None:
        common(p)
    else:
        p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)
    return p


def run(args) -> dict:
    from ..analysis.tuning import split_holdout, tune, tune_cost
    from ..report.text import format_tune

    proxy_from(args)                       # --proxy-days/--proxy-dt named before reading
    study, hold = split_holdout(cli.study_from(args), args.holdout_days)
    problem, start = problem_from_args(args, study)
    est = tune_cost(problem, iterations=args.iterations, start=start, holdout=hold)
    est = check_cost(est, study, f"--iterations {args.iterations}",
                     "give fewer --iterations (default 40), a smaller --proxy-days or a "
                     "shorter period (--start/--end)")
    cli.say(args, f"tune: about {est['full_simulation_equivalents']:.3g} full simulations "
                  f"(~{est['hours'] * 3600:.0f} s at the estimate's speed)")
    res = not_met(lambda: tune(problem, max_freq_std=args.max_freq_std,
                               max_distance=args.max_distance, iterations=args.iterations,
                               holdout=hold, start=start))
    res["numerics"] = study.numerics_info()
    res["data"] = study.summary()
    res["plant"] = cli.plant_dict(study.plant)
    if hold is not None:
        res["holdout"]["data"] = hold.summary()
    cli.emit(args, res, format_tune(res))
    return res
