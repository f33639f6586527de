"""The JAX scan against an independent plain-Python loop, numerics, and the step size."""


import numpy as np
import pytest

import govjax
from govjax import GovernorParams, Numerics
from govjax.sim.drivers import simulate_traced
from govjax.sim.engine import make_config

from helpers import random_frequency, simulate, trace
from reference import simulate_reference


@pytest.fixture(scope="module")
def hour():
    return random_frequency(3600, seed=1)


@pytest.mark.parametrize("settings,interp,threshold", [
    (dict(), "linear", 0.0),
    (dict(kp=5.0, ki=10 / 12, dead_zone=0.0001), "hold", 1e-4),
    (dict(kp=2.0, ki=10 / 12, floating_dead_zone=0.0004, tf=2.0), "linear", 1e-4),
])
def test_scan_matches_plain_python_loop(hour, settings, interp, threshold):
    """On 20 minutes (the plain loop is slow; every block and the movement counter are
    exercised within minutes)."""
    df = hour[:1201]
    ref = simulate_reference(df, interp=interp, threshold=threshold, **settings)
    got = simulate(df, GovernorParams(**settings),
                   numerics=Numerics(input_interp=interp, threshold=threshold))
    for k in ("distance_pu", "freq_mean_offset_hz", "freq_std_hz"):
        assert getattr(got, k) == pytest.approx(ref[k], rel=1e-9), k
    assert got.movements == ref["movements"]


def test_chunking_and_padding_do_not_change_results(hour):
    base = simulate(hour, numerics=Numerics(chunk_intervals=3600))
    for chunk in (7, 1000):
        r = simulate(hour, numerics=Numerics(chunk_intervals=chunk))
        assert r.distance_pu == pytest.approx(base.distance_pu, rel=1e-12)
        assert r.movements == base.movements
        assert r.freq_std_hz == pytest.approx(base.freq_std_hz, rel=1e-12)


def test_traced_whole_run_equals_chunked_loop(hour):
    import jax

    cfg = make_config(1.0, Numerics(input_interp="linear"))
    f = jax.jit(lambda p, df: simulate_traced(p, df, cfg, chunk_intervals=600))
    r = f(GovernorParams(kp=2.0), hour)
    base = simulate(hour, GovernorParams(kp=2.0))
    assert float(r.distance_pu) == pytest.approx(base.distance_pu, rel=1e-12)
    assert float(r.freq_std_hz) == pytest.approx(base.freq_std_hz, rel=1e-12)


def test_closed_loop_with_defaults_gives_back_the_measured_frequency(hour):
    r = simulate(hour)
    # only the grid inverse's tp = 0.1 s pole separates them
    assert r.freq_std_hz == pytest.approx(r.measured_std_hz, rel=2e-3)
    assert abs(r.freq_mean_offset_hz - r.measured_mean_offset_hz) < 1e-5


def test_halving_the_step_changes_distance_by_less_than_half_a_percent():
    df = random_frequency(6 * 3600, seed=2)
    for settings in (GovernorParams(), GovernorParams(kp=5.0, ki=25 / 12),
                     GovernorParams(floating_dead_zone=0.0004)):
        a = simulate(df, settings, numerics=Numerics(dt=0.01), closed_loop=False)
        b = simulate(df, settings, numerics=Numerics(dt=0.005), closed_loop=False)
        assert abs(a.distance_pu / b.distance_pu - 1) < 0.005, settings


def test_trace_window_is_consistent_with_the_record(hour):
    tr = trace(hour, start_s=600, duration_s=600)
    assert tr["t_s"][0] == 600 and tr["t_s"].size == 600 * 5
    np.testing.assert_allclose(tr["f_meas_hz"][::5], 50 * (1 + hour[600:1200]), rtol=0, atol=1e-12)
    # the defaults' closed loop retraces the measured frequency
    assert np.max(np.abs(tr["y_cl"] - tr["y_ref"])) < 2e-3


@pytest.mark.parametrize("bad,msg", [
    (dict(output_step=0.3), "must divide"),
    (dict(output_step=0.015), "whole number"),
    (dict(dt=0.2), "too coarse"),
    (dict(input_interp="cubic"), "interp"),
    (dict(threshold=-1.0), "threshold"),
])
def test_bad_numerics_are_refused(hour, bad, msg):
    with pytest.raises(ValueError, match=msg):
        simulate(hour[:100], numerics=Numerics(**bad))


@pytest.mark.parametrize("bad,msg", [
    (dict(bp=0.0), "bp"), (dict(bp=-0.04), "bp"), (dict(ki=0.0), "ki"),
    (dict(kp=float("nan")), "finite"), (dict(dead_zone=0.05), "pu"),
    (dict(tf=-1.0), "tf"),
])
def test_bad_settings_are_refused(hour, bad, msg):
    with pytest.raises(ValueError, match=msg):
        simulate(hour[:100], GovernorParams(**bad))


def test_bad_mechanics_and_input_are_refused(hour):
    with pytest.raises(ValueError, match="ty"):
        simulate(hour[:100], mech=govjax.Mechanics(ty=0.0))
    with pytest.raises(ValueError, match="Hz"):
        govjax.simulate(50 + hour[:100])
    with pytest.raises(ValueError, match="Hz"):
        simulate(50 + hour[:100])
    x = hour[:100].copy()
    x[10] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        simulate(x)
