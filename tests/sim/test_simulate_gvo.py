"""The differentiable open-loop GVO (``simulate_gvo``) against the plain loop and differences."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from govjax import GovernorParams, Numerics
from govjax.model.governor import Mechanics
from govjax.sim.drivers import simulate_gvo

from helpers import random_frequency
from reference import simulate_reference


@pytest.fixture(scope="module")
def ten_minutes():
    return random_frequency(600, seed=3)


@pytest.mark.parametrize("settings,mech,interp", [
    (dict(), Mechanics(), "linear"),
    (dict(kp=2.0, ki=0.8, floating_dead_zone=0.0002, tf=1.0), Mechanics(ty=0.4, by=0.001,
                                                                          td=0.234), "hold"),
])
def test_gvo_matches_the_plain_loop_sample_by_sample(ten_minutes, settings, mech, interp):
    ref = simulate_reference(ten_minutes, ty=mech.ty, by=mech.by, td=mech.td, interp=interp,
                             closed_loop=False, record=True, **settings)
    got = np.asarray(simulate_gvo(ten_minutes, GovernorParams(**settings), mech=mech,
                                  numerics=Numerics(input_interp=interp)))
    assert got.shape == (600 * 5,)
    np.testing.assert_allclose(got, ref["y_open"], rtol=0, atol=1e-12 * np.max(np.abs(got)))


def test_gvo_is_jittable_and_its_gradient_matches_central_differences(ten_minutes):
    target = np.asarray(simulate_gvo(ten_minutes, GovernorParams(kp=1.3)))

    def loss(kp):
        y = simulate_gvo(ten_minutes, GovernorParams(kp=kp), mode="smooth", temperature=1e-6)
        return jnp.mean((y - target) ** 2)

    f = jax.jit(jax.value_and_grad(loss))
    _, g = f(1.0)
    h = 1e-6
    fd = (float(loss(1.0 + h)) - float(loss(1.0 - h))) / (2 * h)
    assert g == pytest.approx(fd, rel=1e-4)
    assert g < 0  # the target's kp is larger


def test_gvo_refuses_a_record_in_hz():
    with pytest.raises(ValueError, match="did you pass Hz"):
        simulate_gvo(np.full(10, 50.0))


def test_gvo_gradient_wrt_the_actuator_matches_central_differences(ten_minutes):
    """Smooth mode: d/d(ty, by, td) of a calibration-like loss, relative step 1e-6."""
    target = np.asarray(simulate_gvo(ten_minutes, mech=Mechanics(ty=0.3, by=0.0004, td=0.15)))
    T = 1e-6

    def loss(m):
        y = simulate_gvo(ten_minutes, mech=Mechanics(*m), mode="smooth", temperature=T)
        return jnp.mean((y - target) ** 2)

    x = np.array([0.25, 0.00029, 0.097])
    g = np.asarray(jax.jit(jax.grad(loss))(jnp.asarray(x)))
    f = jax.jit(loss)
    for i in range(3):
        h = 1e-6 * x[i]
        e = np.zeros(3)
        e[i] = h
        fd = (float(f(jnp.asarray(x + e))) - float(f(jnp.asarray(x - e)))) / (2 * h)
        assert g[i] == pytest.approx(fd, rel=1e-4), i
