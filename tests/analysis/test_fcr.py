"""Nordic FCR prequalification checks (govjax.fcr): hand-known answers, the simulated sine test
against the analytic F(jw), the paper's settings, the differentiable margins and the CLI."""

import json
import math

import control
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from govjax.cli import main as cli_main

import govjax
from govjax.analysis import fcr
from govjax.paper import formulas
from govjax.paper.tables import TABLE3
from govjax.model import governor as gv
from govjax.model.governor import GovernorParams as P, Mechanics
from govjax.model.turbine import HydroTurbine
from govjax.sim.unit import run_unit

NO_BACKLASH = Mechanics(by=0.0)
W = fcr.frequency_grid(400)
WP = 2 * math.pi / np.asarray(fcr.PERIODS)


def _unwrap_by_period(f):
    o = np.argsort(WP)
    ph = np.empty(len(f))
    ph[o] = np.unwrap(np.angle(f[o]))
    return np.degrees(ph)


# ----------------------------------------------------------------------------- grid, by hand
def test_grid_models_static_gain_and_time_constant():
    # G(0) = (dP/df)(f0/Sn)/(Kf f0); time constant 2H/(Kf f0)
    assert abs(complex(fcr.FCR_N_PERFORMANCE.response(0.0)) - 6000 * 50 / 42000 / 0.5) < 1e-12
    assert abs(complex(fcr.FCR_N_STABILITY.response(0.0)) - 6000 * 50 / 23000 / 0.5) < 1e-12
    assert abs(complex(fcr.FCR_D_STABILITY.response(0.0)) - 3625 * 50 / 23000 / 0.5) < 1e-12
    tau = 2 * (120000 / 23000) / 0.5
    g = complex(fcr.FCR_N_STABILITY.response(1 / tau))
    assert abs(np.angle(g, deg=True) + 45) < 1e-9


def test_grid_static_gains_are_the_digest_check_values():
    """G(0) = 14.29 / 26.09 / 8.63 / 15.76 (N perf, N stab, D perf, D stab; FCR.md §3.3)."""
    for grid, g0 in ((fcr.FCR_N_PERFORMANCE, 14.29), (fcr.FCR_N_STABILITY, 26.09),
                     (fcr.FCR_D_PERFORMANCE, 8.63), (fcr.FCR_D_STABILITY, 15.76)):
        assert abs(complex(grid.response(0.0)) - g0) < 0.005


def test_ideal_proportional_unit_requirements_by_hand():
    """F = 1 (power follows the frequency instantly, theoretical droop)."""
    f = np.ones_like(W)
    k, tau = 6000 * 50 / 23000 / 0.5, 2 * (120000 / 23000) / 0.5
    # |1 + G|^2 = ((1 + K)^2 + (w tau)^2) / (1 + (w tau)^2): smallest at the highest w (T = 10 s)
    w = 2 * math.pi / 10
    stab = math.sqrt(((1 + k) ** 2 + (w * tau) ** 2) / (1 + (w * tau) ** 2))
    m = fcr.margins_from_response(f, W)
    assert abs(float(m.stability) - (stab - 0.43 * 0.95)) < 1e-9
    # 0.95 |G/(1+G)| |D| = 0.95 K / sqrt(((1+K)^2 + (w tau)^2)(1 + (70 w)^2)): largest at T = 300 s
    kp_, taup = 6000 * 50 / 42000 / 0.5, 2 * (190000 / 42000) / 0.5
    w = 2 * math.pi / 300
    perf = 0.95 * kp_ / math.sqrt(((1 + kp_) ** 2 + (w * taup) ** 2) * (1 + (70 * w) ** 2))
    assert abs(float(m.performance) - (1 - perf)) < 1e-9
    assert m.stability > 0 and m.performance > 0


def test_first_order_lag_unit_requirements_by_hand():
    """F = 1 / (1 + 10 s): the open loop K / ((1 + jw10)(1 + jw tau)) written out by hand."""
    t1 = 10.0
    f = 1 / (1 + 1j * W * t1)
    k, tau = 6000 * 50 / 23000 / 0.5, 2 * (120000 / 23000) / 0.5
    a, b = 1 + 1j * W * t1, 1 + 1j * W * tau
    stab = np.min(np.abs(a * b + k) / np.abs(a * b))
    kp_, taup = 6000 * 50 / 42000 / 0.5, 2 * (190000 / 42000) / 0.5
    bp_ = 1 + 1j * W * taup
    perf = np.max(0.95 * np.abs(kp_ * a / (a * bp_ + kp_)) / np.abs(1 + 70j * W))
    m = fcr.margins_from_response(f, W)
    assert abs(float(m.stability) - (stab - 0.4085)) < 1e-12
    assert abs(float(m.performance) - (1 - perf)) < 1e-12
    # fast enough for FCR-N performance, but with the grid's own 21 s pole the loop comes within
    # 0.385 of -1 at T ~ 17 s: fails Req. 8 by a little
    assert m.stability < 0 < m.performance
    assert abs(float(m.stability) + 0.0232) < 1e-4
    # FCR-D's Req. 9 uses its own grid (1450 MW per 0.4 Hz, Tab. 7)
    kd, taud = 3625 * 50 / 42000 / 0.5, 2 * (190000 / 42000) / 0.5
    bd = 1 + 1j * W * taud
    perf_d = np.max(0.95 * np.abs(kd * a / (a * bd + kd)) / np.abs(1 + 70j * W))
    assert abs(float(fcr.margins_from_response(f, W, "fcr-d-up").performance)
               - (1 - perf_d)) < 1e-12


def test_measurement_lag_by_hand():
    """F_FME = 1/(1 + jw T): with F = 1 and T_FME = 1 s the loop is K/((1 + jw)(1 + jw tau))."""
    f = np.ones_like(W)
    k, tau = 6000 * 50 / 23000 / 0.5, 2 * (120000 / 23000) / 0.5
    a, b = 1 + 1j * W, 1 + 1j * W * tau
    stab = np.min(np.abs(a * b + k) / np.abs(a * b))
    m = fcr.margins_from_response(f, W, t_fme=1.0)
    assert abs(float(m.stability) - (stab - 0.4085)) < 1e-12
    assert abs(complex(fcr.measurement_response(0.5, 2.0)) - 1 / (1 + 1j)) < 1e-15
    assert complex(fcr.measurement_response(3.0, 0.0)) == 1.0


# ----------------------------------------------------------------------------- evaluators, by hand
def test_sine_fit_recovers_gain_and_phase_with_baseline_and_drift():
    t = np.arange(0, 150, 0.01)
    x = 0.3 * np.sin(2 * np.pi * t / 30 - 0.7) + 0.05 + 1e-3 * t
    r, phi = fcr.sine_fit(t, x, 30.0)
    assert abs(r - 0.3) < 1e-12 and abs(phi + 0.7) < 1e-12


def test_req10_linearity_ratio_by_hand():
    """A third harmonic h cos(3 w t) (even about the window's centre 75 s, so orthogonal to the
    fit's drift as well as to its sine, cosine and constant over whole periods, sampled at the
    midpoints): ||P_mv - P_est|| / ||P_est - mean|| = h (Req. 10: 0.5 passes, 1.5 fails)."""
    t = np.arange(15000) * 0.01 + 0.005
    w = 2 * np.pi / 30
    for h in (0.5, 1.5):
        x = 0.3 * np.sin(w * t) + h * 0.3 * np.cos(3 * w * t) + 0.05
        r = fcr.fit_sine(t, x, 30.0)
        assert abs(r.linearity - h) < 1e-9 and abs(r.amplitude - 0.3) < 1e-9


def _ramp_series(response, dt=0.01):
    t = np.arange(0, 200, dt)
    t0, tr = 10.0, 0.4 / 0.24
    return t, response(t, t0, tr), t0, tr


def test_activation_requirements_instant_and_first_order_by_hand():
    cap = 0.2
    # instantaneous proportional unit on a constant offset 0.03 (the pre-ramp reference)
    inst = lambda t, t0, tr: 0.03 + cap * np.clip((t - t0) / tr, 0, 1)
    t, dp, t0, tr = _ramp_series(inst)
    r = fcr.evaluate_activation(t, dp, cap, t0)
    assert abs(r["req2"] - 1.0) < 1e-12 and abs(r["reference_pu"] - 0.03) < 1e-15
    assert abs(r["req3_s"] - (7.5 - tr / 2)) < 1e-4
    # first-order lag tau = 5 s behind the ramp: x = (t - tau(1 - e^-t/tau))/tr for t < tr,
    # x = 1 - (tau/tr)(e^(tr/tau) - 1) e^(-t/tau) after
    tau = 5.0

    def lag(t, t0, tr):
        s = np.clip(t - t0, 0, None)
        up = (s - tau * (1 - np.exp(-s / tau))) / tr
        after = 1 - (tau / tr) * (np.exp(tr / tau) - 1) * np.exp(-s / tau)
        return cap * np.where(s < tr, up, after)

    t, dp, t0, tr = _ramp_series(lag)
    r = fcr.evaluate_activation(t, dp, cap, t0)
    x75 = 1 - (tau / tr) * (np.exp(tr / tau) - 1) * np.exp(-7.5 / tau)
    # energy: int_0^tr x + int_tr^7.5 x, by hand
    e1 = (tr ** 2 / 2 - tau * tr + tau ** 2 * (1 - np.exp(-tr / tau))) / tr
    e2 = (7.5 - tr) - (tau / tr) * (np.exp(tr / tau) - 1) * tau * (np.exp(-tr / tau) - np.exp(-7.5 / tau))
    assert abs(r["req2"] - x75) < 1e-9
    assert abs(r["req3_s"] - (e1 + e2)) < 1e-5
    assert r["req2"] < fcr.REQ2_FRACTION and r["req3_s"] < fcr.REQ3_ENERGY_S  # 0.735, 2.99 s


def test_deactivation_req4_by_hand_signed_and_positive():
    """Blocks of constant power (dP_th = 0.2, 0 at the ramp's start 30 s): 1.0 on [30.5, 38) s, 0 on [38, 60), 0.8 on
    [60, 80). t_n = 34.4 s, ref = min(1.0, 0.5) = 0.5 dP_th. Signed running integral: +0.5 x 3.6
    = 1.8 s at 38 s, then falling (-0.5 x 22, +0.3 x 14.4): max 1.8 s, passes (<= 2.5 s).
    Positive part only: 1.8 + 0.3 x 14.4 = 6.12 s at 74.4 s, fails. Each jump between two samples
    costs the trapezoid dt/2 x jump height (0.005 s x 0.5 ... 0.8): tolerance 0.01 s."""
    cap, dt = 0.2, 0.001
    t = np.arange(0, 120, dt)
    dp = cap * np.select([(t >= 30.5) & (t < 38), (t >= 60) & (t < 80)], [1.0, 0.8], 0.0)
    r = fcr.evaluate_deactivation(t, dp, cap, 30.0)
    assert r["t_n"] == pytest.approx(34.4) and r["reference_pu"] == pytest.approx(0.1)
    assert abs(r["req4_s"] - 1.8) < 0.01 and abs(r["t_max"] - 38.0) < 0.01
    r = fcr.evaluate_deactivation(t, dp, cap, 30.0, "positive")
    assert abs(r["req4_s"] - 6.12) < 0.01 and abs(r["t_max"] - 74.4) < 0.01


def test_ramp_sequence_of_an_ideal_droop_unit_by_hand():
    """dP = (49.9 - f) / 0.4 dP_th, instantly (one droop for N and D). Tab. 4, reading A.
    Req. 4: ramp 1 reaches 49.45 Hz (1.125 dP_th) at 33.21 s; ref 0.5; from 34.4 s
    +0.625 x 0.5 = 0.3125 s, then ramp 2 (0.09 Hz/s: -0.225 dP_th/s) adds 0.625^2 / 0.45:
    1.18056 s. Req. 2: 0.9 / 0.4 = 2.25 at 697.5 s; Req. 3: 2.25 x 3.75 / 2 + 2.25 x 3.75 =
    12.65625 s. Req. 1: (49.9 - 49.5) / 0.4 = 1. Req. 1b: P_7 - P_6 = 0.75 dP_th =
    dP_N,th + 0.5 dP_D,th; P_8 - P_6 = 0.275 dP_th = dP_N,th + 0.025 dP_D,th: both 1."""
    pr = fcr.product("fcr-d-up")
    t, f = fcr.ramp_profile(pr, 0.01)
    bp = 0.04
    cap = float(pr.capacity_pu(bp))
    r = fcr.evaluate_ramps(t, cap * (49.9 - f) / 0.4, pr, bp)
    assert abs(r["deactivation"]["req4_s"] - (0.3125 + 0.625 ** 2 / 0.45)) < 1e-6
    assert abs(r["activation"]["req2"] - 2.25) < 1e-12
    assert abs(r["activation"]["req3_s"] - 2.25 * 3.75 * 1.5) < 1e-9
    assert abs(r["req1"] - 1.0) < 1e-12
    for x, a in ((7, 0.5), (8, 0.025)):
        assert abs(r[f"req1b_{x}"]["a"] - a) < 1e-12
        assert abs(r[f"req1b_{x}"]["ratio"] - 1.0) < 1e-9
    # the sequence: ramp 1 ends at 30 + 0.45 / 0.14 s (reading A), 33.1 s as printed (B)
    assert fcr.ramp_times("rate")[0][1] == pytest.approx(30 + 0.45 / 0.14)
    assert fcr.ramp_times("printed")[6][1] == 1050.8
    assert float(np.interp(697.0, t, f)) == pytest.approx(49.0)
    _, fd = fcr.ramp_profile("fcr-d-down", 0.01)
    np.testing.assert_allclose(fd, 100.0 - f, atol=1e-12)


def test_step_sequence_evaluator_by_hand():
    """Levels per hold (x 0.05 pu): 50.0 Hz 0.2 before, 0.4 after (a drift); baseline
    1/2 (P_ss,0 + P_ss,3) = 0.3 (Eq. 1-2): 49.9 Hz at 1.4 gives 1.1, 50.1 Hz at -0.6 gives 0.9
    mirrored. With the old baseline P_ss,0 alone they would be 1.2 and 0.8."""
    dt = 0.5
    t, f, ends = fcr.step_profile(dt)
    starts = np.concatenate([[0], ends[:-1]])
    dp = np.zeros(f.size)
    for k, v in enumerate((0.0, 0.5, 0.2, 1.4, -0.6, 0.4)):
        dp[starts[k]:ends[k]] = 0.05 * v
    r = fcr.evaluate_step_sequence(dp, dt, 0.05, ends)
    assert abs(r["baseline"] - 0.015) < 1e-15
    assert abs(r["49.9"]["ratio"] - 1.1) < 1e-12 and abs(r["49.9"]["margin"] - 0.1) < 1e-12
    assert abs(r["50.1"]["ratio"] - 0.9) < 1e-12 and abs(r["50.1"]["margin"] + 0.05) < 1e-12


# ----------------------------------------------------------------------------- describing functions
def test_describing_functions_match_the_paper_formulas():
    a = 0.002
    for d in (0.0, 0.0001, 0.0005, 0.0019, 0.003):
        assert abs(float(fcr.describing_dead_zone(d, a)) - formulas.describing_dead_zone(d, a)) < 1e-12
        # the numerical (biased) route agrees with the closed form at zero bias
        assert abs(float(fcr.describing_dead_zone(d, a, centre=1e-15))
                   - formulas.describing_dead_zone(d, a)) < 1e-5
    for wdt in (0.0, 0.0002, 0.001, 0.0039, 0.005):
        assert abs(complex(fcr.describing_play(wdt, a))
                   - complex(formulas.describing_floating_dead_zone(wdt, a))) < 1e-12
    # the FCR-D centre (49.7 Hz) is far outside any Table 4 dead zone: no effect
    assert abs(float(fcr.describing_dead_zone(0.0005, a, centre=0.006)) - 1.0) < 1e-12


def test_linear_f_reduces_to_the_paper_pi_gain():
    """Without lag, delay and turbine, |F| = bp G_PI of eq. (6)."""
    mech = Mechanics(ty=1e-9, by=0.0, td=0.0)
    for kp, ki in ((1.0, 5 / 12), (5.0, 25 / 12)):
        for period in (10.0, 60.0, 300.0):
            f = fcr.unit_response(P(kp=kp, ki=ki), 2 * math.pi / period, mech=mech,
                                  turbine=fcr.HydroTurbine(0.0))
            assert abs(abs(complex(f)) - 0.04 * formulas.gain_pi(kp, ki, 0.04, period)) < 1e-7
    assert abs(complex(fcr.unit_response(P(), 1e-9)) - 1) < 1e-6   # full activation at w -> 0


# ----------------------------------------------------------------------------- python-control
S = control.tf("s")
DELAY_PADE = control.tf(*control.pade(Mechanics().td, 6))
W_FINE = np.geomspace(2 * math.pi / 300, 2 * math.pi / 10, 5000)   # periods 300 ... 10 s


def _grid_tf(dp_mw, df_hz, sn_mw, ek_mws):
    """The requirements' grid: G(s) = (dP/df)(f0/Sn) / (2 H s + Kf f0), H = Ek/Sn, f0 = 50 Hz,
    Kf = 0.01 /Hz (input FCR power per dP, output frequency per df)."""
    return (dp_mw / df_hz) * (50.0 / sn_mw) / (2.0 * (ek_mws / sn_mw) * S + 0.01 * 50.0)


G_STAB_N = _grid_tf(600.0, 0.1, 23_000.0, 120_000.0)
G_PERF_N = _grid_tf(600.0, 0.1, 42_000.0, 190_000.0)
G_STAB_D = _grid_tf(1450.0, 0.4, 23_000.0, 120_000.0)
G_PERF_D = _grid_tf(1450.0, 0.4, 42_000.0, 190_000.0)
W_FINE_D = np.geomspace(2 * math.pi / 70, 2 * math.pi / 10, 5000)   # FCR-D: periods 70 ... 10 s
D_REQ9 = 1 / (70 * S + 1)


def _control_unit(p, mech=Mechanics(), tw=1.5):
    """F(s) built with python-control from the block diagram of docs/model.md: the PI with the
    servo lag and the delay (Pade, order 6) in the droop feedback bp, the linear filter ahead,
    the turbine (1 - Tw s)/(1 + 0.5 Tw s) after; times bp (F = 1 at s = 0)."""
    forward = (p.kp + p.ki / S) * (1 / (mech.ty * S + 1)) * DELAY_PADE
    governor = control.feedback(forward, p.bp)                   # y / e_f
    return p.bp * (1 / (p.tf * S + 1)) * governor * ((1 - tw * S) / (1 + 0.5 * tw * S))


def test_pade_delay_is_exact_on_the_tested_periods():
    delay = control.frequency_response(DELAY_PADE, W_FINE).complex
    assert np.max(np.abs(delay - np.exp(-1j * W_FINE * Mechanics().td))) < 1e-12


@pytest.mark.parametrize("params", [r.settings for r in TABLE3] + [P(tf=2.0)],
                         ids=[f"table3-{k + 1}" for k in range(len(TABLE3))] + ["tf2"])
def test_linear_f_and_margins_match_python_control(params):
    """F(jw) to 1e-6 relative on govjax's grid; Req. 8 (FCR-N, FCR-D up) and Req. 9 (FCR-N
    10-300 s, FCR-D up 10-70 s) margins to 2e-3 on 5000-point grids of python-control's own,
    with T_FME 0 and 1 s (F_FME = 1/(1 + s T_FME) as a python-control system)."""
    f_sys = _control_unit(params)
    f_ref = control.frequency_response(f_sys, W).complex
    f = np.asarray(fcr.unit_response(params, W))
    assert np.max(np.abs(f - f_ref) / np.abs(f_ref)) < 1e-6

    for t_fme in (0.0, 1.0):
        fm = f_sys * control.tf([1.0], [t_fme, 1.0])

        def stability(grid, w):
            return np.min(control.frequency_response(1 + fm * grid, w).magnitude) - 0.95 * 0.43

        def perf(grid, w):
            return 1 - np.max(0.95 * control.frequency_response(
                control.feedback(grid, fm) * D_REQ9, w).magnitude)

        m = fcr.fcr_margins(params, t_fme=t_fme)
        assert abs(float(m.stability) - stability(G_STAB_N, W_FINE)) < 2e-3
        assert abs(float(m.performance) - perf(G_PERF_N, W_FINE)) < 2e-3
        md = fcr.fcr_margins(params, "fcr-d-up", t_fme=t_fme)
        assert abs(float(md.stability) - stability(G_STAB_D, W_FINE_D)) < 2e-3
        assert abs(float(md.performance) - perf(G_PERF_D, W_FINE_D)) < 2e-3


def test_encirclements_match_python_control_closed_loop_poles():
    """Encirclements of -1 by F F_FME G_stab = unstable poles of the closed loop 1/(1 + F G)
    (python-control, delay by Pade order 6): Kp 0, Ki 5 has two; Table 1 and Table 3 row 4 none."""
    for p, n in ((P(kp=0.0, ki=5.0), 2), (P(), 0), (P(kp=5.0, ki=10 / 12), 0)):
        for prod, grid in (("fcr-n", G_STAB_N), ("fcr-d-up", G_STAB_D)):
            loop = control.feedback(1, _control_unit(p) * control.tf([1.0], [1.0, 1.0]) * grid)
            unstable = int(np.sum(np.real(control.poles(loop)) > 1e-9))
            assert unstable == n
            assert fcr.encirclements(p, prod, t_fme=1.0) == n


def test_turbine_step_is_exact_for_a_ramp():
    """First-order hold: a GVO ramp y = t is linear between samples, so the samples are those of
    the exact ramp response of (1 - Tw s)/(1 + 0.5 Tw s), dP = t - 3 tau (1 - e^(-t/tau)),
    tau = Tw/2 (by hand: dP = 3 q - 2 y with q the lag's ramp response)."""
    turbine, dt = HydroTurbine(1.5), 0.05
    t = np.arange(1, 201) * dt
    state, out = turbine.init(0.0), []
    for y in t:
        state, dp = turbine.step(state, y, dt)
        out.append(float(dp))
    np.testing.assert_allclose(out, t - 1.5 * 1.5 * (1 - np.exp(-t / 0.75)), rtol=0, atol=1e-12)


def test_unit_held_at_its_steady_state_stays_there():
    """sim.unit: a constant error from its own steady state (dead zone, floating dead zone and
    backlash engaged) moves nothing: dP = 0 throughout."""
    p = P(kp=3.0, ki=0.8, dead_zone=0.0001, floating_dead_zone=0.0002)
    cfg = gv.StepConfig.make(0.01, Mechanics(), "exact")
    e0 = 0.002
    dp = np.asarray(run_unit(p, jnp.full((1, 3000), e0), e0, cfg, HydroTurbine()))
    assert np.max(np.abs(dp)) < 1e-15


# ----------------------------------------------------------------------------- simulated vs analytic
@pytest.mark.parametrize("params", [P(), P(kp=5.0, ki=25 / 12), P(kp=5.0, ki=5 / 12), P(tf=2.0)],
                         ids=["table1", "kp5-ki25/12", "kp5-ki5/12", "tf2"])
def test_simulated_sine_test_recovers_analytic_F(params):
    """Backlash and dead zones off: gain within 1 %, phase within 1 degree, every period."""
    s = fcr.sine_tests(params, mech=NO_BACKLASH)
    f = np.asarray(fcr.unit_response(params, WP, mech=NO_BACKLASH))
    assert np.all(np.abs(s["gain"] / np.abs(f) - 1) < 0.01)
    assert np.all(np.abs(s["phase_deg"] - _unwrap_by_period(f)) < 1.0)
    # in fact much closer: the governor's zero-order hold costs dt/2 of phase
    assert np.all(np.abs(s["gain"] / np.abs(f) - 1) < 1e-3)
    assert np.all(np.abs(s["phase_deg"] - _unwrap_by_period(f)) < 0.25)


@pytest.mark.parametrize("params", [P(dead_zone=0.0005), P(floating_dead_zone=0.001)],
                         ids=["dead-zone", "floating-dead-zone"])
def test_simulated_sine_test_with_dead_zones_matches_describing_function(params):
    """The dead zones act on the test sine itself: their describing function is the exact
    first harmonic, so without backlash the sim still recovers the analytic F."""
    s = fcr.sine_tests(params, mech=NO_BACKLASH)
    f = np.asarray(fcr.unit_response(params, WP, mech=NO_BACKLASH))
    assert np.all(np.abs(s["gain"] / np.abs(f) - 1) < 0.01)
    assert np.all(np.abs(s["phase_deg"] - _unwrap_by_period(f)) < 1.0)
    ign = np.asarray(fcr.unit_response(params, WP, mech=NO_BACKLASH, filters_mode="ignore"))
    assert np.min(np.abs(s["gain"] / np.abs(ign) - 1)) > 0.05     # ignoring them would not do


# ----------------------------------------------------------------------------- paper settings
def test_table1_settings_fcr_n():
    """Table 1 (EP1): full check, simulated (with backlash) beside linear."""
    rep = fcr.assess(P(), t_fme=0.0)
    s8, l8 = rep.requirement("Req. 8"), rep.requirement("Req. 8", "linear")
    s9, l9 = rep.requirement("Req. 9"), rep.requirement("Req. 9", "linear")
    # python-control gives 0.3615 and 1.3773 (test_linear_f_and_margins_match_python_control)
    assert abs(l8.value - 0.3615) < 5e-4 and abs(l9.value - 1.3773) < 5e-4
    assert not (l8.passed or l9.passed or s8.passed or s9.passed)
    # the backlash (0.00029 pu) makes both a little worse, not a lot
    assert 0 < l8.value - s8.value < 0.05 and 0 < s9.value - l9.value < 0.1
    # Req. 1 passes; 5 min is not quite enough for the droop loop (time constant ~62 s) to settle
    r1 = [r for r in rep.requirements if r.id == "Req. 1"]
    assert all(r.passed for r in r1) and all(0.96 < r.value < 1.0 for r in r1)
    d = rep.as_dict()
    assert d["normalisation"]["capacity_pu"] == pytest.approx(0.05)
    assert len(d["sine_tests"]) == 10 and d["passed"] is False and d["t_fme_s"] == 0.0
    assert all(r["source"].startswith("§") for r in d["requirements"])
    json.dumps(d)


def test_table3_row4_passes_without_and_fails_with_the_measurement_lag():
    m = fcr.fcr_margins(P(kp=5.0, ki=10 / 12), t_fme=0.0)
    assert m.stability > 0.05 and m.performance > 0.3
    m = fcr.fcr_margins(P(kp=5.0, ki=10 / 12))        # T_FME 1 s (default): Req. 8 fails
    assert m.stability < 0 < m.performance
    m = fcr.fcr_margins(P(kp=5.0, ki=25 / 12), t_fme=0.0)   # faster integral: unstable by Req. 8
    assert m.stability < 0 < m.performance


@pytest.mark.parametrize("prod", sorted(fcr.PRODUCTS))
def test_unstable_setting_fails_every_product(prod):
    """Kp 0, Ki 5: the closed loop with the grid has two unstable poles; its distance to -1
    passes Req. 8, but the encirclement check does not, on both bases."""
    rep = fcr.assess(P(kp=0.0, ki=5.0), prod)
    assert not rep.passed and not rep.as_dict()["passed_linear"]
    for basis in ("simulated", "linear"):
        poles = [r for r in rep.requirements if r.id == "Req. 8" and r.basis == basis
                 and "poles" in r.name]
        assert poles[0].value == 2.0 and not poles[0].passed
    assert rep.requirement("Req. 8").passed        # min |1 + F G| alone would pass it


def test_defaults_pass_req4_on_fcr_d_up_and_down_mirrors_up():
    up = fcr.assess(P(), "fcr-d-up")
    r4 = up.requirement("Req. 4")
    assert r4.passed and 0 < r4.value < 2.5
    down = fcr.assess(P(), "fcr-d-down")
    for a, b in zip(up.requirements, down.requirements):
        if a.basis == "simulated" and a.id in ("Req. 1", "Req. 1b", "Req. 2", "Req. 3", "Req. 4"):
            assert b.value == pytest.approx(a.value, abs=1e-12)
    cap = up.as_dict()["capacity"]
    assert cap["k"] == min(cap["k_ss"], cap["k_dyn"])
    assert cap["k_dyn"] <= up.requirement("Req. 2").value / 0.86 + 1e-12


def test_req1_dead_zones_by_hand():
    """Without backlash the step sequence is linear after the filters: a dead zone of half width
    0.0002 pu delivers (0.002 - 0.0002)/0.002 = 0.9 of the no-filter activation (up to what is
    left of the pre-step's transient, which the dead zone scales by 0.8 instead). The
    floating dead zone of total width 0.0002 pu trails its input by half its width, 0.0001 pu =
    0.05 of the 0.002 pu step: +0.05 at P_ss,0 (after the pre-step from below), -0.05 at P_ss,3
    (after 50.1 Hz), so the baseline 1/2 (P_ss,0 + P_ss,3) is 0, and 49.9 Hz and 50.1 Hz each
    deliver 1 - 0.05 = 0.95 (with P_ss,0 alone as baseline it would be 0.90 and 1.00)."""
    t, f, ends = fcr.step_profile()
    cap = 0.05

    def ratios(p):
        dp = fcr.simulate_response(p, f[None], mech=NO_BACKLASH)[0]
        r = fcr.evaluate_step_sequence(dp, 0.01, cap, ends)
        return r["49.9"]["ratio"], r["50.1"]["ratio"]

    up0, down0 = ratios(P())
    up, down = ratios(P(dead_zone=0.0002))
    assert abs(up / up0 - 0.9) < 1e-3 and abs(down / down0 - 0.9) < 1e-3
    up, down = ratios(P(floating_dead_zone=0.0002))
    assert abs(up / up0 - 0.95) < 0.01 and abs(down / down0 - 0.95) < 0.01


# ----------------------------------------------------------------------------- differentiable margins
NAMES = P._fields


@pytest.mark.parametrize("temperature", [None, 0.02])
def test_fcr_margins_gradient_matches_finite_differences(temperature):
    base = P(kp=2.0, ki=0.6, bp=0.05, tf=0.5, dead_zone=0.0001, floating_dead_zone=0.0002)

    def fn(x):
        return jnp.stack(fcr.fcr_margins(P(*x), temperature=temperature, n_grid=300))

    x0 = jnp.array(base, dtype=jnp.float64)
    jac = np.asarray(jax.jit(jax.jacfwd(fn))(x0))
    jac_r = np.asarray(jax.jit(jax.jacrev(fn))(x0))
    np.testing.assert_allclose(jac, jac_r, rtol=1e-9, atol=1e-12)
    f = jax.jit(fn)
    for i, name in enumerate(NAMES):
        h = 1e-6 * max(1e-3, abs(float(x0[i])))
        fd = (np.asarray(f(x0.at[i].add(h))) - np.asarray(f(x0.at[i].add(-h)))) / (2 * h)
        np.testing.assert_allclose(jac[:, i], fd, rtol=2e-4, atol=1e-5, err_msg=name)


def test_fcr_margins_smooth_is_a_lower_bound():
    p = P(kp=3.0, ki=0.8)
    hard = fcr.fcr_margins(p)
    soft = fcr.fcr_margins(p, temperature=0.01)
    assert soft.stability <= hard.stability < soft.stability + 0.01 * math.log(400) + 1e-12
    assert soft.performance <= hard.performance


# ----------------------------------------------------------------------------- CLI
def test_cli_json_and_plot(tmp_path, capsys):
    out = tmp_path / "fcr.png"
    assert cli_main(["fcr", "--kp", "5", "--ki", str(10 / 12), "--json", "--plot", str(out)]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["product"] == "fcr-n" and res["files"] == [str(out)]
    ids = {(r["id"], r["basis"]) for r in res["requirements"]}
    assert {("Req. 1", "simulated"), ("Req. 8", "simulated"), ("Req. 9", "simulated"),
            ("Req. 8", "linear"), ("Req. 9", "linear")} <= ids
    for r in res["requirements"]:
        assert set(r) >= {"value", "limit", "passed", "margin"}
    assert out.stat().st_size > 20_000


def test_cli_register_and_table(capsys):
    import argparse

    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="command")
    from govjax.cli import fcr as fcr_cli

    fcr_cli.register(sub, lambda p: p.add_argument("--json", action="store_true"))
    args = ap.parse_args(["fcr", "--product", "fcr-d-up", "--kp", "3", "--ki", "2"])
    res = args.func(args)
    text = capsys.readouterr().out
    assert "Req. 2" in text and "Req. 4" in text and "FAIL" in text
    assert res["product"] == "fcr-d-up" and res["passed"] is False
    assert cli_main(["fcr", "--bp", "-1"]) == 2


@pytest.mark.parametrize("params", [r.settings for r in TABLE3[:2]] + [TABLE3[4].settings],
                         ids=["table3-1", "table3-2", "table3-5"])
def test_tuner_req1_settling_matches_the_simulated_step_sequence(params):
    """The tuner's closed-form Req. 1 ratios (slow mode of the PI with droop) against the exact
    simulated step sequence without backlash: within 1.5e-3 (measured 1e-3: servo, delay and
    turbine left out)."""
    from govjax.analysis.tuning.constraints import req1_settling_ratios

    t, f, ends = fcr.step_profile()
    dp = fcr.simulate_response(params, f[None], mech=NO_BACKLASH)[0]
    r = fcr.evaluate_step_sequence(dp, 0.01, float(fcr.product("fcr-n").capacity_pu(params.bp)),
                                   ends)
    up, down = (float(x) for x in req1_settling_ratios(params))
    assert abs(up - r["49.9"]["ratio"]) < 1.5e-3 and abs(down - r["50.1"]["ratio"]) < 1.5e-3
