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


STEPS_PER_S = 1e7
"""Integration steps per second that the estimates of ``tune`` and ``pareto`` assume (one
setting's scan on a CPU core, measured here at ~1e7 steps/s at dt 0.01 s: a day in a second)."""
MAX_HOURS = 3.0
"""A run estimated to take longer than this is refused (with the estimate and the fix)."""
EXACT_RUNS = 4
"""Exact simulations of the whole record besides the optimisation (start, tuned, hold-out)."""


def tuning_cost(args, n_samples: int, interval_s: float, members: int, exact_runs: int) -> dict:
    """The cost of a tuning before running it (``tune``: one member; ``pareto``: a member per
    front point): the proxy's steps (every member, every iteration, value and gradient ~3
    passes) and ``exact_runs`` exact simulations of the whole record, in integration steps, and
    the time at ``STEPS_PER_S``."""
    record_s = max(n_samples - 1, 1) * interval_s
    days = None if str(args.proxy_days).lower() == "all" else float(args.proxy_days)
    proxy_s = record_s if days is None else min(record_s, days * 86400.0)
    steps = (3.0 * members * args.iterations * proxy_s / args.proxy_dt
             + exact_runs * record_s / args.dt)
    return dict(exact_simulations=exact_runs, steps=steps,
                hours=steps / STEPS_PER_S / 3600.0)


def check_tune_cost(args, n_samples: int, interval_s: float) -> None:
    """Refuse a tuning that would run for hours (:func:`tuning_cost`)."""
    est = tuning_cost(args, n_samples, interval_s, 1, EXACT_RUNS)
    steps, hours = est["steps"], est["hours"]
    if hours > MAX_HOURS:
        raise cli.CLIError(f"--iterations {args.iterations}: the tuning would take about "
                           f"{hours:.3g} h ({steps:.3g} integration steps at ~{STEPS_PER_S:.0e} "
                           f"steps/s), above the {MAX_HOURS:g} h this command allows: give fewer "
                           "--iterations (default 40), a smaller --proxy-days or a shorter "
                           "period (--start/--end)")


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


def problem_from_args(args, df, interval_s: float, numerics):
    """The (Problem, start settings) that ``govjax tune`` and ``govjax pareto`` share: the
    settings options are the start and the untuned values; --params, --bounds, the constraints,
    the proxy and the amount weight as given."""
    from ..analysis.tuning import Constraints, Problem, Space, parse_bounds, parse_params
    from ..model import governor as gv
    from ..model.plant import simulation_kwargs

    plant = cli.plant_from(args)
    start = cli.settings_from(args, plant)
    gv.validate_settings(start, plant.actuator)
    check_linear(start, plant, numerics.dt, "the start settings")
    space = Space.make(parse_params(args.params), parse_bounds(args.bounds), base=start)
    space.check_start(start)
    problem = Problem(df, interval_s=interval_s, numerics=numerics, space=space,
                      constraints=Constraints(args.max_response_time, args.fcr,
                                              max_minutes_outside=args.max_minutes_outside),
                      proxy=proxy_from(args), amount_weight=args.amount_weight,
                      progress=args.progress, objective=objective_from(args),
                      **simulation_kwargs(plant))
    return problem, start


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
    from ..analysis.tuning import split_holdout, tune
    from ..model.plant import plant_dict
    from ..report.text import format_tune

    rec = cli.load_record(args)
    proxy_from(args)                       # --proxy-days/--proxy-dt named before the estimate
    check_tune_cost(args, rec.n, rec.interval_s)
    tune_rec, hold_rec = split_holdout(rec, args.holdout_days)
    df, numerics, info = cli.prepared_input(args, tune_rec)
    hold_df = None
    if hold_rec is not None:
        hold_df, _, hold_info = cli.scan_input(args, hold_rec)
    problem, start = problem_from_args(args, df, tune_rec.interval_s, numerics)
    res = tune(df, interval_s=tune_rec.interval_s, numerics=numerics,
               max_freq_std=args.max_freq_std, max_distance=args.max_distance,
               iterations=args.iterations, holdout=hold_df, problem=problem,
               progress=args.progress, start=start)
    res["numerics"] = cli.numerics_info(numerics, info)
    res["data"] = info
    res["plant"] = plant_dict(cli.plant_from(args))
    if hold_rec is not None:
        res["holdout"]["data"] = hold_info
    cli.emit(args, res, format_tune(res))
    return res
