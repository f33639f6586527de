"""Properties of the model's pure blocks, against their definitions in docs/model.md.

Hypothesis draws the inputs; the expected values come from the definitions written out here in
plain Python (not from the blocks themselves).
"""

from __future__ import annotations

import math

import jax
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import govjax  # noqa: F401  (float64)
from govjax.model import filters as F

PU = st.floats(-5e-3, 5e-3, allow_nan=False)
WIDTH = st.floats(0.0, 2e-3, allow_nan=False)
TEMP = st.floats(1e-8, 1e-4, allow_nan=False)
FAST = settings(max_examples=60, deadline=None)


def dead_zone_def(e, half):
    return e - half if e > half else (e + half if e < -half else 0.0)


def play_def(prev, x, width):
    return min(max(prev, x - width / 2), x + width / 2)


@FAST
@given(PU, WIDTH)
def test_dead_zone_is_its_definition(e, half):
    assert float(F.dead_zone(e, half)) == pytest.approx(dead_zone_def(e, half), abs=1e-18)


@FAST
@given(PU, PU, WIDTH)
def test_play_is_its_definition_and_stays_in_its_band(prev, x, width):
    out = float(F.play(prev, x, width))
    assert out == pytest.approx(play_def(prev, x, width), abs=1e-18)
    assert abs(out - x) <= width / 2 + 1e-18
    if abs(prev - x) <= width / 2:
        assert out == prev  # inside the band nothing moves


@FAST
@given(PU, WIDTH, TEMP)
def test_smooth_dead_zone_is_exact_away_from_its_corners(e, half, t):
    """The piecewise-quadratic relaxation is exact where |e| - E_dz is at least T away from 0,
    and within T/4 of exact elsewhere (the ramp's largest error, at its corner)."""
    smooth = float(F.dead_zone(e, half, "smooth", t))
    exact = dead_zone_def(e, half)
    if abs(abs(e) - half) >= t:
        assert smooth == pytest.approx(exact, abs=1e-15)
    assert abs(smooth - exact) <= t / 4 + 1e-15


@FAST
@given(PU, PU, WIDTH, TEMP)
def test_smooth_play_is_exact_deep_inside_and_outside_its_band(prev, x, width, t):
    smooth = float(F.play(prev, x, width, "smooth", t))
    exact = play_def(prev, x, width)
    lo, hi = x - width / 2, x + width / 2
    if prev - hi >= t or lo - prev >= t or (prev - lo >= t and hi - prev >= t):
        assert smooth == pytest.approx(exact, abs=1e-15)


@FAST
@given(PU, TEMP)
def test_zero_width_is_the_identity_in_both_modes(x, t):
    for mode in ("exact", "smooth"):
        assert float(F.dead_zone(x, 0.0, mode, t)) == pytest.approx(x, abs=1e-18)
        assert float(F.play(0.0, x, 0.0, mode, t)) == pytest.approx(x, abs=1e-18)


@FAST
@given(st.floats(0.001, 0.05), st.floats(0.05, 10.0))
def test_first_order_lag_is_the_zoh_discretisation(dt, tc):
    """a = exp(-dt/T); a step input of 1 held from rest reaches 1 - exp(-k dt / T) after k
    steps (the continuous step response sampled, as a ZOH discretisation must)."""
    a = float(F.lag_coefficient(dt, tc))
    assert a == pytest.approx(math.exp(-dt / tc), rel=1e-14)
    y = 0.0
    for _ in range(7):
        y = float(F.first_order(y, 1.0, a))
    assert y == pytest.approx(1.0 - math.exp(-7 * dt / tc), rel=1e-12)


def test_lag_off_is_a_pass_through_with_a_finite_gradient():
    assert float(F.lag_coefficient(0.01, 0.0)) == 0.0
    g = jax.grad(lambda tc: F.lag_coefficient(0.01, tc))(0.0)
    assert np.isfinite(float(g))


@FAST
@given(PU, WIDTH, TEMP)
def test_smooth_blocks_have_finite_gradients_in_their_widths(e, w, t):
    g1 = jax.grad(lambda h: F.dead_zone(e, h, "smooth", t))(w)
    g2 = jax.grad(lambda h: F.play(0.0, e, h, "smooth", t))(w)
    assert np.isfinite(float(g1)) and np.isfinite(float(g2))
    # d(dead zone)/dE is -sign(e) outside the corners, 0 inside the band (definition)
    if abs(e) - w >= t:
        assert float(g1) == pytest.approx(-math.copysign(1.0, e), abs=1e-12)
    elif w - abs(e) >= t:
        assert float(g1) == 0.0


def test_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="mode must be one of"):
        F.check_mode("soft")
