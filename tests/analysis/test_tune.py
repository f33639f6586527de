"""The tuner: parameterisation, constraints, stability, and a small problem with a known optimum.

Short records and coarse numerics (dt 0.05 s) keep this fast; the week-long runs are in
experiments/.
"""

import json
import math

import numpy as np
import pytest

from govjax import GovernorParams as P, Mechanics, Numerics

from govjax.model.linear import stability
from govjax.paper import formulas as F
from govjax.analysis import tuning as T
from govjax.cli import main

from helpers import study

NU = Numerics(dt=0.05, input_interp="linear")
IDEAL = Mechanics(ty=0.1, by=0.0, td=0.0)
A = 0.00035


def sine(hours, amplitude=A, period=60.0):
    t = np.arange(0, hours * 3600 + 1.0)
    return amplitude * np.sin(2 * np.pi * t / period)


# ---------------------------------------------------------------- names, bounds, parameterisation
def test_parameter_names_and_bounds_are_validated():
    assert T.parse_params("kp, ki,floating-dead-zone") == ("kp", "ki", "floating_dead_zone")
    with pytest.raises(ValueError, match="unknown parameter name.*'ty'"):
        T.parse_params("kp,ty")
    with pytest.raises(ValueError, match="twice"):
        T.parse_params("kp,kp")
    assert T.parse_bounds("kp=0:5, ki=0.1:2") == {"kp": (0.0, 5.0), "ki": (0.1, 2.0)}
    with pytest.raises(ValueError, match="NAME=LO:HI"):
        T.parse_bounds("kp=0-5")
    with pytest.raises(ValueError, match="unknown parameter name 'foo'"):
        T.parse_bounds("foo=0:1")
    with pytest.raises(ValueError, match="lo < hi"):
        T.Space.make(("kp",), {"kp": (2.0, 1.0)})
    with pytest.raises(ValueError, match="pu of 50 Hz"):
        T.Space.make(("floating_dead_zone",), {"floating_dead_zone": (0.0, 0.05)})


def test_bounds_that_exclude_the_start_are_refused_clearly():
    sp = T.Space.make(("kp", "ki"), {"kp": (2.0, 5.0)})
    with pytest.raises(ValueError, match=r"bounds exclude the start: kp = 1 is outside its "
                                         r"bounds 2:5"):
        sp.check_start(P())


def test_the_parameterisation_maps_the_box_and_round_trips():
    sp = T.Space.make(("kp", "ki", "tf", "floating_dead_zone"))
    u = np.array([[0.0] * 4, [0.5] * 4, [1.0] * 4])
    th = np.asarray(sp.theta(u))
    np.testing.assert_allclose(th[0], sp.lo)
    np.testing.assert_allclose(th[2], sp.hi)
    assert th[1, 1] == pytest.approx(math.sqrt(0.05 * 5.0))  # ki on a log scale
    x = np.array([1.0, 5 / 12, 2.0, 0.0004])
    np.testing.assert_allclose(np.asarray(sp.theta(sp.u_of_theta(x))), x, rtol=1e-12)
    # a start on a bound begins just inside it; tiny filter values are reported as off
    u0 = sp.u_of_theta(sp.theta_of(P()))
    assert np.all((u0 > 0) & (u0 < 1))
    s = sp.settings(np.asarray(sp.theta(u0)))
    assert s.tf == 0.0 and s.floating_dead_zone == 0.0 and s.kp == pytest.approx(1.0)


def test_optimiser_iterates_stay_in_the_box(sine_problem):
    _, pr = sine_problem
    res = T.optimise(pr, np.array([[0.99, 0.99], [0.01, 0.01]]),
                     T.Spec.make(2, a_w=0.0, a_s=1.0), iterations=4)
    th = np.array([h["theta"] for h in res.history])
    assert np.all(th >= np.array(pr.space.lo) - 1e-12) and np.all(th <= np.array(pr.space.hi) + 1e-12)


# ---------------------------------------------------------------- the optimiser's step
def step(u, grad, g, jac_g, scale=1.0, lr=0.1, delta=0.003):
    """One ``constrained_descent`` step and the projection onto the box, for members [B, P]
    with constraints g [B, C] and their Jacobians [B, C, P]."""
    import optax

    u = np.asarray(u, float)
    tx = T.constrained_descent(optax.constant_schedule(lr), np.full(np.shape(g)[1], delta))
    upd, _ = tx.update(np.asarray(grad, float), tx.init(u), u,
                       constraints=T.Linearised(np.asarray(g, float), np.asarray(jac_g, float)),
                       member_scale=np.full(len(u), scale))
    return T.project_to_box(u, upd)


FAR = [[-1.0]], [[[1.0, 0.0]]]  # one constraint far from active


def test_step_is_a_normalised_descent_scaled_by_the_schedule_and_each_members_scale():
    u = step([[0.5, 0.5]], [[3.0, 4.0]], *FAR)
    np.testing.assert_allclose(u, [[0.5 - 0.1 * 0.6, 0.5 - 0.1 * 0.8]], rtol=1e-12)
    u = step([[0.5, 0.5]], [[3.0, 4.0]], *FAR, scale=0.5)
    np.testing.assert_allclose(u, [[0.5 - 0.05 * 0.6, 0.5 - 0.05 * 0.8]], rtol=1e-12)


def test_step_slides_along_an_active_constraint():
    """g = u0 - 0.5 <= 0 is active: descent along (1, 1) keeps only its tangent part (0, 1)."""
    u = step([[0.5, 0.5]], [[-1.0, -1.0]], [[0.0]], [[[1.0, 0.0]]])
    np.testing.assert_allclose(u, [[0.5, 0.6]], rtol=1e-12)


def test_step_restores_a_violated_constraint():
    """g = 0.1 > 0 with dg/du = (1, 0) and no objective gradient: the Gauss-Newton step brings
    g to -delta / 2."""
    u = step([[0.5, 0.5]], [[0.0, 0.0]], [[0.1]], [[[1.0, 0.0]]])
    np.testing.assert_allclose(u, [[0.5 - (0.1 + 0.0015), 0.5]], rtol=1e-9)


def test_step_stays_in_the_box_and_drops_components_leaving_it():
    # at the upper face of u0 the descent's u0 component is dropped, the rest renormalised
    u = step([[1.0, 0.5]], [[-1.0, -1.0]], *FAR)
    np.testing.assert_allclose(u, [[1.0, 0.6]], rtol=1e-12)
    # a step across the lower face ends on it; two members in one batch move independently
    u = step([[0.02, 0.5], [0.5, 0.5]], [[1.0, 0.0], [0.0, -1.0]], [[-1.0], [-1.0]],
             [[[1.0, 0.0]], [[1.0, 0.0]]])
    np.testing.assert_allclose(u, [[0.0, 0.5], [0.5, 0.6]], rtol=1e-12)


def test_cost_counter_by_hand():
    c = T.CostCounter(full_steps=100)
    c.proxy(2, 3, 30)  # two settings with three tangents each on 30 steps: 2 x 4 x 30 / 100
    c.proxy(1, 0, 30)
    c.exact(1)
    assert c.counts == dict(exact_simulations=1, proxy_values=1, proxy_gradients=2,
                            full_simulation_equivalents=pytest.approx(2.4 + 0.3 + 1))


# ---------------------------------------------------------------- constraints
def test_response_time_matches_eq17():
    for kp, ki in [(1.0, 5 / 12), (5.0, 25 / 12), (0.0, 0.1)]:
        assert float(T.response_time(kp, ki, 0.04)) == pytest.approx(F.response_time(kp, ki))


def test_linear_stability_separates_settings_that_diverge():
    ok = stability(P())
    assert ok["stable"] and ok["spectral_radius"] < 1
    assert ok["slowest_time_constant_s"] == pytest.approx(62, abs=3)  # the droop loop's mode
    bad = stability(P(kp=0.0, ki=5.0))
    assert not bad["stable"] and bad["spectral_radius"] > 1
    # and the simulator agrees: the unstable loop's frequency grows without bound
    import govjax

    df = sine(0.5, 0.0002, 47.0)
    r_ok = govjax.simulate(df, P(), numerics=NU)
    r_bad = govjax.simulate(df, P(kp=0.0, ki=5.0), numerics=NU)
    assert bad["slowest_mode"]["growth_rate_per_s"] > 0
    assert r_bad.freq_std_hz > 10 * r_ok.freq_std_hz or not math.isfinite(r_bad.freq_std_hz)


def test_stability_constraint_gradient_matches_finite_differences():
    """The optimiser's stability constraint and its derivative (dominant eigenvalue's
    (V^-1 dA V)_kk) against central differences of the reported spectral radius."""
    import jax
    import jax.numpy as jnp

    sp = T.Space.make(("kp", "ki"))
    mats = jax.jit(lambda u: T.step_matrices(sp.params(sp.theta(u))))
    dmats = jax.jit(jax.jacfwd(lambda u: T.step_matrices(sp.params(sp.theta(u)))))
    u = jnp.asarray(sp.u_of_theta(np.array([3.0, 5.0 * 0.9])))
    (ac, ag), (dac, dag) = mats(u), dmats(u)
    g, dg = T.stability_constraint(*(np.asarray(x) for x in (ac, dac, ag, dag)), 0.01)
    assert g > 0  # Kp 3, Ki 4.5 is unstable: the constraint is violated

    def g_of(uu):
        p = sp.settings(np.asarray(sp.theta(jnp.asarray(uu))), snap=False)
        rate = stability(p)["decay_rate_per_s"]
        return (T.MIN_DECAY_RATE - rate) / T.MIN_DECAY_RATE * 0.1

    assert g == pytest.approx(g_of(np.asarray(u)), rel=1e-9)
    for j in range(2):
        h = np.zeros(2)
        h[j] = 1e-5
        fd = (g_of(np.asarray(u) + h) - g_of(np.asarray(u) - h)) / 2e-5
        assert dg[j] == pytest.approx(fd, rel=1e-4)


def test_fcr_constraint_reports_the_papers_compliant_rows():
    """With the document's measurement lag (T_FME 1 s) Table 3 row 5 (Kp 5, Ki 5/12) passes
    FCR-N and row 4 (Kp 5, Ki 10/12) does not (Req. 8 0.32 < 0.41, linear); without the lag
    row 4 passes (0.50). The defaults fail either way."""
    cons = T.Constraints(fcr="fcr-n")
    assert T.check_constraints(P(kp=5.0, ki=5 / 12), cons, simulated_fcr=False)["feasible"]
    assert not T.check_constraints(P(kp=5.0, ki=10 / 12), cons, simulated_fcr=False)["feasible"]
    no_lag = T.Constraints(fcr="fcr-n", fcr_t_fme=0.0)
    assert T.check_constraints(P(kp=5.0, ki=10 / 12), no_lag, simulated_fcr=False)["feasible"]
    assert not T.check_constraints(P(), cons, simulated_fcr=False)["feasible"]


# ---------------------------------------------------------------- known optimum
@pytest.fixture(scope="module")
def sine_problem():
    """4 h of a 60 s sine through ideal mechanics: the distance is eq. (16) (within 0.5 %)."""
    df = sine(4)
    st = study(df, mech=IDEAL, numerics=NU)
    return df, T.Problem(st, space=T.Space.make(("kp", "ki")),
                         constraints=T.Constraints(max_response_time=60.0),
                         proxy=T.Proxy(days=None))


def formula_optimum(t_max, bp=0.04):
    """min G_PI(kp, ki) of eq. (6) subject to T_r(kp, ki) <= t_max (eq. (17)), by dense search
    along the active bound (G_PI falls with Ki, so the bound is active)."""
    kp = np.linspace(0, 10, 200001)
    ki = (1 + bp * kp) * (1 - np.log(1 + bp * kp)) / (bp * t_max)
    i = int(np.argmin(F.gain_pi(kp, ki, bp)))
    return kp[i], ki[i]


def test_tuner_recovers_the_formula_optimum_under_a_response_time_bound(sine_problem):
    df, pr = sine_problem
    kp_opt, ki_opt = formula_optimum(60.0)
    assert 0.5 < kp_opt < 0.8  # an interior optimum, not a bound
    res = T.tune(pr, max_freq_std=1.0, iterations=30)
    s = res["settings"]
    assert s["kp"] == pytest.approx(kp_opt, abs=0.15)
    assert s["ki"] == pytest.approx(ki_opt, rel=0.03)
    assert res["response_time_s"] <= 60.0 + 1e-9
    assert res["response_time_s"] == pytest.approx(60.0, rel=0.01)  # the bound is active
    d_opt = F.distance(kp_opt, ki_opt, amplitude=A, t_total=4 * 3600)
    assert res["distance_pu"] == pytest.approx(d_opt, rel=0.005)
    # the defaults (Kp 1, Ki 5/12: T_r 60.0 s) travel further than the tuned setting
    assert res["distance_pu"] < res["default"]["distance_pu"]
    assert res["cost"]["exact_simulations"] >= 2 and res["cost"]["proxy_gradients"] >= 30


def test_infeasible_bound_says_what_is_reachable(sine_problem):
    df, pr = sine_problem
    with pytest.raises(T.InfeasibleError, match=r"infeasible: .*best reachable is about"):
        T.tune(pr, max_freq_std=1e-5, iterations=5, rounds=1)


def test_exactly_one_bound_is_required(sine_problem):
    df, pr = sine_problem
    with pytest.raises(ValueError, match="exactly one"):
        T.tune(pr)
    with pytest.raises(ValueError, match="exactly one"):
        T.tune(pr, max_freq_std=0.05, max_distance=1.0)
    with pytest.raises(TypeError, match="Problem"):
        T.tune(df, max_freq_std=0.05)


# ---------------------------------------------------------------- CLI
def test_cli_tune_json_keys(capsys):
    rc = main(["tune", "--days", "0.25", "--max-freq-std", "default", "--params", "kp,ki",
               "--iterations", "6", "--dt", "0.05", "--proxy-days", "all", "--json",
               "--no-progress"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res["settings"]) >= {"kp", "ki", "tf", "dead_zone", "floating_dead_zone"}
    for k in ("distance_pu", "movements", "freq_std_hz"):
        assert isinstance(res[k], (int, float))
    assert res["freq_std_hz"] <= res["default"]["freq_std_hz"] * (1 + 1e-9)
    assert res["numerics"]["dt_s"] == 0.05


def test_cli_reports_bad_input(capsys):
    assert main(["tune", "--days", "0.1", "--max-freq-std", "0.05", "--params", "kp,bogus"]) == 2
    assert "unknown parameter name" in capsys.readouterr().err
    assert main(["tune", "--days", "0.1", "--max-freq-std", "0.05", "--bounds", "kp=2:5"]) == 2
    assert "bounds exclude the start" in capsys.readouterr().err


def test_cli_tune_that_cannot_meet_its_bound_exits_4_with_the_best_found(capsys):
    rc = main(["tune", "--days", "0.05", "--max-freq-std", "1e-6", "--params", "kp,ki",
               "--iterations", "2", "--dt", "0.05", "--proxy-days", "all", "--json",
               "--no-progress"])
    out = capsys.readouterr()
    assert rc == 4
    res = json.loads(out.out)
    assert res["feasible"] is False and res["best"]["freq_std_hz"] > 1e-6
    line = out.err.strip()
    assert "\n" not in line and "not met" in line and "best reachable" in line
