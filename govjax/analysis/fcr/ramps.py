"""The FCR-D fast-ramp sequence (§3.1.2, Tab. 4) and its requirements: Req. 1 on ramps 3-4,
Req. 1b (FCR-N + FCR-D) on ramps 6-8, Req. 2 and 3 on ramp 5, Req. 4 (deactivation) on ramps 1-2.

Every evaluator takes the time t [s] and the power dP [pu of rated power] in the product's
direction (positive = activation: up for FCR-D up, down for FCR-D down), so that a simulated test
and a measured log go through the same code.
"""

from __future__ import annotations

import numpy as np

from ...model.governor import GovernorParams, Mechanics
from ...model.turbine import HydroTurbine
from .products import (F0, RAMP_READINGS, RAMP_SEQUENCE, RAMP_START_HZ, REQ2_TIME_S,
                       REQ4_DELAY_S, REQ4_ENERGY_S, REQ4_REF_FRACTION, REQ4_WINDOW_S, Product,
                       product)
from .signals import STEADY_WINDOW_S, simulate_response
from ...defaults import REQ4_INTEGRANDS



def ramp_times(reading: str = "rate") -> list:
    """[(start, end, target_up [Hz], hold_to), ...] of ramps 1 ... 8 (Tab. 4).

    Reading A ("rate", recommended): end = start + |target - previous| / rate. Reading B
    ("printed"): the printed end times.
    """
    if reading not in RAMP_READINGS:
        raise ValueError(f"ramp reading must be one of {RAMP_READINGS}, got {reading!r}")
    out, prev = [], RAMP_START_HZ
    for start, printed, rate, target, hold in RAMP_SEQUENCE:
        end = start + abs(target - prev) / rate if reading == "rate" else printed
        out.append((start, end, target, hold))
        prev = target
    return out


def ramp_profile(prod="fcr-d-up", dt: float = 0.01, reading: str = "rate"):
    """(t, f [Hz]) of the whole sequence, sampled every dt from 0 to the end of ramp 8's hold.

    FCR-D down mirrors the frequencies about 50 Hz.
    """
    pr = product(prod)
    if pr.direction == 0:
        raise ValueError("ramp tests are FCR-D tests; choose fcr-d-up or fcr-d-down")
    times = ramp_times(reading)
    tk, fk = [0.0], [RAMP_START_HZ]
    for start, end, target, _ in times:
        tk += [start, end]
        fk += [fk[-1], target]
    n = int(round(times[-1][3] / dt)) + 1
    t = np.arange(n) * dt
    f = np.interp(t, tk, fk)
    if pr.direction < 0:
        f = 2.0 * F0 - f
    return t, f


def _at(t, x, tt) -> float:
    return float(np.interp(tt, t, x))


def _window_mean(t, x, t_end, width=None) -> float:
    """Mean of x over the last ``width`` s (STEADY_WINDOW_S) before t_end."""
    width = STEADY_WINDOW_S if width is None else width
    m = (t > t_end - width - 1e-9) & (t <= t_end + 1e-9)
    return float(np.mean(x[m]))


def _integral(t, x, ta, tb) -> float:
    m = (t >= ta - 1e-9) & (t <= tb + 1e-9)
    return float(np.trapezoid(x[m], t[m]))


def stationary_levels(t, dp_act, reading: str = "rate") -> dict:
    """P_ss,k [pu]: the mean of the last 60 s of each ramp's hold (the digest's reading of the
    undefined window), keys "3" ... "8"."""
    return {str(k + 1): _window_mean(t, dp_act, hold) for k, (_, _, _, hold)
            in enumerate(ramp_times(reading)) if k >= 2}


def evaluate_req1(levels, pr: Product, bp) -> dict:
    """Req. 1 (ramps 3-4) and Req. 1b (ramps 6 -> 7, 6 -> 8) ratios from ``stationary_levels``.

    Req. 1: (P_ss,3 - P_ss,4) / dP_th in [0.95, 1.20] (activation direction; mirrored for down).
    Req. 1b: (P_ss,X - P_ss,6) / T_X in [0.95, 1.20], T_X = dP_N,th + a dP_D,th,
    a = |df_X - 0.1| / 0.4 (0.5 for ramp 7, 0.025 for ramp 8).
    """
    cap_d = float(pr.capacity_pu(bp))
    cap_n = float(product("fcr-n").capacity_pu(bp))
    out = dict(req1=(levels["3"] - levels["4"]) / cap_d)
    times = ramp_times()
    f6 = times[5][2]
    for x in (7, 8):
        df = abs(times[x - 1][2] - f6)
        a = abs(df - 0.1) / 0.4
        target = cap_n + a * cap_d
        out[f"req1b_{x}"] = dict(ratio=(levels[str(x)] - levels["6"]) / target, a=a,
                                 target_pu=target)
    return out


def evaluate_activation(t, dp_act, capacity, t0) -> dict:
    """Req. 2 and 3 (§3.1.2, Eq. 4) of the ramp starting at t0 (ramp 5), dP relative to the power
    just before the ramp (reading A of the reference; B, a logged setpoint, is not available):
    req2 = dP(t0 + 7.5 s) / dP_th, req3_s = integral of dP over [t0, t0 + 7.5 s] / dP_th [s]."""
    t = np.asarray(t, np.float64)
    ref = _at(t, dp_act, t0)
    d = np.asarray(dp_act) - ref
    return dict(req2=_at(t, d, t0 + REQ2_TIME_S) / capacity,
                req3_s=_integral(t, d, t0, t0 + REQ2_TIME_S) / capacity, reference_pu=ref)


def evaluate_deactivation(t, dp_act, capacity, t_start, integrand: str = "signed") -> dict:
    """Req. 4 (§3.1.2, Fig. 5) on ramps 1-2 starting at t_start (ramp 1).

    dP relative to the power at t_start; t_n = t_start + 4.4 s; ref = min(|dP(t_n)|, 0.5 dP_th);
    value = max over k in [t_n, t_n + 40 s] of the integral of (dP - ref) from t_n to k, divided
    by dP_th [s] (<= 2.5 s passes). ``integrand`` "positive" integrates max(dP - ref, 0) instead.
    """
    if integrand not in REQ4_INTEGRANDS:
        raise ValueError(f"Req. 4 integrand must be one of {REQ4_INTEGRANDS}, got {integrand!r}")
    t = np.asarray(t, np.float64)
    d = np.asarray(dp_act) - _at(t, dp_act, t_start)
    tn = t_start + REQ4_DELAY_S
    ref = min(abs(_at(t, d, tn)), REQ4_REF_FRACTION * capacity)
    m = (t >= tn - 1e-9) & (t <= tn + REQ4_WINDOW_S + 1e-9)
    x = d[m] - ref
    if integrand == "positive":
        x = np.maximum(x, 0.0)
    tm = t[m]
    run = np.concatenate([[0.0], np.cumsum(0.5 * (x[1:] + x[:-1]) * np.diff(tm))])
    k = int(np.argmax(run))
    return dict(req4_s=float(run[k]) / capacity, t_n=tn, reference_pu=ref,
                dp_tn=_at(t, d, tn), t_max=float(tm[k]), integrand=integrand,
                limit_s=REQ4_ENERGY_S)


def evaluate_ramps(t, dp_act, pr: Product, bp, reading: str = "rate",
                   integrand: str = "signed") -> dict:
    """Every ramp requirement from one run of the sequence (``ramp_profile``)."""
    times = ramp_times(reading)
    cap = float(pr.capacity_pu(bp))
    levels = stationary_levels(t, dp_act, reading)
    out = dict(levels=levels, capacity_pu=cap, reading=reading)
    out.update(evaluate_req1(levels, pr, bp))
    out["activation"] = evaluate_activation(t, dp_act, cap, times[4][0])
    out["req2"], out["req3_s"] = out["activation"]["req2"], out["activation"]["req3_s"]
    out["deactivation"] = evaluate_deactivation(t, dp_act, cap, times[0][0], integrand)
    return out


def ramp_tests(params: GovernorParams, prod="fcr-d-up", *, mech: Mechanics = Mechanics(),
               turbine=HydroTurbine(), dt: float = 0.01, reading: str = "rate",
               integrand: str = "signed", keep_series: bool = False) -> dict:
    """The simulated ramp sequence: the unit (one droop for FCR-N and FCR-D, frequency not
    clipped) from steady state at 49.9 Hz (50.1 Hz), ``evaluate_ramps`` of its response."""
    pr = product(prod)
    t, f = ramp_profile(pr, dt, reading)
    dp = simulate_response(params, f[None], pr, mech=mech, turbine=turbine, dt=dt)[0]
    out = evaluate_ramps(t, dp * pr.direction, pr, params.bp, reading, integrand)
    if keep_series:
        out["series"] = dict(t=t, f_hz=f, dp_act=dp * pr.direction,
                             capacity=out["capacity_pu"], times=ramp_times(reading))
    return out
