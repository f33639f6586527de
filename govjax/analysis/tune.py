"""The tuner's public names in one place (``from govjax.analysis import tune as T``).

The code lives in ``govjax.analysis.tuning`` (its docstring says what is optimised and how),
one module per concern; this module only re-exports it.
"""

from ..model.linear import linear_stability, response_time, spectral_radii, step_matrices
from .tuning.constraints import (MIN_DECAY_RATE, REQ1_SLACK, Constraints, check_constraints,
                                 constraint_values, stability_constraint, static_activation_loss)
from .tuning.optimiser import (BIG, Linearised, OptResult, Spec, add_restoration,
                               constrained_descent, optimise, per_member, project_to_box,
                               projected_descent, scale_by_member)
from .tuning.problem import (EXACT_BATCH, CostCounter, ExactRuns, Problem, ProxyRuns,
                             surrogate_functions)
from .tuning.proxy import Proxy, proxy_windows
from .tuning.space import (DEFAULT_BOUNDS, DEFAULT_PARAMS, LOG_SCALE, SNAP_FRACTION, START_INSIDE,
                           TUNABLE, UNITS, Space, parse_bounds, parse_params)
from .tuning.tune import InfeasibleError, describe, evaluate_on, split_holdout, tune

__all__ = [
    "linear_stability", "response_time", "spectral_radii", "step_matrices",
    "MIN_DECAY_RATE", "REQ1_SLACK", "Constraints", "check_constraints", "constraint_values",
    "stability_constraint", "static_activation_loss",
    "BIG", "Linearised", "OptResult", "Spec", "add_restoration", "constrained_descent",
    "optimise", "per_member", "project_to_box", "projected_descent", "scale_by_member",
    "EXACT_BATCH", "CostCounter", "ExactRuns", "Problem", "ProxyRuns", "surrogate_functions",
    "Proxy", "proxy_windows",
    "DEFAULT_BOUNDS", "DEFAULT_PARAMS", "LOG_SCALE", "SNAP_FRACTION", "START_INSIDE", "TUNABLE",
    "UNITS", "Space", "parse_bounds", "parse_params",
    "InfeasibleError", "describe", "evaluate_on", "split_holdout", "tune",
]
