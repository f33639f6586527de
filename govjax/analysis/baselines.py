"""The baselines a Pareto front is judged by, at the same number of full simulations.

A random search in the box and NSGA-II (pymoo, an experiments-only dependency:
``experiments/requirements.txt``), both on the exact simulator over the whole record
(``tune.Problem.exact``); settings that fail the cheap linear checks (stability, response time,
FCR) are rejected before simulating and not counted. ``pareto.hypervolumes`` compares their
non-dominated feasible points with the front's (docs/model.md).
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..model.governor import GovernorParams
from .tuning.constraints import check_constraints
from .tuning.problem import Problem


def _cheap_ok(problem: Problem, p: GovernorParams) -> bool:
    c = check_constraints(p, problem.constraints, problem.mech, problem.grid, simulated_fcr=False)
    return bool(c["feasible"])


def random_search(problem: Problem, budget: int, seed: int = 0) -> dict:
    """``budget`` exact full simulations of settings drawn uniformly in the box (log scale for
    ki); draws that fail the cheap linear checks are redrawn (not simulated, not counted)."""
    rng = np.random.default_rng(seed)
    sp = problem.space
    settings, rejected = [], 0
    while len(settings) < budget:
        p = sp.settings(sp.theta_of_frac(rng.random(sp.size)), snap=False)
        if _cheap_ok(problem, p):
            settings.append(p)
        else:
            rejected += 1
            if rejected > 100 * budget:
                break
    before = problem.counts["exact_simulations"]
    ex = problem.exact(settings, desc="random search")
    return dict(method="random search", settings=settings, exact=ex, rejected=rejected,
                simulations=problem.counts["exact_simulations"] - before, seed=seed)


def _pymoo():
    """The pymoo classes NSGA-II needs (an optional dependency)."""
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.evaluator import Evaluator
        from pymoo.core.problem import Problem as PymooProblem
        from pymoo.core.termination import NoTermination
        from pymoo.problems.static import StaticProblem
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise RuntimeError("NSGA-II needs pymoo (pip install -r experiments/requirements.txt)") \
            from e
    return NSGA2, Evaluator, PymooProblem, NoTermination, StaticProblem


def _generation(problem: Problem, X, budget_left: int, desc: str):
    """Objectives F and constraint G of one NSGA-II population ``X``: the individuals that pass
    the cheap checks are simulated while the budget lasts; the others (and those left over)
    violate the constraint. Returns (F, G, simulated settings, their exact figures)."""
    sp = problem.space
    ps = [sp.settings(sp.theta_of_frac(x), snap=False) for x in X]
    ok = [_cheap_ok(problem, p) for p in ps]
    idx = [i for i, o in enumerate(ok) if o][:budget_left]
    ex = problem.exact([ps[i] for i in idx], desc=desc)
    F = np.full((len(X), 2), 1e6)
    G = np.ones((len(X), 1))
    for i, e in zip(idx, ex):
        F[i] = np.array(problem.relative(e))
        G[i] = -1.0
    simulated = set(idx)
    for i in range(len(X)):
        if ok[i] and i not in simulated:  # out of budget: never simulated, never selected
            G[i] = 1.0
    return F, G, [ps[i] for i in idx], ex


def nsga2(problem: Problem, budget: int, seed: int = 0, pop_size: Optional[int] = None) -> dict:
    """NSGA-II (pymoo) on the exact simulator until ``budget`` full simulations are used.

    Decision variables: the position in the box (0..1, log scale for ki); objectives: relative
    wear and std; individuals that fail the cheap linear checks get a constraint violation and
    are not simulated (not counted)."""
    NSGA2, Evaluator, PymooProblem, NoTermination, StaticProblem = _pymoo()
    sp = problem.space
    pop_size = pop_size or int(min(40, max(12, budget // 8)))
    pp = PymooProblem(n_var=sp.size, n_obj=2, n_ieq_constr=1, xl=np.zeros(sp.size),
                      xu=np.ones(sp.size))
    alg = NSGA2(pop_size=pop_size)
    alg.setup(pp, termination=NoTermination(), seed=seed, verbose=False)
    settings_all, ex_all = [], []
    before = problem.counts["exact_simulations"]
    gens = 0
    while problem.counts["exact_simulations"] - before < budget:
        pop = alg.ask()
        left = budget - (problem.counts["exact_simulations"] - before)
        F, G, ps, ex = _generation(problem, pop.get("X"), left, f"NSGA-II generation {gens + 1}")
        settings_all += ps
        ex_all += ex
        Evaluator().eval(StaticProblem(pp, F=F, G=G), pop)
        alg.tell(infills=pop)
        gens += 1
    return dict(method="NSGA-II (pymoo)", settings=settings_all, exact=ex_all,
                simulations=problem.counts["exact_simulations"] - before, generations=gens,
                pop_size=pop_size, seed=seed)
