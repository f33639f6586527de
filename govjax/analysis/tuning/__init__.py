"""The tuner: gradient-based governor settings under frequency-quality and FCR constraints.

What is optimised
-----------------
Two objectives of one setting ``GovernorParams`` (paper Section 3):

- wear: the GV movement distance [strokes = pu] of the governor driven by the measured
  frequency (optionally plus a weight times the movement amount), or instead (``Objective``,
  ``objective.py``) the movement amount or a rainflow damage sum of the GVO (docs/wear.md);
- frequency quality: the standard deviation [Hz] of the closed-loop Nordic frequency driven by
  the grid-inverse load disturbance.

``tune`` minimises one under a bound on the other (``max_freq_std`` or ``max_distance``);
``govjax.analysis.pareto`` traces the whole trade-off. Every result is re-evaluated in exact mode on the
whole record with the caller's numerics: only those exact figures are reported.

Constraints (all checked on every reported setting, and penalised during optimisation):

- bounds on every tuned parameter (``DEFAULT_BOUNDS``), kept by the parameterisation in box
  coordinates x = lo + (hi - lo) u, u in [0, 1] (log scale for ``ki``), every step projected
  back onto the box, so no iterate ever leaves its bounds. (A sigmoid map was tried first: its
  derivative vanishes at the bounds, so a filter starting near 0 could not be switched on and
  optima on a bound, such as the widest floating dead zone, were reached only slowly.);
- response time T_r of eq. (17) <= ``max_response_time`` (when given);
- closed-loop stability of the linearised discretised model (``model.linear.stability``): the
  spectral radius of the one-step Jacobian of the closed loop (governor + plant + grid) and of
  the governor's own droop loop, with the backlash and the dead zones at zero width, must be < 1;
  a setting that is not is rejected (and the report says so);
- FCR compliance (``fcr="fcr-n"`` / ``"fcr-d-up"`` / ``"fcr-d-down"``): the differentiable
  linear Req. 8 stability and (FCR-N) Req. 9 performance margins of ``govjax.analysis.fcr.fcr_margins``
  >= 0 during optimisation, and for FCR-N the static Req. 1 loss of the dead zones
  (``static_activation_loss``: the linear checks leave the dead zones' steady-state cost out, and
  a first tuning under them alone widened the floating dead zone until the simulated Req. 1
  failed); the result is confirmed by the simulated tests of ``fcr.assess``, and a result that
  fails them is refused (``InfeasibleError``).

How (the proxy)
---------------
A week at dt 0.01 s is 60 M integration steps; a forward-mode gradient of it ~10 s. The optimiser
therefore works on a *proxy*: the smooth-mode simulation (``filters``, temperature lowered
geometrically from ``Proxy.t_start`` to ``Proxy.t_end`` pu) at a coarser step (``Proxy.dt``, 0.05
s: distance and std within 0.05 % of dt 0.01 s on the measured week), on ``Proxy.days`` of the
record cut into windows of ``Proxy.window_s`` spread evenly over it, all windows and all settings
of a batch in one vmapped scan. Objectives enter relative to the default settings (Table 1) on
the same proxy, and constraints in relative terms (the relative figures carry over between
records far better than absolute ones, docs/model.md). The optimiser (``optimise``) takes
normalised steps along the gradient projected on the active constraints (least-squares
multipliers) with an optax cosine-decay schedule in the box coordinates u, plus a Gauss-Newton
restoration step when a constraint is violated, each an ``optax.GradientTransformation`` of one
``optax.chain`` (``optimiser.constrained_descent``), the iterate projected onto the box. After the exact re-evaluation a violated
bound is corrected (the proxy's bias at the solution is measured and the target moved by it)
and the optimisation warm-started again.

Cost accounting: one *full simulation* is one exact run of one setting over the whole record at
the caller's dt. A proxy evaluation with n tangents counts (1 + n) x (proxy steps / full steps)
of one (a conservative count: a forward-mode tangent costs less than a second primal pass).

Modules, by concern: ``space`` (parameters, bounds, the parameterisation), ``constraints``
(stability, response time, FCR), ``proxy`` (the vmapped smooth proxy and the exact batch),
``problem`` (a record and its runs, cost counted), ``optimiser`` (the constrained descent),
``tuner`` (the best setting under one bound). The package exports the public names.
"""

from ...model.linear import response_time, stability, step_matrices
from .constraints import (MIN_DECAY_RATE, REQ1_SLACK, Constraints, check_constraints,
                                 constraint_values, minutes_outside_check, stability_constraint,
                                 static_activation_loss)
from .objective import Objective, parse_objective
from .optimiser import (BIG, Linearised, OptResult, Spec, add_restoration,
                               constrained_descent, optimise, per_member, project_to_box,
                               projected_descent, scale_by_member)
from ...sim.cost import CostCounter
from .problem import ExactRuns, Problem, ProxyRuns, surrogate_functions
from .proxy import Proxy, proxy_windows
from .space import (DEFAULT_BOUNDS, DEFAULT_PARAMS, LOG_SCALE, SNAP_FRACTION, START_INSIDE,
                           TUNABLE, UNITS, Space, parse_bounds, parse_params)
from .tuner import (InfeasibleError, TuneJob, describe, evaluate_on, split_holdout, tune,
                    tune_cost)

__all__ = [
    "response_time", "stability", "step_matrices",
    "MIN_DECAY_RATE", "REQ1_SLACK", "Constraints", "check_constraints", "constraint_values",
    "stability_constraint", "static_activation_loss", "minutes_outside_check",
    "Objective", "parse_objective",
    "BIG", "Linearised", "OptResult", "Spec", "add_restoration", "constrained_descent",
    "optimise", "per_member", "project_to_box", "projected_descent", "scale_by_member",
    "CostCounter", "ExactRuns", "Problem", "ProxyRuns", "surrogate_functions",
    "Proxy", "proxy_windows",
    "DEFAULT_BOUNDS", "DEFAULT_PARAMS", "LOG_SCALE", "SNAP_FRACTION", "START_INSIDE", "TUNABLE",
    "UNITS", "Space", "parse_bounds", "parse_params",
    "InfeasibleError", "TuneJob", "describe", "evaluate_on", "split_holdout", "tune", "tune_cost",
]
