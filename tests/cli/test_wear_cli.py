"""``govjax simulate --wear``: the JSON ``wear`` block as named, the exponents followed, the
minutes outside 49.9-50.1 Hz counted on the input file independently, one-line errors."""

import json

import numpy as np
import pandas as pd
import pytest

from govjax.cli import main

from helpers import random_frequency


@pytest.fixture(scope="module")
def csv_ten_minutes(tmp_path_factory):
    p = tmp_path_factory.mktemp("wear") / "ten_minutes.csv"
    df = random_frequency(600, seed=4, std_hz=0.08)
    t = pd.date_range("2020-01-01", periods=df.size, freq="1s")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%d %H:%M:%S"),
                  "frequency_hz": np.round(50 * (1 + df), 3)}).to_csv(p, index=False)
    return str(p)


def test_simulate_wear_json(capsys, csv_ten_minutes):
    assert main(["simulate", "--data", csv_ten_minutes, "--wear", "--wear-exponents", "1,2",
                 "--input-interp", "linear", "--json", "--no-progress"]) == 0
    d = json.loads(capsys.readouterr().out)
    for sig in ("gvo", "power"):
        b = d["wear"][sig]
        assert set(b["damage_sum"]) == {"1", "2"}
        assert set(b["range_histogram"]) == {"edges_pu", "counts"}
        assert len(b["range_histogram"]["counts"]) == len(b["range_histogram"]["edges_pu"]) - 1
        assert b["cycles"] > 0 and "0.2 s" in b["signal"]
    assert 2 * d["wear"]["gvo"]["damage_sum"]["1"] == pytest.approx(d["raw_distance_pu"],
                                                                      rel=1e-12)
    # the measured minutes outside the band: readings 0 .. n-2 of the file (one per interval)
    f = pd.read_csv(csv_ten_minutes)["frequency_hz"].to_numpy()[:-1]
    assert d["measured_minutes_outside_band"] == pytest.approx(
        np.sum(np.abs(f - 50) > 0.1 + 1e-9) / 60, abs=1e-12)
    assert d["measured_minutes_outside_band"] > 0.5
    assert d["freq_minutes_outside_band"] >= 0


def test_simulate_wear_bad_exponents(capsys, csv_ten_minutes):
    assert main(["simulate", "--data", csv_ten_minutes, "--wear", "--wear-exponents", "3,x",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--wear-exponents" in err and "1,3,5" in err


def test_segmented_record_sums_the_minutes_and_refuses_wear(capsys, tmp_path):
    """A record split by a long gap: the measured minutes outside the band are the segments'
    (a count on each part of the file), and --wear asks for one uninterrupted record."""
    hz = np.round(50 * (1 + random_frequency(900, seed=8, std_hz=0.08)), 3)
    t = pd.date_range("2020-01-01", periods=hz.size, freq="1s")
    keep = np.r_[0:300, 600:900]                 # a 300 s gap
    p = tmp_path / "gap.csv"
    pd.DataFrame({"time_utc": t[keep].strftime("%Y-%m-%d %H:%M:%S"),
                  "frequency_hz": hz[keep]}).to_csv(p, index=False)
    assert main(["simulate", "--data", str(p), "--max-gap", "60", "--input-interp", "linear",
                 "--json", "--no-progress"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["segments"]["simulated"] == 2
    want = sum(np.sum(np.abs(part[:-1] - 50) > 0.1 + 1e-9) for part in (hz[0:300], hz[600:900]))
    assert want > 30
    assert d["measured_minutes_outside_band"] == pytest.approx(want / 60, abs=1e-12)
    assert main(["simulate", "--data", str(p), "--max-gap", "60", "--wear",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--start/--end" in err
