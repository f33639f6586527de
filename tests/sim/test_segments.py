"""Segments: a record split by a long gap is simulated part by part from steady state and the
indicators merged (sums; exact merge of the frequency moments), and the CLI does so."""

import json

import numpy as np
import pandas as pd
import pytest

from govjax import Numerics, Study, cli
from govjax.data import DataError, FrequencyRecord, synthetic_nordic
from govjax.data.readers import read_frequency
from govjax.data.segments import SegmentedRecord
from govjax.sim.indicators import merge_mean_std

from helpers import simulate

T0 = pd.Timestamp("2015-01-01", tz="UTC")


@pytest.fixture(scope="module")
def two_parts():
    hz = synthetic_nordic(days=0.1).hz
    a = FrequencyRecord(hz[:3000], 1.0, T0, "a")
    b = FrequencyRecord(hz[4000:7000], 1.0, T0 + pd.Timedelta(seconds=4000), "b")
    return SegmentedRecord((a, b), "two parts", {})


def test_merge_moments_is_exact():
    rng = np.random.default_rng(1)
    x, y = rng.normal(1, 2, 100), rng.normal(-3, 0.5, 37)
    n, m, s = merge_mean_std([(x.size, x.mean(), x.std()), (y.size, y.mean(), y.std())])
    z = np.concatenate([x, y])
    assert n == 137 and m == pytest.approx(z.mean()) and s == pytest.approx(z.std())


def test_simulate_segments_sums_and_merges(two_parts):
    nu = Numerics(threshold=1e-4, input_interp="linear")
    t = Study(two_parts, numerics=nu).simulate()
    parts = [simulate(s.df, numerics=nu) for s in two_parts.segments]
    assert t.distance_pu == pytest.approx(sum(p.distance_pu for p in parts), rel=1e-12)
    assert t.movements == sum(p.movements for p in parts)
    assert t.duration_s == sum(p.duration_s for p in parts)
    # measured statistics are taken at each interval's start: samples 0..n-2 of each part
    meas = np.concatenate([s.hz[:-1] for s in two_parts.segments])
    assert t.measured_mean_offset_hz == pytest.approx(50 - meas.mean(), abs=1e-12)
    assert t.measured_std_hz == pytest.approx(meas.std(), rel=1e-9)
    d = t.as_dict()
    assert d["segments"]["simulated"] == 2 and len(d["segments"]["per_segment"]) == 2
    json.dumps(d, allow_nan=False)
    # the same through the batch path
    again = Study(two_parts, numerics=nu).simulate_batch([Study(two_parts).plant.settings])
    assert float(again.distance_pu[0]) == pytest.approx(t.distance_pu, rel=1e-12)


def test_short_segments_are_skipped_and_listed(two_parts):
    c = FrequencyRecord(two_parts.segments[1].hz[:30], 1.0, T0 + pd.Timedelta(seconds=8000))
    rec = SegmentedRecord(two_parts.segments + (c,), "three", {})
    res = Study(rec, min_segment_s=60).simulate()
    assert len(res.skipped) == 1 and res.skipped[0]["index"] == 2
    assert "min_segment_s" in res.skipped[0]["why"]


def test_segmented_record_refuses_to_be_one_array(two_parts):
    for attr in ("hz", "df"):
        with pytest.raises(DataError, match="Study"):
            getattr(two_parts, attr)
    assert two_parts.n == 6000 and two_parts.span_s == 7000.0
    assert two_parts.longest() is two_parts.segments[0]
    with pytest.raises(DataError, match="overlap"):
        SegmentedRecord((two_parts.segments[1], two_parts.segments[0]))


@pytest.fixture(scope="module")
def gap_file(tmp_path_factory):
    """A CSV with a 20-minute hole: two segments of 50 and 40 min."""
    hz = synthetic_nordic(days=0.1).hz[:6600]
    t = pd.date_range(T0, periods=6600, freq="1s")
    keep = np.r_[0:3000, 4200:6600]
    p = tmp_path_factory.mktemp("gap") / "gap.csv"
    p.write_text("time_utc,frequency_hz\n" + "".join(
        f"{a:%Y-%m-%d %H:%M:%S},{b:.5f}\n" for a, b in zip(t[keep], hz[keep])))
    return p


def test_cli_simulate_and_reproduce_on_segments(gap_file, capsys):
    assert cli.main(["simulate", "--data", str(gap_file), "--json", "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["segments"]["simulated"] == 2
    assert out["duration_s"] == pytest.approx(2999 + 2399)
    assert len(out["data"]["segments"]) == 2
    rec = read_frequency(gap_file)
    parts = [simulate(Study(rec).reading.input_of(s)) for s in rec.segments]
    assert out["distance_pu"] == pytest.approx(sum(p.distance_pu for p in parts), rel=1e-9)
    assert cli.main(["simulate", "--data", str(gap_file), "--allow-long-gaps", "--json",
                     "--no-progress"]) == 0
    assert "segments" not in json.loads(capsys.readouterr().out)
    assert cli.main(["simulate", "--data", str(gap_file), "--mode", "smooth", "--grad",
                     "--no-progress"]) == 2
    assert "segments" in capsys.readouterr().err


def test_cli_trace_and_spectrum_pick_a_segment(gap_file, capsys, tmp_path):
    assert cli.main(["trace", "--data", str(gap_file), "--at", "4300", "--duration", "600",
                     "--json", "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "segment from" in out["data"]["segment_used"]
    assert cli.main(["trace", "--data", str(gap_file), "--at", "2800", "--duration", "600",
                     "--no-progress"]) == 2
    assert "inside one segment" in capsys.readouterr().err
    assert cli.main(["spectrum", "--data", str(gap_file), "--json", "--no-progress"]) == 0
    assert "longest" in json.loads(capsys.readouterr().out)["data"]["segment_used"]


def test_merged_segments_sum_their_minutes_outside_the_band_and_damage_proxy():
    from govjax.sim.drivers import SimResult
    from govjax.sim.study import merge_results

    a = SimResult(1.0, 2, 1.0, 0.0, 0.01, 0.0, 0.01, 60.0, 1.5, 2.0, 0.25)
    b = SimResult(2.0, 3, 2.0, 0.0, 0.01, 0.0, 0.01, 120.0, 0.5, 1.0, 0.5)
    m = merge_results([a, b], [60, 120])
    assert (m.freq_minutes_outside_band, m.measured_minutes_outside_band,
            m.damage_proxy, m.duration_s) == (2.0, 3.0, 0.75, 180.0)
