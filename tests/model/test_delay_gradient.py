"""d/dTd of the exact simulator against finite differences of the same exact simulator, at a
fractional delay and at a whole number of steps, where the interpolated delay has a kink and
the derivative is the one-sided one from above (docs/model.md section 4)."""

import jax
import pytest

from govjax import GovernorParams, Mechanics, Numerics
from govjax.model.plant import PlantConstants
from govjax.sim.drivers import simulate_traced
from govjax.sim.engine import make_config


from helpers import random_frequency, study

STUDY = GovernorParams(kp=3.0, ki=0.8)
OUTS = ("distance_pu", "freq_std_hz")
H = 1e-6  # s, the finite-difference step (both sides stay within one interpolation interval)


@pytest.fixture(scope="module")
def run():
    df = random_frequency(300, seed=4)
    cfg = make_config(1.0, Numerics(input_interp="linear"), "exact")
    f = jax.jit(lambda m: simulate_traced(STUDY, df, cfg, 0.0,
                                          plant=PlantConstants(actuator=m)))

    def at(td):
        r = f(Mechanics(by=0.0, td=td))
        return {o: float(getattr(r, o)) for o in OUTS}

    def grad(td):
        return study(df, mech=Mechanics(by=0.0, td=td)).gradients(
            STUDY, mode="exact", wrt=("td",), outputs=OUTS)["grad"]

    return at, grad


def _one_sided(at, td, h):
    """Second-order one-sided difference (-3 f(0) + 4 f(h) - f(2h)) / 2h; h < 0: from below."""
    f0, f1, f2 = at(td), at(td + h), at(td + 2 * h)
    return {o: (-3 * f0[o] + 4 * f1[o] - f2[o]) / (2 * h) for o in OUTS}


def test_the_delay_gradient_matches_a_central_difference_between_steps(run):
    at, grad = run
    td = 0.097  # 9.7 steps of 0.01 s
    g = grad(td)
    p, m = at(td + H), at(td - H)
    for o in OUTS:
        assert g[o]["td"] == pytest.approx((p[o] - m[o]) / (2 * H), rel=1e-5), o


def test_at_a_whole_step_the_delay_gradient_is_the_slope_from_above(run):
    """At Td = 10 dt the exact simulator has two one-sided slopes (from the taps n, n+1 above
    and n-1, n below): the gradient is the upper one, and a central difference gives their
    mean, which is not the gradient there (the kink is large enough to tell apart)."""
    at, grad = run
    td = 0.1
    g = grad(td)
    up, down = _one_sided(at, td, H), _one_sided(at, td, -H)
    p, m = at(td + H), at(td - H)
    for o in OUTS:
        assert g[o]["td"] != 0.0
        assert g[o]["td"] == pytest.approx(up[o], rel=1e-5), o
        central = (p[o] - m[o]) / (2 * H)
        assert central == pytest.approx(0.5 * (up[o] + down[o]), rel=1e-5), o
        # the central difference is half the kink away from the gradient: 10x the tolerance
        assert 0.5 * abs(up[o] - down[o]) > 10 * 1e-5 * abs(up[o]), o
