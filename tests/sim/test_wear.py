"""Rainflow counting (govjax.sim.wear) against the standard's worked example (by hand), the
``rainflow`` package (an independent implementation of ASTM E1049-85), an independent
hysteresis filter, and chunked against at-once counting; ``simulate(wear=True)`` against the
movement indicators (m = 1 is half the travel) and against an independent count (``rainflow``)
of the independent plain-loop simulator's GVO (tests/sim/reference.py)."""

import numpy as np
import pytest
import rainflow

import govjax
from govjax import GovernorParams, Numerics
from govjax.sim import wear as w

from helpers import random_frequency, simulate, trace
from sim.reference import simulate_reference  # tests/sim/reference.py


def reference_figures(x, exponents=(1.0, 3.0, 5.0)):
    """Cycles and damage sums of ``x`` by the ``rainflow`` package."""
    cyc = list(rainflow.extract_cycles(np.asarray(x, float)))
    return (sum(c[2] for c in cyc), [sum(c[2] * c[0] ** m for c in cyc) for m in exponents])


def hysteresis(x, thr):
    """Reversals of x (start and end included) whose retrace exceeds thr: a plain loop."""
    out = [x[0]]
    ext, d = x[0], 0
    for v in x[1:]:
        if d == 0:
            if abs(v - out[-1]) > thr:
                d, ext = (1 if v > out[-1] else -1), v
        elif (v - ext) * d > 0:
            ext = v
        elif (ext - v) * d > thr:
            out.append(ext)
            d, ext = -d, v
    if d != 0:
        out.append(ext)
    return out


def walks(n=6, size=4000):
    rng = np.random.default_rng(7)
    for k in range(n):
        x = np.cumsum(rng.standard_normal(size))
        x[200:260] = x[199]                    # a plateau
        x[1000:1100] = np.round(x[1000:1100])  # steps with repeated values
        yield x


def test_astm_e1049_worked_example_by_hand():
    """ASTM E1049-85 Fig. 6 / X1: loads -2, 1, -3, 5, -1, 3, -4, 4, -2 give, by hand (5.4.4):
    half cycles of range 3 (-2..1), 4 (1..-3), 6 (5..-1... after 3..-1 closes), 8 and 9; full
    cycles of range 4 (-1..3) and 8 (-4..4): range 3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5,
    4 cycles in all."""
    edges = tuple(float(v) for v in range(11))
    st = w.rainflow_count([-2, 1, -3, 5, -1, 3, -4, 4, -2], w.WearSpec(edges_pu=edges))
    assert st.cycles == 4.0
    assert st.counts == (0, 0, 0, 0.5, 1.5, 0, 0.5, 0, 1.0, 0.5)
    # sum n r = 3*0.5 + 4*1.5 + 6*0.5 + 8 + 9*0.5 = 23 = half of the total travel 46
    assert st.damage[0] == 23.0
    assert st.damage[1] == 0.5 * 27 + 1.5 * 64 + 0.5 * 216 + 512 + 0.5 * 729


def test_against_the_rainflow_package_and_chunked_equals_at_once():
    rng = np.random.default_rng(3)
    for x in walks():
        c_ref, d_ref = reference_figures(x)
        once = w.rainflow_count(x)
        st = w.rainflow_init()
        cuts = np.sort(rng.choice(np.arange(1, x.size), 40, replace=False))
        for part in np.split(x, cuts):          # chunks of 1 to ~300 samples, some of 1
            st = w.rainflow_feed(st, part)
        st = w.rainflow_finish(st)
        assert once.cycles == c_ref and st.cycles == c_ref
        np.testing.assert_allclose(once.damage, d_ref, rtol=1e-12)
        np.testing.assert_allclose(st.damage, once.damage, rtol=1e-12)
        assert np.allclose(st.counts, once.counts, rtol=0, atol=1e-12)
        assert abs(sum(once.counts) - c_ref) < 1e-9
        # m = 1: half the travel
        assert once.damage[0] == pytest.approx(0.5 * np.abs(np.diff(x)).sum(), rel=1e-12)


def test_threshold_ignores_small_reversals_like_a_hysteresis_filter():
    rng = np.random.default_rng(5)
    x = np.cumsum(rng.standard_normal(3000)) + 3 * np.sin(np.arange(3000) / 50)
    for thr in (0.5, 2.0, 5.0):
        spec = w.WearSpec(threshold=thr)
        c_ref, d_ref = reference_figures(hysteresis(list(x), thr))
        st = w.rainflow_init(spec)
        for part in np.array_split(x, 17):
            st = w.rainflow_feed(st, part, spec)
        st = w.rainflow_finish(st, spec)
        assert st.cycles == c_ref
        np.testing.assert_allclose(st.damage, d_ref, rtol=1e-12)
    assert w.rainflow_count(x, w.WearSpec(threshold=2.0)).cycles < w.rainflow_count(x).cycles


def test_wear_exponents_parse_and_reject():
    assert w.parse_exponents("1, 3,5") == (1.0, 3.0, 5.0)
    for bad in ("", "a", "1,-3", "0"):
        with pytest.raises(ValueError, match="positive numbers"):
            w.parse_exponents(bad)


def check_power_against_the_turbine_on_the_gvo(df, r):
    """The power block: the ``rainflow`` package's count of the unit's power computed from the
    GVO at every integration step by the turbine model's discretisation (``HydroTurbine``'s
    ``hold_lag``, K = 1, Tw 1.5 s; in Python floats) from rest at the GVO's first value,
    sampled at the output step 0.2 s; dt 0.01 s, linear input."""
    from govjax.model.turbine import hold_coefficients, hold_lag
    from govjax.sim.drivers import simulate_gvo

    y = np.asarray(simulate_gvo(df, numerics=Numerics(output_step=0.01,
                                                      input_interp="linear"))).tolist()
    a, b = (float(v) for v in hold_coefficients(1.5, 0.01))
    q, y_prev, p = y[0], y[0], []      # the turbine at rest at the GVO's first (rest) value
    for v in y:
        q = hold_lag(q, y_prev, v, a, b)
        p.append(3.0 * q - 2.0 * v)
        y_prev = v
    c_ref, d_ref = reference_figures(np.asarray(p)[0::20])
    assert r["cycles"] == c_ref
    np.testing.assert_allclose([r["damage_sum"][m] for m in ("1", "3", "5")], d_ref, rtol=1e-9)


def test_simulate_wear_half_travel_and_chunking():
    """m = 1 is half the raw GVO travel of the movement indicators (an independent sum in the
    scan); chunks of 60 s give the figures of one 300 s chunk; the other figures unchanged;
    the power block as ``check_power_against_the_turbine_on_the_gvo``."""
    df = random_frequency(300, seed=2)
    plain = simulate(df, closed_loop=False)
    r = simulate(df, closed_loop=False, wear=True)
    for k in ("distance_pu", "movements", "raw_distance_pu", "measured_std_hz", "duration_s"):
        assert getattr(r, k) == getattr(plain, k), k
    assert np.isnan(r.damage_proxy)
    assert r.measured_minutes_outside_band == plain.measured_minutes_outside_band
    g = r.wear["gvo"]
    assert 2 * g["damage_sum"]["1"] == pytest.approx(r.raw_distance_pu, rel=1e-12)
    chunked = simulate(df, numerics=Numerics(chunk_intervals=60, input_interp="linear"),
                       closed_loop=False, wear=True).wear
    for sig in ("gvo", "power"):
        assert chunked[sig]["cycles"] == r.wear[sig]["cycles"]
        for m, v in r.wear[sig]["damage_sum"].items():
            assert chunked[sig]["damage_sum"][m] == pytest.approx(v, rel=1e-12)
    assert sum(g["range_histogram"]["counts"]) == pytest.approx(g["cycles"])
    check_power_against_the_turbine_on_the_gvo(df, r.wear["power"])


def _gvo_check(df, interp, p=GovernorParams(kp=2.0, ki=0.8333)):
    """govjax's GVO rainflow figures against rainflow's count of the reference loop's GVO."""
    r = simulate(df, p, numerics=Numerics(input_interp=interp), open_loop=True,
                 closed_loop=False, wear=True).wear["gvo"]
    ref = simulate_reference(df, kp=p.kp, ki=p.ki, interp=interp, closed_loop=False,
                             record=True)
    c_ref, d_ref = reference_figures(ref["y_open"])  # from the GVO at rest at the start
    assert abs(r["cycles"] / c_ref - 1) < 0.01, (r["cycles"], c_ref)
    for m, d in zip(("1", "3", "5"), d_ref):
        assert abs(r["damage_sum"][m] / d - 1) < 0.02, (m, r["damage_sum"][m], d)
    return r["cycles"], c_ref


def test_gvo_rainflow_equals_an_independent_count_on_minutes_of_a_held_out_day(shared_week):
    """30 minutes of the held-out day 2015-01-05 (change-point input, dt 0.01 s, GVO at 0.2 s,
    threshold 0): cycles within 1 %, damage sums within 2 %."""
    st = govjax.Study(shared_week.slice(4 * 86400 + 36000, 4 * 86400 + 37800))
    cyc, ref = _gvo_check(st.inputs[0], st.reading.scan)
    assert cyc > 10


@pytest.mark.slow
def test_gvo_rainflow_equals_an_independent_count_on_a_held_out_day(shared_week):
    """The whole held-out day 2015-01-05 (the measured week's fifth day), same numerics."""
    st = govjax.Study(shared_week.slice(4 * 86400, 5 * 86400))
    _gvo_check(st.inputs[0], st.reading.scan)


def test_minutes_outside_the_band_equal_a_count_on_the_recorded_trace():
    """The closed loop's minutes outside 49.9-50.1 Hz (accumulated in the scan) equal a count
    on ``trace``'s recorded frequency at the input readings; the measured ones a count on the
    input. dt 0.01 s, linear input, readings every 1 s."""
    df = random_frequency(400, seed=9, std_hz=0.09)
    r = simulate(df[:-1])
    tr = trace(df, duration_s=df.size - 2)
    n_out = 5                                   # output samples per 1 s interval at 0.2 s
    f_cl = tr["f_cl_hz"][::n_out]
    assert f_cl.size == df.size - 2
    sim = np.sum(np.abs(f_cl - 50) > 0.1 + 1e-9) / 60
    meas = np.sum(np.abs(50 * df[:-2]) > 0.1 + 1e-9) / 60
    assert sim > 1 and meas > 1
    assert r.freq_minutes_outside_band == pytest.approx(sim, abs=1e-12)
    assert r.measured_minutes_outside_band == pytest.approx(meas, abs=1e-12)

