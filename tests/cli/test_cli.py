"""The command line: JSON keys other tools read, files written, clear errors."""

import json

import pandas as pd
import pytest

from govjax.cli import main

from helpers import random_frequency


@pytest.fixture(scope="module")
def csv_two_hours(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "two_hours.csv"
    df = random_frequency(7200, seed=7)
    t = pd.date_range("2020-01-01", periods=df.size, freq="1s", tz="UTC")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%d %H:%M:%S"), "frequency_hz": 50 * (1 + df)}).to_csv(
        p, index=False)
    return str(p)


def run_json(capsys, argv):
    assert main(argv + ["--json", "--no-progress"]) == 0
    return json.loads(capsys.readouterr().out)


def test_simulate_json_keys(capsys, csv_two_hours):
    r = run_json(capsys, ["simulate", "--data", csv_two_hours, "--kp", "2", "--ki", "0.8333",
                          "--floating-dead-zone", "0.0002"])
    for k in ("distance_pu", "movements", "freq_mean_offset_hz", "freq_std_hz", "duration_s",
              "settings", "numerics"):
        assert k in r
    assert r["settings"]["kp"] == 2.0 and r["settings"]["floating_dead_zone"] == 0.0002
    assert r["numerics"]["dt_s"] == 0.01 and r["numerics"]["output_step_s"] == 0.2
    assert r["numerics"]["input_interp"] == "linear"       # 1 s data that change every second
    assert r["duration_s"] == 7200
    assert r["distance_pu"] > 0


def test_simulate_window_and_numerics_options(capsys, csv_two_hours):
    r = run_json(capsys, ["simulate", "--data", csv_two_hours, "--start", "2020-01-01 00:30:00",
                          "--end", "2020-01-01 01:30:00", "--dt", "0.005", "--input-interp", "hold",
                          "--output-step", "0.5", "--threshold", "1e-4"])
    assert r["duration_s"] == pytest.approx(3599, abs=1)
    assert r["numerics"]["input_interp"] == "hold" and r["numerics"]["dt_s"] == 0.005
    assert r["numerics"]["threshold_pu"] == 1e-4


def test_simulate_grad_json(capsys, csv_two_hours):
    r = run_json(capsys, ["simulate", "--data", csv_two_hours, "--end", "1800", "--mode", "smooth",
                          "--temperature", "1e-6", "--grad"])
    for o in ("distance_pu", "freq_std_hz", "movements"):
        assert set(r["grad"][o]) == {"kp", "ki", "tf", "dead_zone", "floating_dead_zone"}
    assert r["grad"]["distance_pu"]["kp"] > 0
    assert r["mode"] == "smooth"


def test_reproduce_writes_table_files(capsys, csv_two_hours, tmp_path):
    r = run_json(capsys, ["reproduce", "--table", "4", "--data", csv_two_hours, "--end", "3600",
                          "--out", str(tmp_path)])
    assert r["table"] == 4 and len(r["rows"]) == 10
    row = r["rows"][1]
    for k in ("settings", "formula_distance_pu", "formula_pct", "formula_df_pct", "sim",
              "sim_pct", "paper"):
        assert k in row
    assert set(row["sim"]) == {"distance_pu", "movements", "freq_mean_offset_hz", "freq_std_hz"}
    for ext in ("md", "json", "png"):
        assert (tmp_path / f"table4.{ext}").stat().st_size > 0


def test_spectrum_and_trace(capsys, csv_two_hours, tmp_path):
    r = run_json(capsys, ["spectrum", "--data", csv_two_hours, "--out", str(tmp_path / "s.png")])
    assert 50 < r["dominant_period_s"] < 70          # the test signal's 60 s oscillation
    # a 60 s peak may be the publisher's whole-minute sampling: the text says so, as the plot
    flagged = r["dominant_possible_sampling_artefact"]
    assert flagged == (abs(r["dominant_period_s"] - 60.0) <= 0.6)
    assert main(["spectrum", "--data", csv_two_hours]) == 0
    text = capsys.readouterr().out
    assert ("possibly a sampling artefact" in text) == flagged
    r = run_json(capsys, ["trace", "--data", csv_two_hours, "--at", "600", "--duration", "600",
                          "--out", str(tmp_path / "t.png"), "--csv", str(tmp_path / "t.csv")])
    tr = pd.read_csv(tmp_path / "t.csv")
    assert len(tr) == 600 * 5 and {"y_open", "f_cl_hz"} <= set(tr.columns)


@pytest.mark.parametrize("argv,msg", [
    (["simulate", "--bp", "0"], "bp"),
    (["simulate", "--ki", "-1"], "ki"),
    (["simulate", "--output-step", "0.3"], "output step"),
    (["simulate", "--grad"], "--mode smooth"),
    (["simulate", "--data", "/nonexistent.csv"], "nonexistent"),
])
def test_errors_are_clear(capsys, csv_two_hours, argv, msg):
    if "--data" not in argv:
        argv = argv + ["--data", csv_two_hours]
    assert main(argv + ["--no-progress"]) == 2
    err = capsys.readouterr().err
    assert msg in err and "error" in err
