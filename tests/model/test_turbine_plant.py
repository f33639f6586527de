"""One turbine model: the simulator's plant and the FCR turbine are the same first-order-hold
step, exact for a GVO linear between samples."""

from __future__ import annotations

import math

import numpy as np
import pytest

import govjax  # noqa: F401  (float64)
from govjax.model import grid as gr
from govjax.model.turbine import HydroTurbine


@pytest.mark.parametrize("tw,k,dt", [(1.5, 0.4, 0.01), (2.7, 1.3, 0.05)])
def test_plant_is_exact_for_a_ramp_of_the_gvo(tw, k, dt):
    """y(t) = s t: tau q' = y - q gives q = s (t - tau (1 - e^(-t/tau))), dP = K (3 q - 2 y)."""
    g = gr.GridParams(k=k, tw=tw)
    c = gr.coefficients(g, dt)
    tau, s = 0.5 * tw, 1e-3
    r = 0.0
    for i in range(1, 400):
        t = i * dt
        r, dp = gr.plant_step(r, s * t, g, c)
        q = s * (t - tau * (1 - math.exp(-t / tau)))
        assert float(dp) == pytest.approx(k * (3 * q - 2 * s * t), rel=1e-11, abs=1e-17), i


def test_simulator_plant_is_the_fcr_turbine_times_k():
    rng = np.random.default_rng(2)
    y = np.cumsum(rng.standard_normal(500)) * 1e-4
    g = gr.GridParams(k=0.4, tw=1.5)
    c = gr.coefficients(g, 0.01)
    turbine = HydroTurbine(tw=1.5)
    r, state = 0.0, turbine.init(0.0)
    for yk in y:
        r, dp = gr.plant_step(r, yk, g, c)
        state, dp_t = turbine.step(state, yk, 0.01)
        assert float(dp) == pytest.approx(0.4 * float(dp_t), rel=1e-12, abs=1e-18)
