"""The FCR tests in the time domain: their frequency profiles, the simulated unit's response
(``sim.unit``) and the evaluation of each test (sine fit, Req. 1 step sequence, Req. 2-4 ramps).

Every test starts in the steady state at its initial frequency; the governor sees the frequency
clipped to the product's band (the package's Reading on the FCR-D input band).
"""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from ...model import governor as gv
from ...model.governor import GovernorParams, Mechanics
from ...model.turbine import HydroTurbine
from ...sim.unit import run_unit
from typing import NamedTuple

from .products import (F0, PERIODS, REQ1_BAND, SINE_AMPLITUDE_HZ,
                       STATIONARY_PERIODS, Product, product)


def _error_pu(f_hz, pr: Product):
    """The control error -(f - 50)/50 [pu] of the frequency clipped to the product's band."""
    if pr.band_hz is not None:
        f_hz = np.clip(f_hz, *pr.band_hz)
    return -(np.asarray(f_hz) - F0) / F0


def simulate_response(params: GovernorParams, f_hz, prod="fcr-n", *, mech: Mechanics = Mechanics(),
                      turbine=HydroTurbine(), dt: float = 0.01) -> np.ndarray:
    """dP [pu of rated power, relative to the start] for frequency profiles f_hz [batch, n] (Hz).

    Sampled every dt from t = 0; the unit starts in steady state at f_hz[:, 0] (one value for all
    rows); the governor sees the frequency clipped to the product's band.
    """
    pr = product(prod)
    f_hz = np.atleast_2d(np.asarray(f_hz, np.float64))
    e = _error_pu(f_hz, pr)
    if not np.all(e[:, 0] == e[0, 0]):
        raise ValueError("all profiles of one batch must start at the same frequency")
    cfg = gv.StepConfig.make(dt, mech, "exact")  # a buffer that holds Td; checks mech
    return np.asarray(run_unit(params, jnp.asarray(e), e[0, 0], cfg, turbine, mech))


# --- sine tests
class SineFit(NamedTuple):
    """The least-squares sine of one sine test (Eq. 7-9, §3.4.1)."""

    amplitude: float
    """R, the sine's amplitude [the signal's unit]."""
    phase: float
    """phi [rad] of R sin(w t + phi)."""
    linearity: float
    """Req. 10: ||P_mv - P_est|| / ||P_est - mean(P_est)||, P_mv the signal less its baseline."""


def fit_sine(t, x, period) -> SineFit:
    """Least-squares fit x ~ R sin(w t + phi) + a + b t (the baseline: a constant and a drift)."""
    t = np.asarray(t, np.float64)
    x = np.asarray(x, np.float64)
    w = 2.0 * math.pi / period
    tc = t - t.mean()
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), tc])
    coef, *_ = np.linalg.lstsq(a, x, rcond=None)
    p_est = a[:, :2] @ coef[:2]
    p_mv = x - a[:, 2:] @ coef[2:]
    ratio = float(np.linalg.norm(p_mv - p_est) / np.linalg.norm(p_est - p_est.mean()))
    return SineFit(float(np.hypot(coef[0], coef[1])), float(math.atan2(coef[1], coef[0])), ratio)


def sine_fit(t, x, period):
    """(R, phi [rad]) of ``fit_sine``."""
    r = fit_sine(t, x, period)
    return r.amplitude, r.phase


def sine_profiles(prod="fcr-n", dt: float = 0.01, duration: float = 1200.0, periods=PERIODS):
    """Sine-test frequency profiles [len(PERIODS), n] [Hz] and the fit window of each period.

    f = centre - 0.1 sin(2 pi t / T): the control error -(f - 50)/50 is a sine starting at 0.
    Every row lasts ``duration``; the last ``STATIONARY_PERIODS`` periods are the recorded ones,
    what precedes them (at least 600 s, > 8 time constants of the droop loop's slowest mode for
    Table 3's settings) lets the start transient die out. Returns (t, f, [(i0, i1), ...]).
    """
    pr = product(prod)
    n = int(round(duration / dt))
    t = np.arange(n) * dt
    rows, windows = [], []
    for period in periods:
        k = STATIONARY_PERIODS[PERIODS.index(period)]
        rows.append(pr.centre_hz - SINE_AMPLITUDE_HZ * np.sin(2.0 * math.pi * t / period))
        m = int(round(k * period / dt))
        if duration - k * period < 600.0 - 1e-9:
            raise ValueError("the sine-test duration leaves less than 600 s to settle")
        windows.append((n - m, n))
    return t, np.array(rows), windows


def unwrap_from_longest(periods, phases):
    """Phases [rad] unwrapped over the periods from the longest (whose phase is put in (-pi, pi])."""
    phases = np.asarray(phases, np.float64)
    order = np.argsort(periods)[::-1]
    ph = np.empty_like(phases)
    ph[order] = np.unwrap(phases[order])
    if ph[order[0]] > math.pi:
        ph -= 2 * math.pi
    return ph


def evaluate_sines(records, pr: Product, capacity, references=None) -> dict:
    """F and Req. 10 from sine tests: ``records`` [(period, t, dP [pu]), ...] over their fit windows.

    |F| = (A_P / A_f)(df_FCR / dP_ss,theoretical) (Eq. 7), phase of dP against the control error
    -df (Eq. 8, negative when power lags), unwrapped from the longest period. ``references``:
    the control error's own fit [(A_f [Hz], phase [rad]), ...] per record (a measured log);
    None: the simulated tests' 0.1 sin(w t), (0.1 Hz, 0).
    Returns dict(periods, gain, phase_deg, f (complex), linearity).
    """
    fits = [fit_sine(t, dp, period) for period, t, dp in records]
    if references is None:
        references = [(SINE_AMPLITUDE_HZ, 0.0)] * len(records)
    periods = np.asarray([r[0] for r in records], np.float64)
    gains = np.asarray([(r.amplitude / a_f) * (pr.df_fcr_hz / capacity)
                        for r, (a_f, _) in zip(fits, references)])
    ph = unwrap_from_longest(periods, [r.phase - ph_e for r, (_, ph_e) in zip(fits, references)])
    return dict(periods=periods, gain=gains, phase_deg=np.degrees(ph), f=gains * np.exp(1j * ph),
                linearity=np.asarray([r.linearity for r in fits]))


def sine_tests(params: GovernorParams, prod="fcr-n", *, mech: Mechanics = Mechanics(),
               turbine=HydroTurbine(), dt: float = 0.01, keep_series: bool = False,
               periods=None) -> dict:
    """Simulated sine tests at the product's periods (``Product.periods()``, or ``periods``):
    ``evaluate_sines`` of the last stationary periods of each."""
    pr = product(prod)
    periods = tuple(pr.periods() if periods is None else periods)
    t, f, windows = sine_profiles(pr, dt, periods=periods)
    dp = simulate_response(params, f, pr, mech=mech, turbine=turbine, dt=dt)
    cap = float(pr.capacity_pu(params.bp))
    out = evaluate_sines([(T, t[i0:i1], dp[k, i0:i1]) for k, (T, (i0, i1))
                          in enumerate(zip(periods, windows))], pr, cap)
    if keep_series:
        out["series"] = dict(t=t, f_hz=f, dp=dp, windows=windows)
    return out


def interpolate_response(periods, f_points, w):
    """F between the tested periods: log-gain and unwrapped phase linear in log w (clamped ends)."""
    wp = 2.0 * math.pi / np.asarray(periods, np.float64)
    o = np.argsort(wp)
    lw = np.log(wp[o])
    g = np.interp(np.log(w), lw, np.log(np.abs(f_points[o])))
    ph = np.interp(np.log(w), lw, np.unwrap(np.angle(f_points[o])))
    return np.exp(g) * np.exp(1j * ph)


# --- FCR-N step sequence (Req. 1)
STEP_SEQUENCE = ((50.0, 30.0), (49.95, 30.0), (50.0, 300.0), (49.9, 300.0), (50.1, 300.0),
                 (50.0, 300.0))
"""FCR-N step test: (frequency [Hz], hold [s]); 49.95 Hz is the pre-step that engages backlash."""
STEADY_WINDOW_S = 60.0
"""Req. 1: the stationary level is the mean over the last 60 s of a hold (a reading)."""


def step_profile(dt: float = 0.01):
    n_each = [int(round(h / dt)) for _, h in STEP_SEQUENCE]
    f = np.concatenate([np.full(n, v) for (v, _), n in zip(STEP_SEQUENCE, n_each)])
    return np.arange(f.size) * dt, f, np.cumsum(n_each)


def evaluate_step_sequence(dp, dt, capacity, ends=None) -> dict:
    """Req. 1 (§3.1.1, Eq. 1-2) from dP [pu] of the step sequence: stationary activations at 49.9
    and 50.1 Hz against the baseline 1/2 (P_ss,0 + P_ss,3) of the two 50.0 Hz holds around them.

    Reading: P_ss is the mean over the last 60 s of its 5 min hold (the document defines no
    window). The 49.9 Hz ratio dP_ss,1 / dP_th must lie in [0.95, 1.20]; the 50.1 Hz one,
    mirrored (-dP_ss,2 / dP_th), too. Margin = distance to the nearer edge (fraction of dP_th).
    """
    if ends is None:
        ends = np.cumsum([int(round(h / dt)) for _, h in STEP_SEQUENCE])
    m = int(round(STEADY_WINDOW_S / dt))
    starts = np.concatenate([[0], ends[:-1]])
    level = [float(np.mean(dp[max(e - m, s):e])) if e > s else float("nan")
             for s, e in zip(starts, ends)]
    base = 0.5 * (level[2] + level[5])
    out = dict(p_ss=dict(zip(("0", "1", "2", "3"), level[2:])), baseline=base)
    for key, idx, sign in (("49.9", 3, 1.0), ("50.1", 4, -1.0)):
        ratio = sign * (level[idx] - base) / capacity
        out[key] = dict(ratio=ratio, margin=min(ratio - REQ1_BAND[0], REQ1_BAND[1] - ratio))
    return out


