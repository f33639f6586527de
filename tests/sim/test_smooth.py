"""Smooth mode: relaxations, convergence to exact mode, and gradients that can be trusted."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import govjax
from govjax import GovernorParams, Numerics
from govjax.model import filters
from govjax.sim.engine import make_config
from govjax.sim.drivers import simulate_traced
from govjax.sim.sensitivity import WRT

from helpers import random_frequency, simulate, study


def gradients(df, params=GovernorParams(), **kw):
    """``Study.gradients`` of the array ``df`` read linearly (``helpers.study``)."""
    return study(df).gradients(params, **kw)

ALL_ON = GovernorParams(kp=2.0, ki=10 / 12, tf=1.0, dead_zone=0.0001, floating_dead_zone=0.0002)


@pytest.fixture(scope="module")
def hour():
    return random_frequency(3600, seed=4)


# ---------------------------------------------------------------- blocks
@pytest.mark.parametrize("mode", ["smooth", "smooth-sqrt", "smooth-softplus"])
def test_zero_width_blocks_are_the_identity_to_rounding(mode):
    x = jnp.linspace(-1e-3, 1e-3, 101)
    np.testing.assert_allclose(filters.dead_zone(x, 0.0, mode, 1e-5), x, rtol=0, atol=1e-18)
    np.testing.assert_allclose(filters.play(0.3e-3, x, 0.0, mode, 1e-5), x, rtol=0, atol=1e-18)


@settings(max_examples=200, deadline=None)
@given(prev=st.floats(-2e-3, 2e-3), x=st.floats(-2e-3, 2e-3), w=st.floats(0, 1e-3),
       t=st.sampled_from([1e-4, 1e-5, 1e-6, 1e-7]))
def test_smooth_play_stays_within_its_band_and_tends_to_exact(prev, x, w, t):
    exact = float(filters.play(prev, x, w))
    smooth = float(filters.play(prev, x, w, "smooth", t))
    assert x - w / 2 - 1e-18 <= exact <= x + w / 2 + 1e-18
    # the quadratic corner moves the output by at most T/4 and only near a band edge
    assert abs(smooth - exact) <= t / 4 + 1e-18


@settings(max_examples=200, deadline=None)
@given(e=st.floats(-2e-3, 2e-3), w=st.floats(0, 1e-3), t=st.sampled_from([1e-5, 1e-6, 1e-7]))
def test_smooth_dead_zone_tends_to_exact(e, w, t):
    exact = float(filters.dead_zone(e, w))
    smooth = float(filters.dead_zone(e, w, "smooth", t))
    assert abs(smooth - exact) <= t / 4 + 1e-18


def test_smooth_play_does_not_creep_inside_its_band():
    # deep inside the band the smooth play is exact: the output never moves
    z = 1e-4
    for x in np.linspace(-1e-4, 3e-4, 50):
        assert float(filters.play(z, x, 0.001, "smooth", 1e-5)) == z


# ---------------------------------------------------------------- gradients
def _fd_objective(df, temperature):
    cfg = make_config(1.0, Numerics(input_interp="linear"), mode="smooth")
    return jax.jit(lambda p: simulate_traced(p, df, cfg, temperature))


@pytest.mark.parametrize("point", [GovernorParams(), ALL_ON], ids=["defaults", "all-filters-on"])
def test_gradients_match_central_finite_differences(hour, point):
    """d(distance)/d and d(freq std)/d for every setting, 1e-4 relative, central differences
    of the same smooth objective with a relative step 1e-6 (widths at 0: a step of 1e-10 pu;
    the smooth formulas are defined on both sides of 0)."""
    T = 1e-6
    g = gradients(hour, point, temperature=T)
    f = _fd_objective(hour, T)
    for k in WRT:
        x = getattr(point, k)
        h = 1e-6 * abs(x) if x else (1e-10 if "zone" in k else 1e-6)
        rp, rm = f(point._replace(**{k: x + h})), f(point._replace(**{k: x - h}))
        for o in ("distance_pu", "freq_std_hz"):
            fd = (float(getattr(rp, o)) - float(getattr(rm, o))) / (2 * h)
            ad = g["grad"][o][k]
            if k == "tf" and x == 0:
                # exp(-dt/Tf) is flat at Tf = 0: the discretised filter's derivative is 0
                assert ad == 0.0 and fd == 0.0
                continue
            assert ad == pytest.approx(fd, rel=1e-4), (o, k)


def test_movement_gradient_matches_finite_differences_at_a_warmer_temperature(hour):
    """The smooth amount is built from a C0 smooth sign: at T = 1e-5 it is regular enough for
    central differences to 1e-4."""
    T = 1e-5
    g = gradients(hour, ALL_ON, temperature=T, outputs=("movements",))
    f = _fd_objective(hour, T)
    for k in WRT:
        x = getattr(ALL_ON, k)
        h = 1e-6 * x
        fd = (float(f(ALL_ON._replace(**{k: x + h})).movements)
              - float(f(ALL_ON._replace(**{k: x - h})).movements)) / (2 * h)
        assert g["grad"]["movements"][k] == pytest.approx(fd, rel=1e-4), k


def test_forward_and_reverse_mode_agree(hour):
    """On 10 minutes: the two modes differentiate the same computation, at any length (the
    length of the no-recompilation test below, whose forward-mode program this one compiles)."""
    df = hour[:600]
    a = gradients(df, ALL_ON, method="forward")
    b = gradients(df, ALL_ON, method="reverse")
    for o in a["grad"]:
        for k in a["grad"][o]:
            assert b["grad"][o][k] == pytest.approx(a["grad"][o][k], rel=1e-8, abs=1e-300), (o, k)
        assert b["values"][o] == pytest.approx(a["values"][o], rel=1e-12)


def test_no_recompilation_on_new_parameter_values(hour):
    from govjax.sim import sensitivity

    gradients(hour[:600], GovernorParams(kp=1.5))
    before = sensitivity._value_and_jacobian._cache_size()
    gradients(hour[:600], GovernorParams(kp=2.5, ki=0.7, tf=0.5, dead_zone=1e-4))
    assert sensitivity._value_and_jacobian._cache_size() == before


@pytest.mark.parametrize("kp", [0.0, 10.0])
@pytest.mark.parametrize("ki", [0.05, 5.0])
@pytest.mark.parametrize("tf", [0.0, 5.0])
@pytest.mark.parametrize("widths", [(0.0, 0.0), (0.0005, 0.0), (0.0, 0.001), (0.0005, 0.001)])
def test_gradients_are_finite_over_the_parameter_box(kp, ki, tf, widths):
    """Corners of the box a user may ask for, widths exactly 0 included, and an input that
    sits exactly on the band edges (a constant error equal to the dead-zone width)."""
    dz, fdz = widths
    df = np.concatenate([np.full(60, -dz), random_frequency(120, seed=5)])
    g = gradients(df, GovernorParams(kp=kp, ki=ki, tf=tf, dead_zone=dz, floating_dead_zone=fdz),
                  temperature=1e-6)
    vals = [v for o in g["grad"].values() for v in o.values()] + list(g["values"].values())
    assert all(math.isfinite(v) for v in vals), g


def test_bad_gradient_requests_are_refused(hour):
    with pytest.raises(ValueError, match="temperature"):
        gradients(hour[:100], temperature=0.0)
    with pytest.raises(ValueError, match="smooth"):
        gradients(hour[:100], mode="exact")
    with pytest.raises(ValueError, match="differentiate"):
        gradients(hour[:100], wrt=("tp",))


# ---------------------------------------------------------------- smooth -> exact
@pytest.mark.parametrize("point", [GovernorParams(), ALL_ON], ids=["defaults", "all-filters-on"])
def test_smooth_tends_to_exact_on_a_day_of_measured_data(shared_week, point):
    """As T falls 1e-4 -> 1e-7 pu the gaps to exact mode shrink (each step down, or already
    below a floor); at 1e-7 distance and std are within 1 %. A day of the measured week,
    change-point input, threshold 0 (smooth mode has none).

    Floors: 1e-4 relative for the distance; 0.2 % for the amount, whose smooth count treats
    steps much smaller than 0.01 T as stops; for the frequency std, the exact closed loop's own
    sensitivity: with dead zones inside the loop it hunts, and perturbing the input by 1e-10 pu
    (5 nHz) already moves its std by ~3e-4 relative, so the floor is ten times the largest such
    change (and at least 1e-4)."""
    day = govjax.Study(shared_week.slice(0, 86400))
    assert day.reading.used == "change-point"
    df, nu = day.inputs[0], day.numerics
    exact = day.simulate(point)
    wiggle = np.sin(np.arange(df.size))
    sens = max(abs(simulate(df + eps * wiggle, point, numerics=nu, open_loop=False)
                   .freq_std_hz / exact.freq_std_hz - 1) for eps in (1e-12, 1e-10, 1e-8))
    floors = dict(distance_pu=1e-4, freq_std_hz=max(1e-4, 10 * sens), movements=2e-3)
    gaps = {k: [] for k in floors}
    for T in (1e-4, 1e-5, 1e-6, 1e-7):
        s = day.simulate(point, mode="smooth", temperature=T)
        for k in floors:
            gaps[k].append(abs(getattr(s, k) / getattr(exact, k) - 1))
    for k, g in gaps.items():
        for a, b in zip(g, g[1:]):
            assert b < a or b < floors[k], (k, g)
    assert gaps["distance_pu"][-1] < 0.01 and gaps["freq_std_hz"][-1] < 0.01, gaps
