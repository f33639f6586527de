"""The Study: one reading for one file in every command, one duration_s, the cost estimate
beside the count, a constant offset that moves nothing, the library's obvious call giving the
command line's answer."""

import json

import numpy as np
import pandas as pd
import pytest

import govjax
from govjax import GovernorParams, Numerics, Study
from govjax.cli import main
from govjax.data import FrequencyRecord, read_frequency

T0 = pd.Timestamp("2015-01-01", tz="UTC")


def _run(capsys, argv):
    code = main(argv + ["--no-progress"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


@pytest.fixture(scope="module")
def held_with_gap(tmp_path_factory):
    """2 h whose values are held for 10 s (a staircase), with a 20-minute hole."""
    rng = np.random.default_rng(3)
    n = 7200
    walk = np.cumsum(rng.normal(0, 0.003, n // 10))
    hz = 50 + np.repeat(walk - walk.mean(), 10)          # each value held for 10 s
    t = pd.date_range(T0, periods=n, freq="1s")
    keep = np.r_[0:3000, 4200:n]
    p = tmp_path_factory.mktemp("held") / "held.csv"
    p.write_text("time_utc,frequency_hz\n" + "".join(
        f"{a:%Y-%m-%d %H:%M:%S},{b:.4f}\n" for a, b in zip(t[keep], hz[keep])))
    return str(p)


def test_one_reading_for_one_file_in_every_command(held_with_gap, capsys, tmp_path):
    """The staircase with a long gap bridged by --allow-long-gaps: every command reads it
    between change points, decided on the measured samples alone, and says so."""
    common = ["--data", held_with_gap, "--allow-long-gaps", "--json"]
    sim = _run(capsys, ["simulate"] + common)
    rep = _run(capsys, ["reproduce", "--table", "3"] + common)
    tr = _run(capsys, ["trace", "--at", "600", "--duration", "600"] + common)
    sp = _run(capsys, ["spectrum"] + common)
    page = _run(capsys, ["report", "--quick", "--no-tune", "--out", str(tmp_path / "r")]
                + common)
    used = {sim["data"]["input_interp_used"], rep["data"]["input_interp_used"],
            tr["data"]["input_interp_used"], sp["data"]["input_interp_used"],
            page["input_interp_used"]}
    assert len(used) == 1, used
    (u,) = used
    assert u.startswith("change-point (auto") and "left out" in u
    for res in (sim, rep, tr):
        assert res["numerics"]["input_interp"] == "change-point"


def test_duration_s_is_first_to_last_sample_everywhere(tmp_path, capsys):
    """11 one-second samples span 10 s from the first to the last: the GVO reader, the data
    summary and a simulation say so alike."""
    t = pd.date_range(T0, periods=11, freq="1s")
    g = tmp_path / "gvo.csv"
    g.write_text("time_utc,gvo_pu\n" + "".join(f"{a:%Y-%m-%d %H:%M:%S},{0.5 + 0.001 * i}\n"
                                               for i, a in enumerate(t)))
    f = tmp_path / "f.csv"
    f.write_text("time_utc,frequency_hz\n" + "".join(
        f"{a:%Y-%m-%d %H:%M:%S},{50 + 0.01 * np.sin(i)}\n" for i, a in enumerate(t)))
    gvo = _run(capsys, ["gvo", str(g), "--json"])
    ins = _run(capsys, ["data", "inspect", str(f), "--json"])
    sim = _run(capsys, ["simulate", "--data", str(f), "--min-segment", "0", "--json"])
    assert gvo["duration_s"] == ins["duration_s"] == sim["duration_s"] == 10.0
    assert ins["span_s"] == 11.0
    rec = read_frequency(f)
    assert (rec.duration_s, rec.span_s) == (10.0, 11.0)


def test_the_cost_estimate_is_within_1_5_of_the_count(capsys):
    """The case whose estimate was 8.6 times too low: 6 h synthetic, four parameters, the
    proxy on everything at the full step. Estimate and count come from one counter."""
    res = _run(capsys, ["tune", "--days", "0.25", "--params", "kp,ki,tf,floating_dead_zone",
                        "--iterations", "6", "--dt", "0.05", "--proxy-days", "all",
                        "--max-freq-std", "default", "--json"])
    c = res["cost"]
    ratio = c["estimated_full_simulation_equivalents"] / c["full_simulation_equivalents"]
    assert 1 / 1.5 <= ratio <= 1.5, c


@pytest.mark.parametrize("offset_hz", [-0.05, 0.5])
def test_a_constant_offset_changes_no_distance(offset_hz):
    """The same 5-minute record shifted by a constant: each run starts at rest at its own first
    sample, so the GV travel changes by less than 0.5 % (it was +15 % at -0.05 Hz and +42 % for
    30 minutes 0.5 Hz low when every run started at the 50 Hz steady state)."""
    rng = np.random.default_rng(5)
    hz = 50 + np.cumsum(rng.normal(0, 0.002, 1800))
    hz = 50 + 0.04 * (hz - hz.mean()) / hz.std()
    nu = Numerics(input_interp="linear")
    for minutes in (5, 30):
        x = hz[: minutes * 60 + 1]
        base = govjax.simulate(FrequencyRecord(x, 1.0), numerics=nu)
        moved = govjax.simulate(FrequencyRecord(x + offset_hz, 1.0), numerics=nu)
        assert abs(moved.distance_pu / base.distance_pu - 1) < 0.005, minutes


def test_the_obvious_library_call_gives_the_command_lines_answer(shared_week_path, capsys):
    """``govjax.simulate(record)`` reads the record as ``govjax simulate`` does (here the
    staircase between change points); the raw samples read linearly give another answer."""
    rec = read_frequency(shared_week_path, start="2015-01-02 00:00", end="2015-01-02 06:00")
    lib = govjax.simulate(rec)
    cli = _run(capsys, ["simulate", "--data", str(shared_week_path), "--start", "2015-01-02 00:00",
                        "--end", "2015-01-02 06:00", "--json"])
    assert lib.distance_pu == cli["distance_pu"] and lib.movements == cli["movements"]
    assert Study(rec).reading.used == "change-point"
    raw = govjax.simulate(rec.df, numerics=Numerics(input_interp="linear"))
    assert raw.distance_pu > 1.05 * lib.distance_pu
    # the array alone is read the same way as the record it came from
    assert govjax.simulate(rec.df).distance_pu == pytest.approx(lib.distance_pu, rel=1e-9)


def test_movements_is_an_integer_in_exact_mode_everywhere(capsys):
    r = govjax.simulate(0.0003 * np.sin(np.arange(601.0) / 9))
    assert isinstance(r.as_dict()["movements"], int)
    res = _run(capsys, ["tune", "--days", "0.05", "--params", "kp,ki", "--iterations", "2",
                        "--dt", "0.05", "--proxy-days", "all", "--max-freq-std", "default",
                        "--json"])
    assert isinstance(res["movements"], int) and isinstance(res["default"]["movements"], int)


def test_a_study_refuses_conflicting_plant_or_numerics():
    st = Study(0.0003 * np.sin(np.arange(601.0) / 9))
    with pytest.raises(TypeError, match="carries its plant"):
        govjax.simulate(st, plant=govjax.Plant())
    with pytest.raises(TypeError, match="reading is decided once"):
        st.with_numerics(input_interp="hold")
    assert st.with_numerics(dt=0.05).reading is st.reading
    assert st.slice(0, 300).reading is st.reading
    assert st.settings(kp=2.0) == GovernorParams(kp=2.0)
