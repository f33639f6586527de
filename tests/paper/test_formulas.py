"""Section 2.2's formulas against the paper's printed values, to the printed digits."""

import math

import numpy as np
import pytest

from govjax.paper import formulas as F
from govjax import paper
from govjax.paper.reproduce import _formula_columns

from helpers import simulate


def test_default_distances_in_strokes():
    assert round(F.distance(), 1) == 243.7                       # Table 3
    assert round(F.distance(amplitude=0.001), 1) == 696.3        # Table 4


@pytest.mark.parametrize("row", paper.TABLE3, ids=lambda r: r.label)
def test_table3_formula_columns_to_printed_digits(row):
    c = _formula_columns(3, row.settings)
    assert round(c["formula_pct"], 2) == row.formula_pct
    assert round(c["response_time_pct"], 2) == row.response_time_pct


def test_response_time_of_defaults():
    assert round(F.response_time(), 1) == 60.0
    # (17) by hand: (1 + 0.04) / (0.04 * 5/12) * (1 - ln 1.04)
    assert F.response_time() == pytest.approx(62.4 * (1 - math.log(1.04)), rel=1e-12)


@pytest.mark.parametrize("row", paper.TABLE4, ids=lambda r: r.label)
def test_table4_formula_columns_to_printed_digits(row):
    c = _formula_columns(4, row.settings)
    assert round(c["formula_pct"], 2) == pytest.approx(row.formula_pct, abs=1e-9)
    if row.formula_df_pct is not None:
        assert round(c["formula_df_pct"], 2) == pytest.approx(row.formula_df_pct, abs=1e-9)


def test_gain_pi_limits_and_eq9_reduces_to_eq6():
    # static gain 1/bp at w -> 0; Kp/(1 + bp Kp) ... at w -> infinity: Kp / (1 + bp Kp)
    assert F.gain_pi(period=1e9) == pytest.approx(25.0, rel=1e-6)
    assert F.gain_pi(kp=1.0, period=1e-6) == pytest.approx(1.0 / 1.04, rel=1e-6)
    assert F.gain_pi_2(gm=1.0) == pytest.approx(F.gain_pi())
    assert F.gain_pi_2(gm=0.9) < F.gain_pi()


def test_filter_gains_edge_cases():
    assert F.gain_dead_zone(0.0, 0.001) == 1.0
    assert F.gain_dead_zone(0.002, 0.001) == 0.0        # input inside the dead zone: no output
    assert F.describing_dead_zone(0.0, 0.001) == pytest.approx(1.0)
    assert F.describing_dead_zone(0.001, 0.001) == pytest.approx(0.0, abs=1e-12)
    assert abs(F.describing_floating_dead_zone(0.0, 0.001)) == pytest.approx(1.0)
    assert F.gain_floating_dead_zone_2(0.003, 0.001) == 0.0
    # the describing function of a play operator lags: negative imaginary part
    assert F.describing_floating_dead_zone(0.0004, 0.001).imag < 0
    assert F.gain_linear_filter(0.0) == 1.0
    assert F.gain_lag(0.25) == pytest.approx(1 / math.sqrt(1 + (0.25 * 2 * math.pi / 60) ** 2))
    assert F.gain_backlash(0.00029, 0.00035) == pytest.approx(1 - 0.00029 / 0.0007)


def test_eq5_with_unit_mechanical_gain_equals_eq16_without_filter():
    assert F.distance_5(gm=1.0) == pytest.approx(F.distance())
    assert F.gain_mechanical() < 1.0


def test_sinusoid_distance_of_the_simulator_follows_eq16_when_mechanics_are_ideal():
    """On a pure 60 s sine with no lag/backlash/delay the simulated distance is eq. (16)
    with G_PI of eq. (6) (G_m ~ 1), within 1 %."""
    import govjax
    from govjax import GovernorParams, Mechanics, Numerics

    t = np.arange(0, 6 * 3600 + 1)
    a = 0.00035
    df = a * np.sin(2 * np.pi * t / 60.0)
    mech = Mechanics(ty=0.02, by=0.0, td=0.0)
    r = simulate(df, GovernorParams(), numerics=Numerics(output_step=0.2, input_interp="linear"),
                 mech=mech, closed_loop=False)
    expect = F.distance(amplitude=a, t_total=6 * 3600)
    assert r.distance_pu == pytest.approx(expect, rel=0.01)
