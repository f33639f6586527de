"""The baseline a Pareto front is judged by, at the same number of full simulations.

A random search in the box on the exact simulator over the whole record
(``tune.Problem.exact``); settings that fail the cheap linear checks (stability, response time,
FCR) are rejected before simulating and not counted. ``pareto.hypervolumes`` compares its
non-dominated feasible points with the front's (docs/model.md).
"""

from __future__ import annotations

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
