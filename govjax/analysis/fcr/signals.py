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
from .products import (F0, PERIODS, RAMP_RATE_HZ_S, REQ1_BAND, REQ2_TIME_S, SINE_AMPLITUDE_HZ,
                       STATIONARY_PERIODS, Product, product)


def _error_pu(f_hz, pr: Product):
    """The control error -(f - 50)/50 [pu] of the frequency clipped to the product's band."""
    lo, hi = pr.band_hz
    return -(np.clip(f_hz, lo, hi) - F0) / F0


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
def sine_fit(t, x, period):
    """Least-squares fit x ~ R sin(w t + phi) + a + b t (the baseline: a constant and a drift).

    Returns (R, phi [rad]).
    """
    t = np.asarray(t, np.float64)
    w = 2.0 * math.pi / period
    tc = t - t.mean()
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), tc])
    coef, *_ = np.linalg.lstsq(a, np.asarray(x, np.float64), rcond=None)
    return float(np.hypot(coef[0], coef[1])), float(math.atan2(coef[1], coef[0]))


def sine_profiles(prod="fcr-n", dt: float = 0.01, duration: float = 1200.0):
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
    for period, k in zip(PERIODS, STATIONARY_PERIODS):
        rows.append(pr.centre_hz - SINE_AMPLITUDE_HZ * np.sin(2.0 * math.pi * t / period))
        m = int(round(k * period / dt))
        if duration - k * period < 600.0 - 1e-9:
            raise ValueError("the sine-test duration leaves less than 600 s to settle")
        windows.append((n - m, n))
    return t, np.array(rows), windows


def sine_tests(params: GovernorParams, prod="fcr-n", *, mech: Mechanics = Mechanics(),
               turbine=HydroTurbine(), dt: float = 0.01, keep_series: bool = False) -> dict:
    """Simulated sine tests: F at each test period from the least-squares sine fit.

    |F| = (A_P / A_f)(|df_FCR| / |dP_ss,theoretical|), phase = the fitted phase of dP against the
    control error -df (negative when power lags), unwrapped over the periods from the longest.
    Returns dict(periods, gain, phase_deg, f (complex)).
    """
    pr = product(prod)
    t, f, windows = sine_profiles(pr, dt)
    dp = simulate_response(params, f, pr, mech=mech, turbine=turbine, dt=dt)
    cap = float(pr.capacity_pu(params.bp))
    gains, phases = [], []
    for i, (period, (i0, i1)) in enumerate(zip(PERIODS, windows)):
        r, phi = sine_fit(t[i0:i1], dp[i, i0:i1], period)
        gains.append((r / SINE_AMPLITUDE_HZ) * (pr.df_fcr_hz / cap))
        phases.append(phi)
    phases = np.asarray(phases)
    order = np.argsort(PERIODS)[::-1]            # longest period (phase ~ 0) first
    ph = np.empty_like(phases)
    ph[order] = np.unwrap(phases[order])
    if ph[order[0]] > math.pi:
        ph -= 2 * math.pi
    gains = np.asarray(gains)
    out = dict(periods=np.asarray(PERIODS), gain=gains, phase_deg=np.degrees(ph),
               f=gains * np.exp(1j * ph))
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
    """Req. 1 from dP [pu] of the step sequence: stationary activations at 49.9 and 50.1 Hz.

    Reading: each activation is the mean over the last 60 s of its 5 min hold minus the mean over
    the last 60 s of the preceding 50.0 Hz hold (which follows the 49.95 Hz pre-step, so hysteresis
    is engaged as in a real test). The 49.9 Hz ratio must lie in [0.95, 1.20]; the 50.1 Hz one,
    mirrored (sign flipped), too. Margin = distance to the nearer edge (fraction of capacity).
    """
    if ends is None:
        ends = np.cumsum([int(round(h / dt)) for _, h in STEP_SEQUENCE])
    m = int(round(STEADY_WINDOW_S / dt))
    starts = np.concatenate([[0], ends[:-1]])
    level = [float(np.mean(dp[max(e - m, s):e])) for s, e in zip(starts, ends)]
    base = level[2]
    out = {}
    for key, idx, sign in (("49.9", 3, 1.0), ("50.1", 4, -1.0)):
        ratio = sign * (level[idx] - base) / capacity
        out[key] = dict(ratio=ratio, margin=min(ratio - REQ1_BAND[0], REQ1_BAND[1] - ratio))
    return out


# --- FCR-D ramp tests (Req. 2, 3, 4)
RAMP_PRE_S = 10.0
RAMP_HOLD_S = 600.0
RAMP_AFTER_S = 300.0


def ramp_profiles(prod="fcr-d-up", dt: float = 0.01):
    """FCR-D ramps at 0.24 Hz/s from the band's inner edge (49.9 / 50.1 Hz) to 49.5 / 50.5 Hz and to
    49.0 / 51.0 Hz: 10 s before, the ramp, hold until 610 s, ramp back at 0.24 Hz/s, 300 s after.

    Returns (t, f [2, n], t_activation_start, t_deactivation_start).
    """
    pr = product(prod)
    if pr.direction == 0:
        raise ValueError("ramp tests are FCR-D tests")
    inner = pr.band_hz[1] if pr.direction > 0 else pr.band_hz[0]
    n = int(round((RAMP_PRE_S + RAMP_HOLD_S + RAMP_AFTER_S) / dt))
    t = np.arange(n) * dt
    t0, t1 = RAMP_PRE_S, RAMP_PRE_S + RAMP_HOLD_S
    rows = []
    for depth in (0.4, 1.0):
        dev = np.minimum(RAMP_RATE_HZ_S * np.clip(t - t0, 0, None), depth)
        back = np.clip(depth - RAMP_RATE_HZ_S * (t - t1), 0.0, depth)
        dev = np.where(t < t1, dev, back)
        rows.append(inner - pr.direction * dev)
    return t, np.array(rows), t0, t1


def evaluate_ramp(t, dp_act, capacity, t0, t1=None) -> dict:
    """Req. 2, 3 (and 4 when t1 is given) from the activated power dp_act [pu] (positive = in
    the product's direction) of a ramp test starting at t0 (and ramping back at t1).

    Req. 2: dp_act(t0 + 7.5 s) / capacity >= 0.86.
    Req. 3: integral of dp_act over [t0, t0 + 7.5 s] / capacity >= 3.2 s.
    Reading of Req. 4 (deactivation): the same two criteria on the ramp back, for the power given
    back since t1: dp_act(t1) - dp_act(t1 + 7.5) >= 0.86 capacity, and its energy >= 3.2 s capacity.
    Margins: value - limit (fraction of capacity; seconds for the energies).
    """
    t = np.asarray(t)
    dt = t[1] - t[0]

    def at(tt):
        return float(np.interp(tt, t, dp_act))

    def energy(ta, sign, ref):
        m = (t >= ta - 1e-9) & (t <= ta + REQ2_TIME_S + 1e-9)
        return float(np.trapezoid(sign * (dp_act[m] - ref), dx=dt))

    out = dict(
        req2=at(t0 + REQ2_TIME_S) / capacity,
        req3_s=energy(t0, 1.0, 0.0) / capacity,
    )
    if t1 is not None:
        ref = at(t1)
        out["req4_power"] = (ref - at(t1 + REQ2_TIME_S)) / capacity
        out["req4_energy_s"] = energy(t1, -1.0, ref) / capacity
        out["steady_before_deactivation"] = ref / capacity
    return out


def ramp_tests(params: GovernorParams, prod="fcr-d-up", *, mech: Mechanics = Mechanics(),
               turbine=HydroTurbine(), dt: float = 0.01, keep_series: bool = False) -> dict:
    """Simulated FCR-D ramp tests; Req. 2 and 3 on both ramps (the worse counts), Req. 4 on the
    ramp back from 49.5 / 50.5 Hz (the 49.0 Hz ramp re-enters the band only after 2.1 s)."""
    pr = product(prod)
    t, f, t0, t1 = ramp_profiles(pr, dt)
    dp = simulate_response(params, f, pr, mech=mech, turbine=turbine, dt=dt) * pr.direction
    cap = float(pr.capacity_pu(params.bp))
    shallow = evaluate_ramp(t, dp[0], cap, t0, t1)
    deep = evaluate_ramp(t, dp[1], cap, t0)
    out = dict(shallow=shallow, deep=deep,
               req2=min(shallow["req2"], deep["req2"]),
               req3_s=min(shallow["req3_s"], deep["req3_s"]))
    if keep_series:
        out["series"] = dict(t=t, f_hz=f, dp_act=dp, t0=t0, t1=t1, capacity=cap)
    return out
