"""The optimiser: projected normalised gradient descent under constraints, in the optax idiom.

Every member of a batch minimises its own objective subject to its constraints g <= 0 in box
coordinates u in [0, 1] (docs/model.md). One step is the chain

    projected_descent  ->  per_member(optax.sgd(cosine decay))  ->  add_restoration
        ->  scale_by_member,  then  optax.apply_updates  and  projection_box(u, 0, 1)

(``constrained_descent``): the objective's gradient projected on the tangent of the constraints
that are (nearly) active and normalised; scaled by the learning-rate schedule; plus a
Gauss-Newton restoration step for the violated constraints; times each member's step scale
(halved after a blow-up of the proxy); the iterate is then projected back onto the box. The
constraint values and Jacobians at the iterate reach the transformations as the extra argument
``constraints`` (``Linearised``), the step scales as ``member_scale``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np
import optax

from ..box import project_to_box
from .constraints import stability_constraint
from .problem import Problem, progress_bar
from ...defaults import TUNE_ITERATIONS


@dataclass
class Spec:
    """What each batch member minimises: a_w wear + a_s std (relative to the defaults), subject
    to std_rel <= eps_s and wear_rel <= eps_w (inf: no bound)."""

    a_w: np.ndarray
    a_s: np.ndarray
    eps_s: np.ndarray
    eps_w: np.ndarray

    @staticmethod
    def make(n, a_w=1.0, a_s=0.0, eps_s=np.inf, eps_w=np.inf) -> "Spec":
        f = lambda v: np.broadcast_to(np.asarray(v, float), (n,)).copy()  # noqa: E731
        return Spec(f(a_w), f(a_s), f(eps_s), f(eps_w))

    def jit_args(self) -> tuple:
        """(a_w, a_s, eps_s, eps_w) as jnp arrays, an absent bound as ``BIG``."""
        return (jnp.asarray(self.a_w), jnp.asarray(self.a_s),
                jnp.asarray(np.where(np.isfinite(self.eps_s), self.eps_s, BIG)),
                jnp.asarray(np.where(np.isfinite(self.eps_w), self.eps_w, BIG)))


BIG = 1e6  # stands for "no bound" inside jit


@dataclass
class OptResult:
    u: np.ndarray
    theta: np.ndarray
    values: np.ndarray          # proxy values at the end (final temperature)
    history: list = field(default_factory=list)


class Linearised(NamedTuple):
    """The constraints of every member at the iterate (numpy)."""

    g: np.ndarray
    """Constraint values [B, C], <= 0 when met (relative units)."""
    jac: np.ndarray
    """Their derivatives d g / d u [B, C, P]."""


# ============================================================================ one member (numpy)
def _projected_direction(grad_f, g, jac_g, delta):
    """Steepest descent of f projected on the tangent of the active constraints (numpy, one
    member): d = -(grad f + J_A^T lam), lam >= 0 the least-squares multipliers of the
    constraints with g >= -delta (dropping negative ones), and the multipliers."""
    act = [c for c in range(g.size) if g[c] >= -delta[c] and np.any(jac_g[c])]
    lam = np.zeros(g.size)
    while act:
        ja = jac_g[act]
        sol, *_ = np.linalg.lstsq(ja.T, -grad_f, rcond=None)
        if np.all(sol >= 0):
            lam[act] = sol
            break
        act.pop(int(np.argmin(sol)))
    return -(grad_f + jac_g.T @ lam), lam


def _restoration(g, jac_g, delta, max_norm=0.2):
    """Least-norm Gauss-Newton step that brings the violated constraints to -delta/2."""
    v = [c for c in range(g.size) if g[c] > 0 and np.any(jac_g[c])]
    if not v:
        return np.zeros(jac_g.shape[1])
    jv = jac_g[v]
    r = -jv.T @ np.linalg.solve(jv @ jv.T + 1e-12 * np.eye(len(v)), g[v] + 0.5 * delta[v])
    n = np.linalg.norm(r)
    return r if n <= max_norm else r * (max_norm / n)


# ============================================================================ transformations
def projected_descent(deltas) -> optax.GradientTransformationExtraArgs:
    """Gradient of the objective [B, P] -> minus the unit descent direction of each member,
    projected on the tangent of its constraints within ``deltas`` of being active
    (``_projected_direction``), its components that would leave the box at a face the iterate
    (``params``) sits on dropped. Stateless."""

    def update(updates, state, params=None, *, constraints: Linearised, **_):
        grad, u = np.asarray(updates), np.asarray(params)
        direction = np.zeros_like(u)
        for i in range(u.shape[0]):
            d, _ = _projected_direction(grad[i], constraints.g[i], constraints.jac[i], deltas)
            blocked = ((u[i] <= 0.0) & (d < 0)) | ((u[i] >= 1.0) & (d > 0))
            d = np.where(blocked, 0.0, d)
            n = np.linalg.norm(d)
            direction[i] = d / n if n > 0 else 0.0
        # optax minimises: hand on minus the (normalised, projected) descent direction
        return jnp.asarray(-direction), state

    return optax.GradientTransformationExtraArgs(optax.init_empty_state, update)


def per_member(inner: optax.GradientTransformation) -> optax.GradientTransformation:
    """``inner`` applied to every member (the leading axis) separately, a state per member."""

    def init(params):
        return jax.vmap(inner.init)(jnp.asarray(params))

    def update(updates, state, params=None):
        return jax.vmap(inner.update)(updates, state)

    return optax.GradientTransformation(init, update)


def add_restoration(deltas, max_norm: float = 0.2) -> optax.GradientTransformationExtraArgs:
    """Add each member's Gauss-Newton step to its violated constraints (``_restoration``: to
    -delta/2, at most ``max_norm`` long). Stateless."""

    def update(updates, state, params=None, *, constraints: Linearised, **_):
        restore = np.zeros_like(np.asarray(params))
        for i in range(restore.shape[0]):
            restore[i] = _restoration(constraints.g[i], constraints.jac[i], deltas, max_norm)
        return np.asarray(updates) + restore, state

    return optax.GradientTransformationExtraArgs(optax.init_empty_state, update)


def scale_by_member() -> optax.GradientTransformationExtraArgs:
    """Multiply each member's update by its step scale (extra argument ``member_scale`` [B])."""

    def update(updates, state, params=None, *, member_scale, **_):
        return member_scale[:, None] * updates, state

    return optax.GradientTransformationExtraArgs(optax.init_empty_state, update)


def constrained_descent(schedule, deltas, momentum: Optional[float] = None
                        ) -> optax.GradientTransformationExtraArgs:
    """The optimiser's step (module docstring); follow it by ``project_to_box``."""
    return optax.chain(projected_descent(deltas), per_member(optax.sgd(schedule, momentum)),
                       add_restoration(deltas), scale_by_member())


# ============================================================================ the iterations
def _proxy_at(problem: Problem, u, u_prev, scale, temp, ref):
    """(theta, values, Jacobians) of the proxy at u. A member whose smooth run blew up (the
    linear checks passed but it diverged) steps back to its previous iterate with half its step
    scale (``u`` and ``scale`` changed in place)."""
    sp = problem.space
    th = np.asarray(sp.theta(jnp.asarray(u)))
    v, jac = problem.proxy(th, temp)
    bad = ~np.all(np.isfinite(v), axis=1) | ~np.all(np.isfinite(jac), axis=(1, 2))
    if np.any(bad):
        u[bad] = u_prev[bad]
        scale[bad] *= 0.5
        th = np.asarray(sp.theta(jnp.asarray(u)))
        v2, jac2 = problem.proxy(th[bad], temp)
        v[bad], jac[bad] = v2, jac2
        v = np.where(np.isfinite(v), v, ref * 10)
        jac = np.where(np.isfinite(jac), jac, 0.0)
    return th, v, jac


def _linearised(problem: Problem, u, th, v, jac, spec_args, ref):
    """(values [B, 1 + C], d/du [B, 1 + C, P]): the objective, then the constraints, the
    stability constraint last (computed outside jit, ``stability_constraint``)."""
    fns = problem.member_functions()
    vals, jacs = fns.objective(jnp.asarray(u), jnp.asarray(v), jnp.asarray(jac), jnp.asarray(th),
                               *spec_args, jnp.asarray(ref))
    vals, jacs = np.asarray(vals), np.asarray(jacs)
    (ac, ag), (dac, dag) = fns.step_matrices(jnp.asarray(u))
    ac, ag, dac, dag = (np.asarray(x) for x in (ac, ag, dac, dag))
    dt = problem.constraints.stability_dt
    sg = [stability_constraint(ac[i], dac[i], ag[i], dag[i], dt) for i in range(u.shape[0])]
    vals = np.concatenate([vals, np.array([[g for g, _ in sg]]).T], axis=1)
    jacs = np.concatenate([jacs, np.stack([d for _, d in sg])[:, None, :]], axis=1)
    return vals, jacs


class _BestFeasible:
    """Each member's best feasible iterate seen (objective and u)."""

    def __init__(self, u):
        self.obj = np.full(u.shape[0], np.inf)
        self.u = u.copy()

    def update(self, vals, u) -> None:
        feas = np.max(vals[:, 1:], axis=1) <= 0.0
        better = feas & (vals[:, 0] < self.obj)
        self.obj = np.where(better, vals[:, 0], self.obj)
        self.u[better] = u[better]

    def pick(self, u) -> np.ndarray:
        """The best feasible iterate of each member that had one, else its last."""
        return np.where(np.isfinite(self.obj)[:, None], self.u, u)


def optimise(problem: Problem, u0, spec: Spec, *, iterations: int = TUNE_ITERATIONS, lr: float = 0.1,
             lr_end: float = 0.003, delta: float = 0.003, momentum: float = 0.0,
             temperatures: Optional[tuple] = None, final_values: bool = True,
             desc: str = "optimising") -> OptResult:
    """Projected normalised gradient descent (``constrained_descent``) on the bounded
    parameterisation, every member of the batch at once.

    Per iteration the smooth proxy's values and Jacobians are computed once for the whole batch
    (temperature lowered geometrically). Each member minimises its objective (relative to the
    defaults on the proxy) subject to its constraints g <= 0 (``constraint_values`` and the
    objective bound): the descent direction is projected on the tangent of the constraints within
    ``delta`` of being active, normalised and scaled by optax's cosine-decay schedule from ``lr``
    to ``lr_end`` (in box coordinates: 0.1 is a tenth of the box); components that would leave
    the box at a bound it sits on are dropped; a violated constraint adds a Gauss-Newton
    restoration step; the iterate is projected onto the box. Penalty methods were tried first:
    with Adam, the penalty's gradient crossing the boundary swamps the objective's and the
    iterate stalls far inside the feasible set.
    """
    sp = problem.space
    u = np.array(np.atleast_2d(u0), float)
    B = u.shape[0]
    ref = problem.proxy_reference(B)
    spec_args = spec.jit_args()
    sched = optax.cosine_decay_schedule(lr, max(iterations, 1), alpha=lr_end / lr)
    tx = constrained_descent(sched, np.full(problem.member_functions().n_constraints, delta),
                             momentum or None)
    state = tx.init(u)
    t0, t1 = temperatures or (problem.proxy_spec.t_start, problem.proxy_spec.t_end)
    hist = []
    u_prev = u.copy()
    scale = np.ones(B)
    best = _BestFeasible(u)
    for k in progress_bar(range(iterations), problem.progress, f"{desc} ({B} settings)", "it"):
        temp = t0 * (t1 / t0) ** (k / max(iterations - 1, 1))
        th, v, jac = _proxy_at(problem, u, u_prev, scale, temp, ref)
        vals, jacs = _linearised(problem, u, th, v, jac, spec_args, ref)
        # keep each member's best feasible iterate of the last third (near the final
        # temperature): the last steps may leave the constraint's boundary by a step's worth
        if k >= (2 * iterations) // 3:
            best.update(vals, u)
        updates, state = tx.update(jacs[:, 0], state, u,
                                   constraints=Linearised(vals[:, 1:], jacs[:, 1:]),
                                   member_scale=scale)
        u_prev = u.copy()
        u = project_to_box(u, updates)
        hist.append(dict(iteration=k, temperature=temp, theta=th.tolist(),
                         wear_rel=problem.wear(v, ref).tolist(), std_rel=(v[:, 1] / ref[1]).tolist(),
                         violation=np.max(vals[:, 1:], axis=1).tolist()))
    u = best.pick(u)
    th = np.asarray(sp.theta(jnp.asarray(u)))
    v = None
    if final_values:  # with tangents: the compiled function of the iterations
        v, _ = problem.proxy(th, t1)
    return OptResult(u, th, v, hist)
