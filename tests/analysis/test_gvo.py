"""Measured GVO: reading, movement indicators equal to the reference counter, the threshold
sweep (Figure 5), and simulated against measured over the same interval (Figure 4)."""

import json

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from govjax import GovernorParams, cli

from govjax.analysis import gvo
from govjax.data.gvo import read_gvo

from govjax.sim.study import Study
from govjax.data import DataError, FrequencyRecord, synthetic_nordic
from govjax.sim.indicators import movements_numpy

T0 = pd.Timestamp("2015-01-01", tz="UTC")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from([-2e-4, -5e-5, 0.0, 0.0, 3e-5, 1e-4, 4e-4]), min_size=0,
                max_size=80), st.sampled_from([0.0, 4e-5, 1e-4, 3e-4]))
def test_vectorised_movements_equal_the_reference(steps, thr):
    y = np.concatenate([[0.3], 0.3 + np.cumsum(steps)])
    a, d = gvo.movements(y, thr)
    ra, rd = movements_numpy(y, thr)
    assert a == ra and d == pytest.approx(rd, abs=1e-15)
    sw = gvo.threshold_sweep(y, [thr])
    assert sw["amount"] == [ra] and sw["distance_pu"][0] == pytest.approx(rd, abs=1e-15)


def test_sweep_is_monotone_and_starts_at_everything():
    rng = np.random.default_rng(0)
    y = 0.5 + np.cumsum(rng.normal(0, 1e-4, 5000) * (rng.random(5000) < 0.4))
    sw = gvo.threshold_sweep(y)
    assert sw["threshold_pu"][0] == 0.0
    assert sw["amount"][0] == sw["movements_without_threshold"]
    assert sw["distance_pu"][0] == pytest.approx(np.abs(np.diff(y)).sum())
    assert all(np.diff(sw["amount"]) <= 0) and all(np.diff(sw["distance_pu"]) <= 1e-15)


def _write_gvo(path, t, y_pu, percent=True, col="GVO [%]"):
    v = y_pu * 100 if percent else y_pu
    path.write_text(f"time,{col}\n" + "".join(f"{a:%Y-%m-%d %H:%M:%S.%f},{b:.6f}\n"
                                              for a, b in zip(t, v)))
    return path


def test_read_gvo_units_and_gaps(tmp_path):
    t = pd.date_range(T0, periods=600, freq="200ms")
    y = 0.6 + 0.01 * np.sin(np.arange(600) / 20)
    g = read_gvo(_write_gvo(tmp_path / "g.csv", t, y))
    assert g.report["unit"]["unit"] == "percent" and g.report["unit"]["how"] == "detected"
    np.testing.assert_allclose(g.y, y, atol=1e-8)
    assert g.interval_s == pytest.approx(0.2) and g.start == T0
    g2 = read_gvo(_write_gvo(tmp_path / "p.csv", t, y, percent=False, col="opening"),
                      unit="pu")
    np.testing.assert_allclose(g2.y, y, atol=1e-6)
    g3 = read_gvo(_write_gvo(tmp_path / "mm.csv", t, y * 3.5, percent=False,
                                 col="servo_mm"), stroke=350.0)
    np.testing.assert_allclose(g3.y, y / 100, atol=1e-8)
    keep = np.r_[0:200, 300:600]                               # a 20 s hole: two segments
    gs = read_gvo(_write_gvo(tmp_path / "h.csv", t[keep], y[keep]))
    assert len(gs.segments) == 2
    a, d = gvo.movements(gs, 0.0)
    assert a == sum(movements_numpy(s.y)[0] for s in gs.segments)
    with pytest.raises(DataError, match="percent"):
        read_gvo(tmp_path / "g.csv", unit="degrees")


@pytest.fixture(scope="module")
def measured_pair(tmp_path_factory):
    """A frequency record (with timestamps) and the GVO the default governor makes of it,
    logged as an absolute opening in percent every 0.2 s for 20 minutes from 30 min in."""
    d = tmp_path_factory.mktemp("pair")
    hz = synthetic_nordic(days=0.05).hz
    t = pd.date_range(T0, periods=hz.size, freq="1s")
    fp = d / "f.csv"
    fp.write_text("time_utc,frequency_hz\n" + "".join(
        f"{a:%Y-%m-%d %H:%M:%S},{b:.6f}\n" for a, b in zip(t, hz)))
    rec = FrequencyRecord(hz, 1.0, T0)
    tr = Study(rec).trace(start_s=1800.0, duration_s=1200.0)
    tg = T0 + pd.to_timedelta(tr["t_s"], unit="s")
    gp = _write_gvo(d / "g.csv", tg, 0.55 + tr["y_open"])
    return fp, gp


def test_compare_recovers_its_own_simulation(measured_pair):
    fp, gp = measured_pair
    from govjax.data.readers import read_frequency

    st = Study(read_frequency(fp))
    c = gvo.compare(read_gvo(gp), st)
    assert c["correlation"] > 0.999
    assert c["rms_difference_pu"] < 0.02 * c["std_measured_pu"]
    assert c["settle_s"] == pytest.approx(300.0)
    assert c["simulated"]["amount"] == pytest.approx(c["measured"]["amount"], rel=0.05)
    assert c["start"] == str(T0 + pd.Timedelta(seconds=1800))
    other = gvo.compare(read_gvo(gp), st, GovernorParams(floating_dead_zone=0.0002))
    assert other["correlation"] < c["correlation"]


def test_compare_and_calibrate_judge_a_log_alike(measured_pair):
    """One alignment and one residual: ``compare``'s RMS difference is calibration's residual
    before the fit, at the same settings, plant and settling time."""
    from govjax.analysis import calibrate as cal
    from govjax.data.readers import read_frequency

    fp, gp = measured_pair
    st = Study(read_frequency(fp))
    p = GovernorParams(kp=2.0, ki=0.8)
    c = gvo.compare(read_gvo(gp), st, p, settle_s=200.0)
    data = cal.align(read_gvo(gp), st, settle_s=200.0)
    res = cal.calibrate(data, ["ty"], p, st.plant.actuator, st.numerics,
                        cal.FitOptions(starts=1, iterations=1, gn_steps=0))
    assert c["rms_difference_pu"] == pytest.approx(res["rms_before_pu"], rel=1e-12)


def test_cli_gvo_sweep_and_compare(measured_pair, tmp_path, capsys):
    fp, gp = measured_pair
    assert cli.main(["gvo", str(gp), "--plot", str(tmp_path / "sweep.png"), "--data", str(fp),
                     "--compare-plot", str(tmp_path / "cmp.png"), "--json",
                     "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sampling_s"] == pytest.approx(0.2)
    assert out["compare"]["correlation"] > 0.999
    assert (tmp_path / "sweep.png").stat().st_size > 10_000
    assert (tmp_path / "cmp.png").stat().st_size > 10_000
    assert cli.main(["gvo", str(gp), "--thresholds", "0,1e-4", "--no-progress"]) == 0
    assert "threshold" in capsys.readouterr().out
    assert cli.main(["gvo", str(gp), "--thresholds", "a,b", "--no-progress"]) == 2
