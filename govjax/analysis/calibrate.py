"""Calibration: a unit's hidden constants fitted to its measured guide-vane opening (GVO).

The open-loop governor driven by the measured frequency (paper Figure 4) is simulated and its
GVO compared with the measured one; the constants named in ``names`` (servo lag ``ty`` [s],
backlash ``by`` [pu], delay ``td`` [s], and optionally the settings) minimise the mean
squared residual. Steps (docs/plant.md, "Calibration"):

1. :func:`govjax.analysis.alignment.align`: the two clocks on their overlap (refused when they do not overlap); the
   simulation starts ``settle_s`` before the GVO when the frequency covers it, and the first
   ``settle_s`` of the simulation are left out of the residual (the governor settles there from
   an unknown state); the GVO linearly interpolated onto the simulation's output step. Absolute
   level: a setpoint jump (a step larger than ``jump_pu`` in one output step) starts a new
   segment, ``jump_guard_s`` around it left out; one offset per segment is fitted (in closed
   form: the residual's mean per segment is removed).
2. :func:`fit`: projected Adam (optax) in the tuner's box coordinates (``analysis.box``) on the smooth model with a falling
   temperature, from several starts inside :data:`BOUNDS`; then a few Levenberg-Marquardt
   (damped Gauss-Newton) steps on the smooth model at the lowest temperature; the residual is
   confirmed in exact mode.
3. :func:`uncertainty`: the Gauss-Newton curvature ``J^T J`` of the residual Jacobian at the
   optimum in a sandwich ``(J^T J)^-1 S (J^T J)^-1``, ``S`` the Newey-West covariance of the
   scores ``J_k r_k`` over :func:`bandwidth` lags (the droop loop's time constant): it
   accounts for autocorrelated residuals and for residuals correlated with the
   sensitivities (a quantised GVO), where ``s^2 (J^T J)^-1`` with ``s^2 = RSS / (n - p)``
   (also reported, as the variance inflation against it) is too narrow; 95 % intervals with
   Student's t on ``n_eff - p`` degrees of freedom (``n_eff = n (1 - rho1) / (1 + rho1)``,
   rho1 the residuals' lag-1 autocorrelation); the correlation matrix; notes where two
   constants cannot be told apart (|correlation| > 0.9).

:func:`fit` works on any residual function ``residual(theta, mode, temperature)``; the GVO
model's is :func:`gvo_residual` (through ``govjax.sim.drivers.simulate_gvo``).
"""

from __future__ import annotations

import math
import time
from typing import Callable, NamedTuple, Optional, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd

from .._json import jsonable
from ..defaults import FIT_BOUNDS, FIT_ITERATIONS, FIT_NAMES, FIT_STARTS
from ..data.records import DataError
from .box import Box, project_to_box
from .alignment import FLAT_PU, Alignment, align, gvo_residual  # noqa: F401 (align: API)


CalibrationData = Alignment
BOUNDS = FIT_BOUNDS
"""Search box of each constant (servo lag [s], backlash total width [pu], delay [s], Kp [pu/pu],
Ki [1/s], bp [pu/pu], Tf [s], dead-zone half width [pu], floating dead zone total width [pu])."""
UNITS = dict(ty="s", by="pu", td="s", kp="pu/pu", ki="1/s", bp="pu/pu", tf="s",
             dead_zone="pu", floating_dead_zone="pu")
CORRELATED = 0.9
"""|correlation| above which two fitted constants are reported as not told apart."""


class FitOptions(NamedTuple):
    """How the fit searches (defaults sized for two hours of data in about a minute)."""

    starts: int = FIT_STARTS
    """Number of starts: the starting constants, then points spread inside the box."""
    iterations: int = FIT_ITERATIONS
    """Adam steps per start."""
    learning_rate: float = 0.04
    """Adam step in box coordinates (0..1 across each constant's bounds)."""
    temperature_hi: float = 1e-5
    """Smooth-mode temperature at the first step [pu]."""
    temperature_lo: float = 1e-7
    """Smooth-mode temperature at the last step and in the refinement [pu]."""
    gn_steps: int = 4
    """Levenberg-Marquardt steps on the smooth model at ``temperature_lo``."""
    seed: int = 0
    """Seed of the spread starts."""


# ============================================================================ the fit
class FitResult(NamedTuple):
    theta: np.ndarray
    """Fitted constants, in the order of the names."""
    residual: np.ndarray
    """Exact-mode centred residual at ``theta`` [pu]."""
    jacobian: np.ndarray
    """Smooth-mode residual Jacobian at ``theta`` (lowest temperature)."""
    starts: list
    """Per start: where it began, where it ended, its smooth loss."""
    simulations: int
    """Simulations run (a gradient counts as one, a Jacobian as one per constant)."""
    seconds: float
    """Wall time of the fit [s]."""


def _starts(theta0, lo, hi, k, seed):
    """The starting constants, then k - 1 Latin-hypercube points in 0.1..0.9 of the box."""
    u0 = np.clip((theta0 - lo) / np.where(hi > lo, hi - lo, 1.0), 0.0, 1.0)
    rng = np.random.default_rng(seed)
    m = max(k - 1, 1)
    perms = np.array([rng.permutation(m) for _ in range(lo.size)])
    return [u0] + [0.1 + 0.8 * (perms[:, i] + rng.uniform(size=lo.size)) / m
                   for i in range(k - 1)]


def _adam(loss_grad, u, opt: FitOptions):
    """Adam (optax) in box coordinates, each step projected onto the box (``box``)."""
    import optax

    tx = optax.adam(opt.learning_rate)
    st = tx.init(u)
    temps = np.geomspace(opt.temperature_hi, opt.temperature_lo, max(opt.iterations, 1))
    best = (math.inf, u)
    for T in temps:
        val, g = loss_grad(u, T)
        if float(val) < best[0]:
            best = (float(val), u)
        upd, st = tx.update(g, st, u)
        u = jnp.asarray(project_to_box(u, upd))
    val, _ = loss_grad(u, temps[-1])
    return (float(val), u) if float(val) <= best[0] else best


def _levenberg(res, jac, theta, lo, hi, steps):
    r = np.asarray(res(theta))
    lam, n = 1e-3, 1
    J = np.asarray(jac(theta))
    for _ in range(steps):
        A = J.T @ J
        d = np.diag(A).copy()
        d[d <= 0] = 1.0
        try:
            step = np.linalg.solve(A + lam * np.diag(d), -J.T @ r)
        except np.linalg.LinAlgError:
            break
        cand = np.clip(theta + step, lo, hi)
        rc = np.asarray(res(cand))
        n += 1
        if rc @ rc < r @ r:
            theta, r, lam = cand, rc, lam / 3
            J = np.asarray(jac(theta))
            n += theta.size
        else:
            lam *= 10
    return theta, J, n


def fit(residual: Callable, theta0, lo, hi, opt: FitOptions = FitOptions()) -> FitResult:
    """Minimise the mean squared ``residual(theta, mode, temperature)`` inside ``lo..hi``
    (the module docstring, step 2).

    ``residual``: a traceable function of the constants (mode "smooth" or "exact", the
    temperature [pu]) returning the residual array, zero at the samples left out (the mean is
    over its nonzero entries); ``theta0``: the first start, in the order of ``lo`` and ``hi``
    (each constant's bounds, in its own unit; a constant with ``lo == hi`` is held);
    ``opt``: the search's ``FitOptions`` (starts, Adam steps, temperatures, LM steps, seed)."""
    t_start = time.perf_counter()
    theta0, lo, hi = (np.asarray(a, np.float64) for a in (theta0, lo, hi))
    box = Box.linear(lo, np.maximum(hi, lo))      # the tuner's box, on a linear scale

    def loss_u(u, T):
        r = residual(box.theta(u), "smooth", T)
        return jnp.mean(r ** 2) / jnp.mean(jnp.asarray(r != 0, r.dtype)).clip(1e-12)

    loss_grad = jax.jit(jax.value_and_grad(loss_u))
    runs = []
    for u in _starts(theta0, lo, hi, opt.starts, opt.seed):
        val, u_end = _adam(loss_grad, jnp.asarray(u), opt)
        runs.append(dict(start=np.asarray(box.theta(jnp.asarray(u))).tolist(),
                         end=np.asarray(box.theta(u_end)).tolist(), smooth_loss_pu2=val))
    sims = opt.starts * (opt.iterations + 1)
    best = min(runs, key=lambda d: d["smooth_loss_pu2"])
    T = opt.temperature_lo
    res_s = jax.jit(lambda th: residual(th, "smooth", T))
    jac = jax.jit(jax.jacfwd(lambda th: residual(th, "smooth", T)))
    theta, J, n_lm = _levenberg(res_s, jac, np.asarray(best["end"]), lo, hi, opt.gn_steps)
    r_exact = np.asarray(residual(jnp.asarray(theta), "exact", 0.0))
    return FitResult(theta, r_exact, J, runs, sims + n_lm + theta.size + 1,
                     time.perf_counter() - t_start)


# ============================================================================ uncertainty
def effective_n(r: np.ndarray, mask=None) -> tuple[int, float, float]:
    """(n, lag-1 autocorrelation rho1, n_eff = n (1 - rho1) / (1 + rho1)) of a residual over
    ``mask`` (default: its nonzero entries; the samples left out are zero)."""
    x = r[r != 0] if mask is None else r[mask]
    n = x.size
    x = x - x.mean()
    rho = float(np.dot(x[1:], x[:-1]) / max(np.dot(x, x), 1e-300)) if n > 2 else 0.0
    rho = min(max(rho, 0.0), 0.999)
    return n, rho, n * (1 - rho) / (1 + rho)


def score_covariance(J: np.ndarray, r: np.ndarray, lags: int) -> np.ndarray:
    """Newey-West long-run covariance of the scores ``J_k r_k`` (Bartlett weights over
    ``lags`` samples): ``sum_l w_l sum_k s_k s_{k-l}^T``."""
    sc = J * r[:, None]
    S = sc.T @ sc
    for lag in range(1, min(lags, sc.shape[0] - 1) + 1):
        G = sc[lag:].T @ sc[:-lag]
        S += (1.0 - lag / (lags + 1.0)) * (G + G.T)
    return S


def uncertainty(names, theta, r, J, n_offsets: int = 1, mask=None, lags: int = 0,
                measurement=None) -> dict:
    """95 % intervals, correlation and notes from the Gauss-Newton curvature (step 3):
    the sandwich ``(J^T J)^-1 S (J^T J)^-1`` with ``S`` the Newey-West covariance of the
    scores over ``lags`` samples, scaled by ``n / (n - p - offsets)`` (``lags = 0``:
    ``s^2 (J^T J)^-1`` with ``s^2 = RSS/(n - p - offsets)``, the white-noise Gauss-Newton
    covariance).

    ``names``: the fitted constants, in the order of ``theta`` (their values) and of the
    columns of ``J`` (the residual Jacobian [n, p]); ``r``: the residual [pu];
    ``n_offsets``: the offsets fitted beside them (one per segment), taken off the degrees of
    freedom; ``mask``: the samples that enter (default: the nonzero entries of ``r``);
    ``lags``: the Newey-West lags [samples] (``bandwidth``); ``measurement``: a covariance of
    the constants from the GVO's quantisation (``quantisation_covariance``), used instead
    when its variances are the wider on average; None: not considered."""
    from scipy import stats

    names = list(names)
    p = len(names)
    r = np.asarray(r, np.float64)
    mask = (r != 0) if mask is None else np.asarray(mask, bool)
    n, rho, n_eff = effective_n(r, mask)
    Jw, rw = np.asarray(J, np.float64)[mask], r[mask]
    A = np.linalg.pinv(Jw.T @ Jw)
    dof_n = max(n - p - n_offsets, 1)
    white = (rw @ rw / dof_n) * A
    cov = (A @ score_covariance(Jw, rw, lags) @ A) * (n / dof_n) if lags > 0 else white
    used = "sandwich" if lags > 0 else "white"
    wd = np.where(np.diag(white) > 0, np.diag(white), 1.0)
    if measurement is not None and np.mean(np.diag(measurement) / wd) > np.mean(
            np.diag(cov) / wd):
        cov, used = measurement, "quantisation bootstrap"
    sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    dof = max(n_eff - p - n_offsets, 1.0)
    q = float(stats.t.ppf(0.975, dof))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    infl = np.diag(cov) / wd
    notes = [f"uncertainty: {used} covariance (of the Gauss-Newton sandwich (J^T J)^-1 S "
             f"(J^T J)^-1, S the Newey-West covariance of the scores J_k r_k over {lags} "
             "samples, and the quantisation bootstrap, the wider); against the white-noise "
             f"s^2 (J^T J)^-1 (s^2 = RSS/(n - p - offsets), n = {n}) it "
             "inflates the variances by " + ", ".join(
                 f"{k} {v:.2g}" for k, v in zip(names, infl)) + "; effective n of each "
             "constant n/inflation; 95 % intervals with Student's t on "
             f"n_eff - p = {dof:.0f} degrees of freedom (n_eff = n (1 - rho1)/(1 + rho1), "
             f"lag-1 autocorrelation rho1 = {rho:.3f})"]
    for i in range(p):
        for j in range(i + 1, p):
            if abs(corr[i, j]) > CORRELATED:
                notes.append(f"{names[i]} and {names[j]} cannot be told apart in these data "
                             f"(correlation {corr[i, j]:+.2f}): their sum/trade-off is "
                             "identified, not each one")
    return dict(ci95={k: [float(theta[i] - q * sd[i]), float(theta[i] + q * sd[i])]
                      for i, k in enumerate(names)},
                std={k: float(sd[i]) for i, k in enumerate(names)},
                correlation=dict(names=names, matrix=corr.tolist()),
                uncertainty=dict(method=used,
                                 lags=int(lags), n=int(n), rho1=rho, n_eff=float(n_eff),
                                 variance_inflation={k: float(v) for k, v in
                                                     zip(names, infl)},
                                 n_eff_per_constant={k: float(n / max(v, 1e-12)) for k, v in
                                                     zip(names, infl)}),
                notes=notes)


def resolution(y: np.ndarray) -> float:
    """The grid a GVO is quantised on [pu] (its smallest step, when nine in ten samples lie
    on multiples of it), else 0. ``y``: the GVO samples [pu of stroke]; fewer than 10 steps
    give 0."""
    dy = np.abs(np.diff(y))
    dy = dy[dy > 1e-9]
    if dy.size < 10:
        return 0.0
    q = float(np.median(dy[dy <= np.percentile(dy, 5) * (1 + 1e-6)]))
    k = (y - y[0]) / q
    return q if np.mean(np.abs(k - np.round(k)) < 0.02) > 0.9 else 0.0


def quantisation_covariance(J, fitted, weight, segment, q, noise_pu, draws: int = 200,
                            seed: int = 0) -> np.ndarray:
    """Covariance of the constants that quantising the fitted GVO at ``q`` [pu] (a random grid
    phase, white noise ``noise_pu`` before rounding) causes, to first order: the spread of
    ``(J^T J)^-1 J^T e`` over ``draws`` such errors ``e`` (offsets removed per segment).

    ``J``: the residual Jacobian [n, p]; ``fitted``: the fitted GVO [pu] at the output
    samples; ``weight``: > 0 where a sample enters; ``segment``: the offset segment of each
    sample (ints); ``seed``: of the random phases and noise."""
    w = weight > 0
    Jw = J[w]
    A = np.linalg.pinv(Jw.T @ Jw)
    seg = segment[w]
    cnt = np.bincount(seg).astype(float)
    rng = np.random.default_rng(seed)
    d = []
    for _ in range(draws):
        ph = rng.uniform(0.0, q)
        x = fitted[w] + ph + noise_pu * rng.standard_normal(seg.size)
        e = np.round(x / q) * q - ph - fitted[w]
        e = e - (np.bincount(seg, e) / np.maximum(cnt, 1))[seg]
        d.append(A @ (Jw.T @ e))
    d = np.asarray(d)
    return d.T @ d / draws


def bandwidth(ki: float, bp: float, step_s: float, n: int) -> int:
    """Newey-West lags [samples]: the droop loop's time constant 1 / (Ki bp) (60 s with
    Table 1), the slowest time scale of the governor's sensitivities; at most n / 4.

    ``ki``: integral gain Ki [1/s]; ``bp``: permanent droop bp [pu/pu] (each floored at
    1e-6); ``step_s``: the residual's sampling step [s] (the output step); ``n``: the
    samples that enter. At least 1."""
    return int(max(1, min(round(1.0 / (max(ki, 1e-6) * max(bp, 1e-6)) / step_s), n // 4)))


def reversals(y: np.ndarray, weight: np.ndarray, size_pu: float) -> int:
    """Direction changes of the measured GVO by more than ``size_pu`` (what backlash needs).

    ``y``: the GVO [pu of stroke]; ``weight``: > 0 at the samples looked at (the others are
    skipped); a change counts once the GVO has moved ``size_pu`` [pu] the other way from its
    last extreme."""
    x = y[weight > 0]
    if x.size < 3:
        return 0
    count, ref, direction = 0, x[0], 0
    for v in x[1:]:
        d = v - ref
        if abs(d) >= size_pu:
            s = 1 if d > 0 else -1
            count += direction != 0 and s != direction
            direction, ref = s, v
        elif direction and (v - ref) * direction > 0:
            ref = v
    return int(count)


def calibrate(data: CalibrationData, names: Sequence[str], params, mech, numerics,
              opt: FitOptions = FitOptions(), bounds: Optional[dict] = None) -> dict:
    """Fit ``names`` to the aligned data; the result (``fitted``, ``ci95``, ``correlation``,
    ``rms_residual_pu``, ``rms_before_pu``, ``notes``, ``cost``, ...) as a dict.

    ``data``: the alignment (``alignment.align``); ``names``: distinct names of
    ``FIT_NAMES`` (actuator ty, by, td; settings kp, ki, bp, tf, dead_zone,
    floating_dead_zone); ``params`` (a GovernorParams) and ``mech`` (a Mechanics): the start of
    the fitted constants and the values of the others; ``numerics``: the integration and
    output steps of the simulation (its reading is the alignment's); ``opt``: the search's
    ``FitOptions``; ``bounds``: {name: (lo, hi)} replacing those of ``BOUNDS``."""
    names = list(names)
    bad = [k for k in names if k not in FIT_NAMES]
    if bad or not names or len(set(names)) != len(names):
        raise DataError(f"--fit {','.join(names)}: fit one or more distinct names of "
                        f"{','.join(FIT_NAMES)}")
    b = dict(BOUNDS, **(bounds or {}))
    start = dict(params._asdict(), **mech._asdict())
    theta0 = np.array([float(start[k]) for k in names])
    lo, hi = (np.array([b[k][i] for k in names], np.float64) for i in (0, 1))
    residual = gvo_residual(data, names, params, mech, numerics)
    r0 = np.asarray(residual(jnp.asarray(theta0), "exact", 0.0))
    fr = fit(residual, theta0, lo, hi, opt)
    w = data.weight > 0
    vals = dict(start, **dict(zip(names, fr.theta)))
    lags = bandwidth(vals["ki"], vals["bp"], numerics.output_step, int(w.sum()))
    q = resolution(data.y[w])
    meas = None
    if q > 0:
        s2 = float(np.sum(fr.residual[w] ** 2) / w.sum())
        meas = quantisation_covariance(fr.jacobian, data.y - fr.residual, data.weight,
                                       data.segment, q, math.sqrt(max(s2 - q * q / 12, 0.0)))
    unc = uncertainty(names, fr.theta, fr.residual, fr.jacobian, data.n_segments, w, lags,
                      meas)
    unc["uncertainty"]["resolution_pu"] = q
    rms = lambda r: float(np.sqrt(np.sum(r ** 2) / w.sum()))  # noqa: E731
    notes = unc.pop("notes")
    for i, k in enumerate(names):
        if fr.theta[i] <= lo[i] + 1e-6 * (hi[i] - lo[i]) or fr.theta[i] >= hi[i] - 1e-6 * (
                hi[i] - lo[i]):
            notes.append(f"{k} = {fr.theta[i]:.4g} {UNITS[k]} is at its bound "
                         f"{b[k]}: the data push it out of the search box")
    if "by" in names:
        size = max(float(fr.theta[names.index("by")]), FLAT_PU)
        k = reversals(data.y, data.weight, size)
        notes.append(f"backlash: the measured GVO reverses {k} times by more than "
                     f"{size:.2g} pu (the fitted backlash, at least {FLAT_PU:g}): backlash is "
                     "identified from reversals")
        if k < 20:
            notes.append("backlash: fewer than 20 reversals; its interval is unreliable")
    return jsonable(dict(
        fitted={k: float(v) for k, v in zip(names, fr.theta)},
        start={k: float(v) for k, v in zip(names, theta0)},
        bounds={k: list(b[k]) for k in names}, units={k: UNITS[k] for k in names},
        **unc, rms_residual_pu=rms(fr.residual), rms_before_pu=rms(r0),
        data=data.report, starts=fr.starts, notes=notes,
        method=dict(fit="projected Adam (optax) in box coordinates on the smooth model, "
                        f"temperature {opt.temperature_hi:g} -> {opt.temperature_lo:g} pu "
                        f"over {opt.iterations} steps, {opt.starts} start(s); then "
                        f"{opt.gn_steps} Levenberg-Marquardt steps at {opt.temperature_lo:g} "
                        "pu; residual confirmed in exact mode",
                    residual="measured minus simulated GVO [pu], one offset per segment "
                             "removed, settling time and setpoint jumps left out",
                    options=opt._asdict()),
        cost=dict(simulations=fr.simulations + 1, seconds=fr.seconds),
        traces=_traces(data, fr.residual, r0, numerics.output_step)))


def _traces(data: CalibrationData, r, r0, step_s):
    """Measured, fitted and starting GVO [pu] (offsets applied) at the fitted samples."""
    k = np.flatnonzero(data.weight > 0)
    return dict(t_s=k * step_s, measured=data.y[k], fitted=data.y[k] - r[k],
                before=data.y[k] - r0[k], start=None if data.start is None else str(
                    data.start + pd.Timedelta(seconds=float(k[0] * step_s))))
