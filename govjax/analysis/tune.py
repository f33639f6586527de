"""The tuner: gradient-based governor settings under frequency-quality and FCR constraints.

What is optimised
-----------------
Two objectives of one setting ``GovernorParams`` (paper Section 3):

- wear: the GV movement distance [strokes = pu] of the governor driven by the measured
  frequency (optionally plus a weight times the movement amount);
- frequency quality: the standard deviation [Hz] of the closed-loop Nordic frequency driven by
  the grid-inverse load disturbance.

``tune`` minimises one under a bound on the other (``max_freq_std`` or ``max_distance``);
``govjax.pareto`` traces the whole trade-off. Every result is re-evaluated in exact mode on the
whole record with the caller's numerics: only those exact figures are reported.

Constraints (all checked on every reported setting, and penalised during optimisation):

- bounds on every tuned parameter (``DEFAULT_BOUNDS``), kept by the parameterisation in box
  coordinates x = lo + (hi - lo) u, u in [0, 1] (log scale for ``ki``), every step projected
  back onto the box, so no iterate ever leaves its bounds. (A sigmoid map was tried first: its
  derivative vanishes at the bounds, so a filter starting near 0 could not be switched on and
  optima on a bound, such as the widest floating dead zone, were reached only slowly.);
- response time T_r of eq. (17) <= ``max_response_time`` (when given);
- closed-loop stability of the linearised discretised model (``linear_stability``): the
  spectral radius of the one-step Jacobian of the closed loop (governor + plant + grid) and of
  the governor's own droop loop, with the backlash and the dead zones at zero width, must be < 1;
  a setting that is not is rejected (and the report says so);
- FCR compliance (``fcr="fcr-n"`` / ``"fcr-d-up"`` / ``"fcr-d-down"``): the differentiable
  linear Req. 8 stability and (FCR-N) Req. 9 performance margins of ``govjax.fcr.fcr_margins``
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
multipliers) with an optax cosine-decay schedule in the unconstrained u, plus a Gauss-Newton
restoration step when a constraint is violated. After the exact re-evaluation a violated
bound is corrected (the proxy's bias at the solution is measured and the target moved by it)
and the optimisation warm-started again.

Cost accounting: one *full simulation* is one exact run of one setting over the whole record at
the caller's dt. A proxy evaluation with n tangents counts (1 + n) x (proxy steps / full steps)
of one (a conservative count: a forward-mode tangent costs less than a second primal pass).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field, replace
from functools import partial
from typing import Optional, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import optax

from ..model import governor as gv
from ..model.governor import GovernorParams, Mechanics
from ..model.grid import GridParams
from ..model.linear import linear_stability, response_time, spectral_radii, step_matrices  # noqa: F401
from ..sim.scan import Numerics, make_config, simulate_traced

TUNABLE = ("kp", "ki", "tf", "dead_zone", "floating_dead_zone", "bp")
"""Parameters the tuner can change (``bp`` only when asked: it sets the regulating strength)."""
DEFAULT_PARAMS = ("kp", "ki", "tf", "floating_dead_zone")
DEFAULT_BOUNDS = {
    "kp": (0.0, 10.0),
    "ki": (0.05, 5.0),
    "tf": (0.0, 5.0),
    "dead_zone": (0.0, 0.0005),
    "floating_dead_zone": (0.0, 0.001),
    "bp": (0.02, 0.08),
}
"""Default box [lo, hi] of each parameter, in its own units (``UNITS``)."""
LOG_SCALE = ("ki",)
"""Parameters searched on a log scale (positive, spanning decades)."""
UNITS = {"kp": "pu/pu", "ki": "1/s", "tf": "s", "dead_zone": "pu", "floating_dead_zone": "pu",
         "bp": "pu/pu"}
START_INSIDE = 0.01
"""A start on a bound is moved this fraction of the box inside: at Tf = 0 the discretised filter's
derivative is 0 (exp(-dt/Tf) is flat there), so a filter started exactly off would stay off."""
SNAP_FRACTION = 0.015
"""Final widths / Tf closer than this fraction of their box to 0 are set to exactly 0 (off) before
the exact evaluation: a start on 0 begins ``START_INSIDE`` of the box inside, where these
parameters' gradients are nearly flat (d exp(-dt/Tf)/dTf -> 0 as Tf -> 0), so an optimiser that
found no use for the filter leaves it there; 1.5 % of the default boxes is Tf 0.075 s, a floating
dead zone of 1.5e-5 pu (0.75 mHz), a dead zone of 7.5e-6 pu: negligible effects, reported as
off."""
MIN_DECAY_RATE = 1e-3
"""Stability margin used in optimisation: the slowest linear mode must decay at >= 1e-3 1/s
(time constant <= 1000 s); the reported ``stable`` flag is spectral radius < 1."""
OUTPUTS = ("distance_pu", "freq_std_hz", "movements")


# ============================================================================ parameters and bounds
def parse_params(text) -> tuple:
    """``"kp,ki,tf,floating_dead_zone"`` (or a sequence) -> validated tuple of names."""
    if text is None:
        return DEFAULT_PARAMS
    names = [s.strip() for s in (text.split(",") if isinstance(text, str) else text)]
    names = [n.replace("-", "_") for n in names if n]
    if not names:
        raise ValueError("--params is empty; choose from " + ",".join(TUNABLE))
    bad = [n for n in names if n not in TUNABLE]
    if bad:
        raise ValueError(f"unknown parameter name(s) {', '.join(map(repr, bad))}; the tuner can "
                         f"change {', '.join(TUNABLE)}")
    if len(set(names)) != len(names):
        raise ValueError(f"--params lists a parameter twice: {','.join(names)}")
    return tuple(names)


def parse_bounds(text) -> dict:
    """``"kp=0:5,ki=0.1:2"`` -> {name: (lo, hi)} (names validated; merged over the defaults)."""
    out = {}
    if not text:
        return out
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        try:
            name, rng = item.split("=")
            lo, hi = rng.split(":")
            name = name.strip().replace("-", "_")
            lo, hi = float(lo), float(hi)
        except ValueError:
            raise ValueError(f"cannot read bound {item!r}: write NAME=LO:HI, e.g. kp=0:5") from None
        if name not in TUNABLE:
            raise ValueError(f"unknown parameter name {name!r} in --bounds; choose from "
                             + ", ".join(TUNABLE))
        out[name] = (lo, hi)
    return out


@dataclass(frozen=True)
class Space:
    """The tuned parameters, their box and the bounded parameterisation x(u).

    Box coordinates u in [0, 1]: x = lo + (hi - lo) u on a linear scale, exp(log lo + log(hi/lo) u)
    on a log scale; the optimiser projects u onto [0, 1] after every step. Untuned parameters
    stay at ``base``.
    """

    names: tuple
    lo: tuple
    hi: tuple
    log: tuple
    base: GovernorParams = GovernorParams()

    @staticmethod
    def make(names=DEFAULT_PARAMS, bounds: Optional[dict] = None,
             base: GovernorParams = GovernorParams()) -> "Space":
        names = parse_params(names)
        b = dict(DEFAULT_BOUNDS)
        for k, v in (bounds or {}).items():
            if k not in TUNABLE:
                raise ValueError(f"unknown parameter name {k!r} in bounds; choose from "
                                 + ", ".join(TUNABLE))
            b[k] = (float(v[0]), float(v[1]))
        lo, hi, log = [], [], []
        for k in names:
            l, h = b[k]
            if not (math.isfinite(l) and math.isfinite(h) and l < h):
                raise ValueError(f"bounds of {k} must be finite with lo < hi, got {l}:{h}")
            if k in ("ki", "bp") and l <= 0:
                raise ValueError(f"the lower bound of {k} must be > 0 (got {l})")
            if k in ("kp", "tf", "dead_zone", "floating_dead_zone") and l < 0:
                raise ValueError(f"the lower bound of {k} must be >= 0 (got {l})")
            if k in ("dead_zone", "floating_dead_zone") and h > 0.01:
                raise ValueError(f"the upper bound of {k}, {h} pu, is {h * 50:g} Hz: widths are in "
                                 "pu of 50 Hz (0.0001 pu = 5 mHz)")
            lo.append(l), hi.append(h), log.append(k in LOG_SCALE and l > 0)
        return Space(names, tuple(lo), tuple(hi), tuple(log), base)

    @property
    def size(self) -> int:
        return len(self.names)

    def check_start(self, p: GovernorParams) -> None:
        bad = []
        for k, l, h in zip(self.names, self.lo, self.hi):
            v = float(getattr(p, k))
            if not (l <= v <= h):
                bad.append(f"{k} = {v:g} is outside its bounds {l:g}:{h:g}")
        if bad:
            raise ValueError("the bounds exclude the start: " + "; ".join(bad)
                             + " (widen --bounds or choose another start)")

    def theta_of(self, p: GovernorParams) -> np.ndarray:
        return np.array([float(getattr(p, k)) for k in self.names])

    def frac_of_theta(self, theta):
        theta = np.asarray(theta, float)
        out = np.empty_like(theta)
        for i, (l, h, lg) in enumerate(zip(self.lo, self.hi, self.log)):
            x = theta[..., i]
            out[..., i] = (np.log(x / l) / np.log(h / l)) if lg else (x - l) / (h - l)
        return out

    def u_of_theta(self, theta) -> np.ndarray:
        """Box coordinates of theta, a start on a bound moved ``START_INSIDE`` inside."""
        return np.clip(self.frac_of_theta(theta), START_INSIDE, 1.0 - START_INSIDE)

    def theta(self, u):
        """Physical parameters x(u) (jnp; the last axis is the parameter; u in [0, 1])."""
        cols = []
        for i, (l, h, lg) in enumerate(zip(self.lo, self.hi, self.log)):
            if lg:
                cols.append(jnp.exp(math.log(l) + math.log(h / l) * u[..., i]))
            else:
                cols.append(l + (h - l) * u[..., i])
        return jnp.stack(cols, axis=-1)

    def centre(self) -> np.ndarray:
        """Box coordinates of the middle of the box (a second start, away from the defaults)."""
        return np.full(self.size, 0.5)

    def params(self, theta) -> GovernorParams:
        """GovernorParams (jnp) with the tuned entries from ``theta`` (last axis)."""
        theta = jnp.asarray(theta)
        vals = {k: jnp.asarray(float(v)) for k, v in self.base._asdict().items()}
        for i, k in enumerate(self.names):
            vals[k] = theta[..., i]
        shape = theta.shape[:-1]
        return GovernorParams(**{k: jnp.broadcast_to(v, shape) for k, v in vals.items()})

    def settings(self, theta, snap: bool = True) -> GovernorParams:
        """Plain-float GovernorParams of one theta; tiny filter values snapped to exactly 0."""
        d = {k: float(v) for k, v in self.base._asdict().items()}
        for i, k in enumerate(self.names):
            v = float(theta[i])
            l, h = self.lo[i], self.hi[i]
            if snap and k in ("tf", "dead_zone", "floating_dead_zone") and l == 0.0 \
                    and v < SNAP_FRACTION * h:
                v = 0.0
            d[k] = min(max(v, l), h)
        return GovernorParams(**d)

    def as_dict(self) -> dict:
        return {k: dict(lo=l, hi=h, scale="log" if lg else "linear", unit=UNITS[k])
                for k, l, h, lg in zip(self.names, self.lo, self.hi, self.log)}


# ============================================================================ stability










def stability_constraint(a_closed, da_closed, a_gov, da_gov, dt: float):
    """Stability constraint g (<= 0: the slowest mode decays at >= ``MIN_DECAY_RATE``) and dg/du
    from the step matrices and their derivatives [n, n, P] (numpy, one member).

    The dominant eigenvalue's derivative is (V^-1 dA V)_kk (V the eigenvectors), which avoids
    differentiating an eigen-decomposition inside jit (slow to compile and to run on CPU)."""
    best = None
    for a, da in ((a_closed, da_closed), (a_gov, da_gov)):
        lam, v = np.linalg.eig(a)
        k = int(np.argmax(np.abs(lam)))
        rho = float(np.abs(lam[k]))
        if best is None or rho > best[0]:
            vinv = np.linalg.inv(v)
            dlam = np.einsum("i,ijp,j->p", vinv[k], da, v[:, k])
            drho = np.real(np.conj(lam[k]) * dlam) / max(rho, 1e-300)
            best = (rho, drho)
    rho, drho = best
    rate = -math.log(max(rho, 1e-300)) / dt
    drate = -drho / (max(rho, 1e-300) * dt)
    return (MIN_DECAY_RATE - rate) / MIN_DECAY_RATE * 0.1, -drate / MIN_DECAY_RATE * 0.1




# ============================================================================ constraints
@dataclass(frozen=True)
class Constraints:
    """Constraints besides the parameter box (and the objective bound of the problem)."""

    max_response_time: Optional[float] = None
    """T_r of eq. (17) at most this [s]; None: no bound."""
    fcr: Optional[str] = None
    """FCR product the settings must pass (``fcr-n``, ``fcr-d-up``, ``fcr-d-down``) or None."""
    stability_dt: float = 0.01
    """Integration step of the linearisation for the stability check [s]."""
    fcr_temperature: float = 0.01
    """Smooth minimum over frequency of the FCR margins during optimisation."""
    fcr_margin: float = 0.01
    """Target margin of the linear FCR checks during optimisation (>= 0 passes)."""
    confirm_fcr: bool = True
    """Confirm FCR compliance of every result by the simulated tests (``fcr.assess``)."""

    def as_dict(self) -> dict:
        return dict(max_response_time_s=self.max_response_time, fcr=self.fcr,
                    stability=f"spectral radius < 1 of the one-step Jacobian at dt "
                              f"{self.stability_dt} s (backlash and dead zones at zero width)")

    def validate(self):
        if self.max_response_time is not None and not self.max_response_time > 0:
            raise ValueError(f"max response time {self.max_response_time} must be > 0 s")
        if self.fcr is not None:
            from ..analysis import fcr as fcr_mod

            fcr_mod.product(self.fcr)


def constraint_values(p: GovernorParams, cons: Constraints, mech: Mechanics = Mechanics(),
                      grid: GridParams = GridParams(), smooth: bool = True,
                      stability: bool = True) -> dict:
    """Constraint functions g (jnp), each <= 0 when satisfied, in comparable (relative) units.

    ``stability=False`` leaves the stability constraint out (the optimiser computes it and its
    gradient outside jit, ``stability_constraint``)."""
    out = {}
    if stability:
        rc, rg = spectral_radii(p, cons.stability_dt, mech, grid)
        rate = -jnp.log(jnp.maximum(rc, rg)) / cons.stability_dt
        out["stability"] = (MIN_DECAY_RATE - rate) / MIN_DECAY_RATE * 0.1
    if cons.max_response_time is not None:
        out["response_time"] = response_time(p.kp, p.ki, p.bp) / cons.max_response_time - 1.0
    if cons.fcr is not None:
        from ..analysis import fcr as fcr_mod

        m = fcr_mod.fcr_margins(p, cons.fcr, mech=mech,
                                temperature=cons.fcr_temperature if smooth else None)
        out["fcr_stability"] = cons.fcr_margin - m.stability
        if m.performance is not None:
            out["fcr_performance"] = cons.fcr_margin - m.performance
        if cons.fcr == "fcr-n":
            out["fcr_activation"] = static_activation_loss(p) / (0.9 * REQ1_SLACK) - 1.0
    return out


REQ1_SLACK = 0.05
"""FCR-N Req. 1: the stationary activation at 49.9 Hz may fall 5 % short of the theoretical."""


def static_activation_loss(p: GovernorParams):
    """Fraction of the theoretical stationary FCR-N activation at 49.9 Hz lost to the dead zones
    in Req. 1's step sequence: the dead zone takes its half width off the 0.1 Hz step, and the
    floating dead zone, left at the top of its band by the 49.95 Hz pre-step, its whole band
    (the PI with droop is exact in steady state). Req. 1 allows 5 %."""
    step = 0.1 / 50.0
    return (p.dead_zone + p.floating_dead_zone) / step


def _fcr_margins(p, prod, mech):
    from ..analysis import fcr as fcr_mod

    return fcr_mod.fcr_margins(p, prod, mech=mech)


_fcr_margins_jit = jax.jit(_fcr_margins, static_argnames=("prod", "mech"))


def check_constraints(p: GovernorParams, cons: Constraints, mech: Mechanics = Mechanics(),
                      grid: GridParams = GridParams(), simulated_fcr: Optional[bool] = None) -> dict:
    """Every constraint of one setting, as reported (plain values; no smoothing, no margins)."""
    st = linear_stability(p, cons.stability_dt, mech, grid)
    tr = float(response_time(p.kp, p.ki, p.bp))
    res = dict(stability=st, response_time_s=tr,
               response_time_ok=cons.max_response_time is None or tr <= cons.max_response_time)
    ok = st["stable"] and res["response_time_ok"]
    if cons.fcr is not None:
        from ..analysis import fcr as fcr_mod

        m = _fcr_margins_jit(GovernorParams(*[jnp.asarray(float(v)) for v in p]),
                             prod=cons.fcr, mech=mech)
        lin = dict(stability_margin=float(m.stability),
                   performance_margin=None if m.performance is None else float(m.performance))
        lin_ok = lin["stability_margin"] >= 0 and (m.performance is None
                                                  or lin["performance_margin"] >= 0)
        if cons.fcr == "fcr-n":
            lin["static_activation_margin"] = float(REQ1_SLACK - static_activation_loss(p))
            lin_ok = lin_ok and lin["static_activation_margin"] >= 0
        fc = dict(product=cons.fcr, linear=lin, linear_passed=bool(lin_ok))
        sim = cons.confirm_fcr if simulated_fcr is None else simulated_fcr
        if sim and st["stable"]:
            rep = fcr_mod.assess(p, cons.fcr, mech=mech)
            fc["simulated_passed"] = bool(rep.passed)
            fc["failed"] = [f"{r.id} {r.name} ({r.basis})" for r in rep.requirements
                            if not r.passed]
            fc["passed"] = bool(rep.passed and lin_ok)
        else:
            fc["passed"] = bool(lin_ok)
        res["fcr"] = fc
        ok = ok and fc["passed"]
    res["feasible"] = bool(ok)
    return res


# ============================================================================ the proxy
@dataclass(frozen=True)
class Proxy:
    """What the optimiser simulates (see the module docstring)."""

    dt: float = 0.05
    """Integration step of the proxy [s]."""
    days: Optional[float] = 3.0
    """Days of the record simulated per evaluation (windows spread over it); None: all."""
    window_s: float = 6 * 3600.0
    """Length of one window [s] (each starts from rest)."""
    t_start: float = 1e-5
    t_end: float = 1e-6
    """Temperature of the smooth relaxations [pu], lowered geometrically over the iterations."""

    def as_dict(self) -> dict:
        return dict(dt_s=self.dt, days=self.days, window_s=self.window_s,
                    temperature_pu=[self.t_start, self.t_end], mode="smooth",
                    differentiation="forward mode (jvp), vmapped over settings and windows")


def proxy_windows(n_samples: int, interval_s: float, days: Optional[float],
                  window_s: float) -> list:
    """(start, stop) sample indices of the proxy's windows (stop inclusive end + 1)."""
    n_int = n_samples - 1
    per = max(1, int(round(window_s / interval_s)))
    if n_int <= per:
        return [(0, n_samples)]
    n_total = n_int // per
    n_use = n_total if days is None else max(1, min(n_total, int(round(days * 86400.0 / window_s))))
    starts = np.linspace(0, n_int - per, n_use).round().astype(int) if n_use > 1 else \
        np.array([(n_int - per) // 2])
    if n_use == n_total:
        starts = np.arange(n_total) * per
    return [(int(s), int(s) + per + 1) for s in starts]


def _combine(r):
    """Windows (leading axis) -> (distance, std, movements) of the union."""
    mean_i = -r.freq_mean_offset_hz
    m = jnp.mean(mean_i)
    ex2 = jnp.mean(r.freq_std_hz ** 2 + mean_i ** 2)
    std = jnp.sqrt(jnp.maximum(ex2 - m * m, 0.0))
    return jnp.stack([jnp.sum(r.distance_pu), std, jnp.sum(r.movements)])


def _proxy_one(theta, base, windows, temperature, cfg, names, chunk):
    p = base._replace(**{k: theta[i] for i, k in enumerate(names)})
    r = jax.vmap(lambda d: simulate_traced(p, d, cfg, temperature, chunk_intervals=chunk))(windows)
    return _combine(r)


@partial(jax.jit, static_argnames=("cfg", "names", "chunk", "with_jac"))
def _proxy_batch(thetas, base, windows, temperature, *, cfg, names, chunk, with_jac):
    f = partial(_proxy_one, base=base, windows=windows, temperature=temperature, cfg=cfg,
                names=names, chunk=chunk)
    if not with_jac:
        return jax.vmap(f)(thetas), None

    def vj(theta):
        basis = jnp.eye(theta.shape[0], dtype=theta.dtype)
        v, jt = jax.vmap(lambda t: jax.jvp(f, (theta,), (t,)), out_axes=(None, 0))(basis)
        return v, jt.T

    return jax.vmap(vj)(thetas)


@partial(jax.jit, static_argnames=("cfg", "chunk"))
def _exact_batch(p: GovernorParams, df, *, cfg, chunk):
    r = jax.vmap(lambda q: simulate_traced(q, df, cfg, 0.0, chunk_intervals=chunk))(p)
    return jnp.stack([r.distance_pu, r.freq_std_hz, r.movements, r.freq_mean_offset_hz,
                      r.raw_distance_pu], axis=-1)


# ============================================================================ the problem
EXACT_BATCH = 8
"""Settings per vmapped exact run (measured on 2 cores: ~3x the throughput of one at a time)."""


class Problem:
    """A record, numerics, the tuned space and the constraints; counts every simulation.

    ``exact(settings)`` runs the exact simulator on the whole record (the reported figures);
    ``proxy(thetas, temperature)`` the smooth proxy with forward-mode Jacobians.
    """

    def __init__(self, df, *, interval_s: float = 1.0, numerics: Numerics = Numerics(),
                 space: Optional[Space] = None, constraints: Constraints = Constraints(),
                 proxy: Proxy = Proxy(), mech: Mechanics = Mechanics(),
                 grid: GridParams = GridParams(), amount_weight: float = 0.0,
                 progress: bool = False):
        df = np.asarray(df, np.float64)
        if df.ndim != 1 or df.size < 3 or not np.all(np.isfinite(df)):
            raise ValueError("df must be a finite 1-D record of at least three samples [pu]")
        if np.max(np.abs(df)) > 0.02:
            raise ValueError("df must be a deviation in pu ((f - 50) / 50); did you pass Hz?")
        if not amount_weight >= 0:
            raise ValueError(f"amount weight {amount_weight} must be >= 0")
        constraints.validate()
        self.df, self.interval_s, self.numerics = df, float(interval_s), numerics
        self.space = space or Space.make()
        self.constraints, self.proxy_spec, self.mech, self.grid = constraints, proxy, mech, grid
        self.amount_weight = float(amount_weight)
        self.progress = progress
        self.cfg_exact = make_config(interval_s, numerics, mech, grid, "exact")
        pnum = replace(numerics, dt=proxy.dt)
        try:
            self.cfg_proxy = make_config(interval_s, pnum, mech, grid, "smooth")
        except ValueError:  # the proxy step does not divide the output step: use the caller's
            self.cfg_proxy = make_config(interval_s, numerics, mech, grid, "smooth")
        self.windows_idx = proxy_windows(df.size, interval_s, proxy.days, proxy.window_s)
        self.windows = jnp.asarray(np.stack([df[a:b] for a, b in self.windows_idx]))
        L = self.windows.shape[1] - 1
        self.proxy_chunk = int(min(3600, L))
        self.exact_chunk = int(min(3600, df.size - 1))
        self.full_steps = (df.size - 1) * self.cfg_exact.n_sub
        self.proxy_steps = len(self.windows_idx) * L * self.cfg_proxy.n_sub
        self.counts = dict(exact_simulations=0, proxy_values=0, proxy_gradients=0,
                           full_simulation_equivalents=0.0)
        self._exact_cache: dict = {}
        self.base = GovernorParams(*[jnp.asarray(float(v)) for v in self.space.base])
        self.ref_proxy = None
        self.ref_exact = None

    # ------------------------------------------------------------------ description
    def proxy_info(self) -> dict:
        d = self.proxy_spec.as_dict()
        d.update(dt_s=self.cfg_proxy.step.dt, windows=len(self.windows_idx),
                 window_s=(self.windows.shape[1] - 1) * self.interval_s,
                 simulated_s=len(self.windows_idx) * (self.windows.shape[1] - 1) * self.interval_s,
                 record_s=(self.df.size - 1) * self.interval_s,
                 cost_of_one_value_in_full_simulations=self.proxy_steps / self.full_steps)
        return d

    # ------------------------------------------------------------------ exact
    def exact(self, settings: Sequence[GovernorParams], desc: str = "exact") -> list:
        """Exact indicators of each setting on the whole record (cached by value)."""
        settings = [GovernorParams(*[float(v) for v in s]) for s in settings]
        todo = [s for s in dict.fromkeys(settings) if s not in self._exact_cache]
        for s in todo:
            gv.validate_settings(s, self.mech)
        batches = [todo[i:i + EXACT_BATCH] for i in range(0, len(todo), EXACT_BATCH)]
        it = batches
        if self.progress and batches:
            from tqdm.auto import tqdm

            it = tqdm(batches, desc=f"{desc} ({len(todo)} full simulations)", unit="batch",
                      leave=False, file=sys.stderr)
        for b in it:
            # few compiled shapes: always 8 on short records (compiling costs more than running
            # the padding), else the next power of 2 (1, 2, 4, 8)
            size = EXACT_BATCH if self.full_steps < 5e6 else 1 << (len(b) - 1).bit_length()
            pad = b + [b[-1]] * (size - len(b))
            p = GovernorParams(*[jnp.asarray([getattr(s, k) for s in pad]) for k in
                                 GovernorParams._fields])
            out = np.asarray(_exact_batch(p, jnp.asarray(self.df), cfg=self.cfg_exact,
                                          chunk=self.exact_chunk))
            for s, row in zip(b, out):
                self._exact_cache[s] = dict(distance_pu=float(row[0]), freq_std_hz=float(row[1]),
                                            movements=float(row[2]),
                                            freq_mean_offset_hz=float(row[3]),
                                            raw_distance_pu=float(row[4]))
            self.counts["exact_simulations"] += len(b)
            self.counts["full_simulation_equivalents"] += len(b)
        return [dict(self._exact_cache[s]) for s in settings]

    def reference(self) -> dict:
        """Exact figures of the default settings (Table 1) with the problem's untuned base."""
        if self.ref_exact is None:
            self.ref_exact = self.exact([GovernorParams()])[0]
        return self.ref_exact

    # ------------------------------------------------------------------ proxy
    def proxy(self, thetas, temperature, with_jac: bool = True):
        """(values [B, 3], jac [B, 3, P] or None): distance, std, movements on the proxy."""
        thetas = jnp.asarray(np.atleast_2d(thetas), jnp.float64)
        v, j = _proxy_batch(thetas, self.base, self.windows, jnp.asarray(temperature),
                            cfg=self.cfg_proxy, names=self.space.names, chunk=self.proxy_chunk,
                            with_jac=with_jac)
        b = thetas.shape[0]
        n_tan = self.space.size if with_jac else 0
        self.counts["proxy_gradients" if with_jac else "proxy_values"] += b
        self.counts["full_simulation_equivalents"] += b * (1 + n_tan) * self.proxy_steps \
            / self.full_steps
        return np.asarray(v), (None if j is None else np.asarray(j))

    def proxy_reference(self, batch: int = 1) -> np.ndarray:
        """Proxy values of the default settings at the final temperature (the normalisation).

        Computed by the optimiser's own compiled function (a batch of ``batch`` copies, with
        tangents), which costs one iteration but saves a compilation."""
        if self.ref_proxy is None:
            d = GovernorParams()
            theta = np.tile([float(getattr(d, k)) for k in self.space.names], (batch, 1))
            # the default settings themselves (not the base, which may differ in untuned entries)
            v, _ = _proxy_batch(jnp.asarray(theta), GovernorParams(*[jnp.asarray(float(x)) for x
                                                                     in d]),
                                self.windows, jnp.asarray(self.proxy_spec.t_end),
                                cfg=self.cfg_proxy, names=self.space.names,
                                chunk=self.proxy_chunk, with_jac=True)
            self.counts["proxy_gradients"] += 1
            self.counts["full_simulation_equivalents"] += (1 + self.space.size) \
                * self.proxy_steps / self.full_steps
            self.ref_proxy = np.asarray(v)[0]
        return self.ref_proxy

    def member_functions(self):
        """(jitted f(u, ...) -> ([objective, g...], d/du), number of constraints), built once.

        Per member: the objective a_w wear + a_s std and the constraints std - eps_s,
        wear - eps_w and ``constraint_values`` (all relative to the defaults on the proxy), from
        the first-order surrogate v0 + J (theta(u) - theta0) of the proxy's values."""
        if getattr(self, "_member_fns", None) is None:
            sp, cons, mech, grid = self.space, self.constraints, self.mech, self.grid
            amount_w = self.amount_weight
            cnames = list(constraint_values(sp.params(jnp.asarray(sp.theta(jnp.zeros(sp.size)))),
                                            cons, mech, grid, stability=False).keys())

            def member(uu, v0, jac, th0, aw, as_, es, ew, ref):
                th = sp.theta(uu)
                v = v0 + jac @ (th - th0)
                wear = v[0] / ref[0] + (amount_w * v[2] / ref[2] if amount_w else 0.0)
                std = v[1] / ref[1]
                cv = constraint_values(sp.params(th), cons, mech, grid, stability=False)
                return jnp.stack([aw * wear + as_ * std, std - es, wear - ew]
                                 + [cv[k] for k in cnames])

            fn = jax.jit(jax.vmap(lambda uu, *a: (member(uu, *a), jax.jacfwd(member)(uu, *a)),
                                  in_axes=(0, 0, 0, 0, 0, 0, 0, 0, None)))

            def mats(uu):
                return step_matrices(sp.params(sp.theta(uu)), cons.stability_dt, mech, grid)

            sfn = jax.jit(jax.vmap(lambda uu: (mats(uu), jax.jacfwd(mats)(uu))))
            self._member_fns = (fn, sfn, 3 + len(cnames))
            self.constraint_names = ["freq_std_bound", "wear_bound"] + cnames + ["stability"]
        return self._member_fns

    def wear(self, values, ref):
        """Relative wear objective from proxy or exact values (arrays [..., 3])."""
        w = values[..., 0] / ref[0]
        if self.amount_weight:
            w = w + self.amount_weight * values[..., 2] / max(ref[2], 1e-300)
        return w


# ============================================================================ the optimiser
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

    def take(self, idx) -> "Spec":
        return Spec(self.a_w[idx], self.a_s[idx], self.eps_s[idx], self.eps_w[idx])


BIG = 1e6  # stands for "no bound" inside jit


def _penalty(g, mu, rho):
    """Exact penalty of an inequality g <= 0: mu g+ + (rho / 2) g+^2.

    The L1 part is exact (the minimiser satisfies the constraint) whenever mu exceeds the
    constraint's Lagrange multiplier (d objective / d bound, in relative units); the quadratic
    part keeps the violation small, ~ (multiplier - mu) / rho, where it does not."""
    gp = jnp.maximum(g, 0.0)
    return mu * gp + 0.5 * rho * gp * gp


@dataclass
class OptResult:
    u: np.ndarray
    theta: np.ndarray
    values: np.ndarray          # proxy values at the end (final temperature)
    history: list = field(default_factory=list)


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


def optimise(problem: Problem, u0, spec: Spec, *, iterations: int = 40, lr: float = 0.1,
             lr_end: float = 0.003, delta: float = 0.003, momentum: float = 0.0,
             temperatures: Optional[tuple] = None, final_values: bool = True,
             desc: str = "optimising") -> OptResult:
    """Projected normalised gradient descent (optax) on the bounded parameterisation, every member
    of the batch at once.

    Per iteration the smooth proxy's values and Jacobians are computed once for the whole batch
    (temperature lowered geometrically). Each member minimises its objective (relative to the
    defaults on the proxy) subject to its constraints g <= 0 (``constraint_values`` and the
    objective bound): the descent direction is projected on the tangent of the constraints within
    ``delta`` of being active (least-squares multipliers, ``_projected_direction``), normalised and
    scaled by optax's cosine-decay schedule from ``lr`` to ``lr_end`` (in box coordinates: 0.1 is
    a tenth of the box); components that would leave the box at a bound it sits on are dropped;
    a violated constraint adds a Gauss-Newton restoration step; the iterate is projected onto
    the box. Penalty
    methods were tried first: with Adam, the penalty's gradient crossing the boundary swamps the
    objective's and the iterate stalls far inside the feasible set.
    """
    sp = problem.space
    u = np.array(np.atleast_2d(u0), float)
    B, P = u.shape
    ref = problem.proxy_reference(B)
    aw, as_ = jnp.asarray(spec.a_w), jnp.asarray(spec.a_s)
    es = jnp.asarray(np.where(np.isfinite(spec.eps_s), spec.eps_s, BIG))
    ew = jnp.asarray(np.where(np.isfinite(spec.eps_w), spec.eps_w, BIG))
    jac_fn, stab_fn, n_g = problem.member_functions()
    dt_stab = problem.constraints.stability_dt
    sched = optax.cosine_decay_schedule(lr, max(iterations, 1), alpha=lr_end / lr)
    opt = optax.sgd(sched, momentum=momentum or None)
    state = jax.vmap(opt.init)(jnp.asarray(u))
    deltas = np.full(n_g, delta)
    t0, t1 = temperatures or (problem.proxy_spec.t_start, problem.proxy_spec.t_end)
    hist = []
    it = range(iterations)
    if problem.progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=f"{desc} ({B} settings)", unit="it", leave=False, file=sys.stderr)
    u_prev = u.copy()
    scale = np.ones(B)
    best_obj = np.full(B, np.inf)
    best_u = u.copy()
    for k in it:
        temp = t0 * (t1 / t0) ** (k / max(iterations - 1, 1))
        th = np.asarray(sp.theta(jnp.asarray(u)))
        v, jac = problem.proxy(th, temp)
        bad = ~np.all(np.isfinite(v), axis=1) | ~np.all(np.isfinite(jac), axis=(1, 2))
        if np.any(bad):
            # a blow-up (the linear checks passed but the smooth run diverged): step back, halve
            u[bad] = u_prev[bad]
            scale[bad] *= 0.5
            th = np.asarray(sp.theta(jnp.asarray(u)))
            v2, jac2 = problem.proxy(th[bad], temp)
            v[bad], jac[bad] = v2, jac2
            v = np.where(np.isfinite(v), v, ref * 10)
            jac = np.where(np.isfinite(jac), jac, 0.0)
        vals, jacs = jac_fn(jnp.asarray(u), jnp.asarray(v), jnp.asarray(jac), jnp.asarray(th),
                            aw, as_, es, ew, jnp.asarray(ref))
        vals, jacs = np.asarray(vals), np.asarray(jacs)
        (ac, ag), (dac, dag) = stab_fn(jnp.asarray(u))
        ac, ag, dac, dag = (np.asarray(x) for x in (ac, ag, dac, dag))
        sg = [stability_constraint(ac[i], dac[i], ag[i], dag[i], dt_stab) for i in range(B)]
        vals = np.concatenate([vals, np.array([[g for g, _ in sg]]).T], axis=1)
        jacs = np.concatenate([jacs, np.stack([d for _, d in sg])[:, None, :]], axis=1)
        # keep each member's best feasible iterate of the last third (near the final
        # temperature): the last steps may leave the constraint's boundary by a step's worth
        if k >= (2 * iterations) // 3:
            feas = np.max(vals[:, 1:], axis=1) <= 0.0
            better = feas & (vals[:, 0] < best_obj)
            best_obj = np.where(better, vals[:, 0], best_obj)
            best_u[better] = u[better]
        direction = np.zeros_like(u)
        restore = np.zeros_like(u)
        for i in range(B):
            d, _ = _projected_direction(jacs[i, 0], vals[i, 1:], jacs[i, 1:], deltas)
            blocked = ((u[i] <= 0.0) & (d < 0)) | ((u[i] >= 1.0) & (d > 0))
            d = np.where(blocked, 0.0, d)
            n = np.linalg.norm(d)
            direction[i] = d / n if n > 0 else 0.0
            restore[i] = _restoration(vals[i, 1:], jacs[i, 1:], deltas)
        # optax minimises: hand it minus the (normalised, projected) descent direction
        upd, state = jax.vmap(opt.update)(jnp.asarray(-direction), state)
        u_prev = u.copy()
        u = np.clip(u + scale[:, None] * (np.asarray(upd) + restore), 0.0, 1.0)
        hist.append(dict(iteration=k, temperature=temp, theta=th.tolist(),
                         wear_rel=problem.wear(v, ref).tolist(), std_rel=(v[:, 1] / ref[1]).tolist(),
                         violation=np.max(vals[:, 1:], axis=1).tolist()))
    u = np.where(np.isfinite(best_obj)[:, None], best_u, u)
    th = np.asarray(sp.theta(jnp.asarray(u)))
    v = None
    if final_values:  # with tangents: the compiled function of the iterations
        v, _ = problem.proxy(th, t1)
    return OptResult(u, th, v, hist)


# ============================================================================ tune
def _rel(problem: Problem, ex: dict) -> tuple:
    ref = problem.reference()
    w = ex["distance_pu"] / ref["distance_pu"]
    if problem.amount_weight:
        w += problem.amount_weight * ex["movements"] / max(ref["movements"], 1e-300)
    return w, ex["freq_std_hz"] / ref["freq_std_hz"]


def describe(problem: Problem, p: GovernorParams, ex: Optional[dict] = None,
             simulated_fcr: Optional[bool] = None) -> dict:
    """One setting as reported: settings, exact figures, relative figures, constraints."""
    if ex is None:
        ex = problem.exact([p])[0]
    ref = problem.reference()
    cons = check_constraints(p, problem.constraints, problem.mech, problem.grid, simulated_fcr)
    d = dict(settings={k: float(getattr(p, k)) for k in ("kp", "ki", "tf", "dead_zone",
                                                         "floating_dead_zone", "bp")})
    d.update(ex)
    d.update(distance_pct=100 * ex["distance_pu"] / ref["distance_pu"],
             movements_pct=100 * ex["movements"] / ref["movements"] if ref["movements"] else None,
             freq_std_pct=100 * ex["freq_std_hz"] / ref["freq_std_hz"],
             response_time_s=cons["response_time_s"], stable=cons["stability"]["stable"],
             spectral_radius=cons["stability"]["spectral_radius"], feasible=cons["feasible"],
             constraints=cons)
    return d


def _bound_rel(problem: Problem, max_freq_std, max_distance):
    ref = problem.reference()
    eps_s = eps_w = np.inf
    if max_freq_std is not None:
        v = ref["freq_std_hz"] if max_freq_std == "default" else float(max_freq_std)
        if not v > 0:
            raise ValueError(f"--max-freq-std {v} must be > 0 Hz")
        eps_s = v / ref["freq_std_hz"]
    if max_distance is not None:
        v = ref["distance_pu"] if max_distance == "default" else float(max_distance)
        if not v > 0:
            raise ValueError(f"--max-distance {v} must be > 0 pu (strokes)")
        eps_w = v / ref["distance_pu"]
        if problem.amount_weight:
            raise ValueError("--max-distance bounds the distance; it cannot be combined with "
                             "--amount-weight")
    return eps_s, eps_w


def tune(df, *, interval_s: float = 1.0, params=DEFAULT_PARAMS, bounds: Optional[dict] = None,
         start: GovernorParams = GovernorParams(), max_freq_std=None, max_distance=None,
         max_response_time: Optional[float] = None, fcr: Optional[str] = None,
         numerics: Numerics = Numerics(), proxy: Proxy = Proxy(), iterations: int = 40,
         rounds: int = 3, amount_weight: float = 0.0, holdout=None, mech: Mechanics = Mechanics(),
         grid: GridParams = GridParams(), progress: bool = False,
         problem: Optional[Problem] = None, multistart: bool = True) -> dict:
    """The best setting under one constraint, re-evaluated exactly.

    Exactly one of ``max_freq_std`` [Hz] (minimise the GV distance subject to the closed-loop
    frequency std at most this) or ``max_distance`` [pu] (minimise the std subject to the distance
    at most this) must be given; either may be ``"default"``: the default settings' own figure on
    the same data. ``holdout``: an array of df [pu] on which the tuned and the default settings are
    also evaluated exactly (never used for tuning). ``multistart``: optimise from the middle of
    the box as well as from ``start`` (in one batch) and keep the better exact result.

    Returns a dict with ``settings`` (kp, ki, tf, dead_zone, floating_dead_zone, bp) and the exact
    ``distance_pu``, ``movements``, ``freq_std_hz`` of the tuned setting, the same for the
    defaults, the constraints' state, the cost and the numerics.
    """
    if (max_freq_std is None) == (max_distance is None):
        raise ValueError("give exactly one of max_freq_std (--max-freq-std HZ) or max_distance "
                         "(--max-distance PU)")
    t_begin = time.time()
    if problem is None:
        space = Space.make(params, bounds, base=start)
        problem = Problem(df, interval_s=interval_s, numerics=numerics, space=space,
                          constraints=Constraints(max_response_time=max_response_time, fcr=fcr),
                          proxy=proxy, mech=mech, grid=grid, amount_weight=amount_weight,
                          progress=progress)
    sp = problem.space
    sp.check_start(start)
    gv.validate_settings(start, mech)
    eps_s, eps_w = _bound_rel(problem, max_freq_std, max_distance)
    minimise_wear = max_freq_std is not None
    # two starts: the given setting and the middle of the box (the front showed a second basin,
    # high Kp with a wide floating dead zone, that a start at the defaults does not reach)
    starts = [sp.u_of_theta(sp.theta_of(start))]
    if multistart and np.max(np.abs(starts[0] - sp.centre())) > 0.05:
        starts.append(sp.centre())
    B = len(starts)
    target = Spec.make(B, a_w=1.0 if minimise_wear else 0.0, a_s=0.0 if minimise_wear else 1.0,
                       eps_s=eps_s, eps_w=eps_w)
    u = np.stack(starts)
    rounds_log = []
    best = None
    for rnd in range(max(1, rounds)):
        res = optimise(problem, u, target, iterations=iterations if rnd == 0 else
                       max(10, iterations // 2), lr=0.1 if rnd == 0 else 0.03,
                       desc=f"tune round {rnd + 1}")
        ps_ = [sp.settings(t) for t in res.theta]
        exs = problem.exact(ps_)
        pref = problem.proxy_reference()
        es_new, ew_new = target.eps_s.copy(), target.eps_w.copy()
        for i, (p, ex) in enumerate(zip(ps_, exs)):
            w, s_ = _rel(problem, ex)
            pw = float(problem.wear(res.values[i], pref))
            pstd = float(res.values[i][1] / pref[1])
            cons = check_constraints(p, problem.constraints, mech, grid, simulated_fcr=False)
            ok_bound = (s_ <= eps_s * (1 + 1e-9)) and (w <= eps_w * (1 + 1e-9))
            rounds_log.append(dict(round=rnd + 1, start="given" if i == 0 else "box centre",
                                   settings=p._asdict(), wear_rel=w, std_rel=s_,
                                   proxy_wear_rel=pw, proxy_std_rel=pstd,
                                   target_std_rel=float(target.eps_s[i]),
                                   target_wear_rel=float(target.eps_w[i]),
                                   bound_met=bool(ok_bound), constraints_met=cons["feasible"]))
            score = w if minimise_wear else s_
            if ok_bound and cons["feasible"] and (best is None or score < best[0]):
                best = (score, p, ex)
            # the proxy's bias at this solution, for the next round
            if np.isfinite(eps_s):
                es_new[i] = target.eps_s[i] - (s_ - pstd) - (0.002 if s_ > eps_s else 0.0)
            if np.isfinite(eps_w):
                ew_new[i] = target.eps_w[i] - (w - pw) - (0.005 if w > eps_w else 0.0)
        if best is not None:
            break
        target = Spec(target.a_w, target.a_s, es_new, ew_new)
        u = res.u
    if best is None:
        _raise_infeasible(problem, start, minimise_wear, eps_s, eps_w, rounds_log)
    _, p, ex = best
    out = describe(problem, p, ex)
    fc = out["constraints"].get("fcr")
    if fc is not None and not fc["passed"]:
        err = InfeasibleError(
            f"infeasible: the best setting that passes the linear {fc['product']} checks ("
            + ", ".join(f"{k}={getattr(p, k):.4g}" for k in sp.names)
            + ") fails the simulated tests: " + "; ".join(fc.get("failed", [])))
        err.best = dict(settings=p._asdict(), **ex, constraints=out["constraints"])
        err.rounds = rounds_log
        raise err
    ref = problem.reference()
    out = dict(settings={k: out["settings"][k] for k in ("kp", "ki", "tf", "dead_zone",
                                                         "floating_dead_zone", "bp")},
               distance_pu=ex["distance_pu"], movements=ex["movements"],
               freq_std_hz=ex["freq_std_hz"], freq_mean_offset_hz=ex["freq_mean_offset_hz"],
               response_time_s=out["response_time_s"], stable=out["stable"],
               constraints=out["constraints"],
               objective="distance_pu" if minimise_wear else "freq_std_hz",
               bound=dict(freq_std_hz=None if not np.isfinite(eps_s) else eps_s * ref["freq_std_hz"],
                          distance_pu=None if not np.isfinite(eps_w) else eps_w * ref["distance_pu"]),
               default=dict(settings=GovernorParams()._asdict(), **ref),
               change_pct=dict(distance=100 * (ex["distance_pu"] / ref["distance_pu"] - 1),
                               freq_std=100 * (ex["freq_std_hz"] / ref["freq_std_hz"] - 1),
                               movements=100 * (ex["movements"] / ref["movements"] - 1)
                               if ref["movements"] else None),
               params=list(sp.names), bounds=sp.as_dict(), rounds=rounds_log,
               proxy=problem.proxy_info(), cost=dict(problem.counts),
               time_s=time.time() - t_begin)
    if holdout is not None:
        out["holdout"] = evaluate_on(holdout, [GovernorParams(**out["settings"]), GovernorParams()],
                                     ["tuned", "default"], interval_s=problem.interval_s,
                                     numerics=problem.numerics, mech=mech, grid=grid)
    return out


def evaluate_on(df, settings: Sequence[GovernorParams], labels: Sequence[str], *,
                interval_s: float = 1.0, numerics: Numerics = Numerics(),
                mech: Mechanics = Mechanics(), grid: GridParams = GridParams()) -> dict:
    """Exact figures of several settings on another record (e.g. days held out from tuning)."""
    pr = Problem(df, interval_s=interval_s, numerics=numerics, mech=mech, grid=grid,
                 proxy=Proxy(days=0.25))
    ex = pr.exact(settings)
    out = {lab: e for lab, e in zip(labels, ex)}
    if "default" in out:
        d = out["default"]
        for lab, e in out.items():
            e["distance_pct"] = 100 * e["distance_pu"] / d["distance_pu"]
            e["freq_std_pct"] = 100 * e["freq_std_hz"] / d["freq_std_hz"]
    out["duration_s"] = (len(df) - 1) * interval_s
    return out


def _raise_infeasible(problem: Problem, start, minimise_wear, eps_s, eps_w, rounds_log):
    """Say why no setting met the bound, and the best reachable value of the bounded quantity."""
    sp = problem.space
    ref = problem.reference()
    spec = Spec.make(2, a_w=1e-3 if minimise_wear else 1.0, a_s=1.0 if minimise_wear else 0.0)
    u0 = np.stack([sp.u_of_theta(sp.theta_of(start)), sp.centre()])
    res = optimise(problem, u0, spec, iterations=30, desc="best reachable")
    cands = [sp.settings(t) for t in res.theta]
    exs = problem.exact(cands)
    key = "freq_std_hz" if minimise_wear else "distance_pu"
    i = int(np.argmin([e[key] for e in exs]))
    p, ex = cands[i], exs[i]
    cons = check_constraints(p, problem.constraints, problem.mech, problem.grid,
                             simulated_fcr=False)
    what = "frequency std" if minimise_wear else "GV distance"
    if minimise_wear:
        bound, best, unit = eps_s * ref["freq_std_hz"], ex["freq_std_hz"], "Hz"
        if not cons["feasible"]:
            best = None
    else:
        bound, best, unit = eps_w * ref["distance_pu"], ex["distance_pu"], "pu"
    why = []
    if problem.constraints.fcr:
        fails = [s for s in (start, p) if not check_constraints(
            s, problem.constraints, problem.mech, problem.grid, simulated_fcr=False)["feasible"]]
        if len(fails) == 2:
            why.append(f"no setting found passes {problem.constraints.fcr} within the bounds")
    msg = (f"infeasible: no setting within the bounds and constraints has a {what} of at most "
           f"{bound:.6g} {unit}")
    if best is not None:
        msg += f"; the best reachable is about {best:.6g} {unit} at " + ", ".join(
            f"{k}={getattr(p, k):.4g}" for k in sp.names)
    if why:
        msg += " (" + "; ".join(why) + ")"
    err = InfeasibleError(msg)
    err.best = dict(settings=p._asdict(), **ex, constraints=cons)
    err.rounds = rounds_log
    raise err


class InfeasibleError(ValueError):
    """No setting meets the bound; ``best`` holds the best reachable setting and its figures."""


# ============================================================================ CLI










def split_holdout(rec, days: Optional[float]):
    """(tuning record, held-out record or None): the last ``days`` days held out."""
    if days is None:
        return rec, None
    if not days > 0:
        raise ValueError(f"--holdout-days {days} must be > 0")
    hold = days * 86400.0
    if hold >= rec.duration_s - 3 * rec.interval_s:
        raise ValueError(f"--holdout-days {days} leaves no data to tune on (the record is "
                         f"{rec.duration_s / 86400:.3g} days)")
    cut = rec.duration_s - hold
    return rec.slice(None, cut), rec.slice(cut, None)








# ============================================================================ for govjax report
