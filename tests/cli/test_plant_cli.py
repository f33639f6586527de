"""--plant FILE on the command line: plant show round trip, one-line errors, the figures a
non-default plant changes, the paper's plant bit for bit, the ``plant`` object of every
command's JSON, and a held-out check against the independent plain-Python simulator."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from govjax.cli import main
from govjax.data.readers import read_frequency
from govjax.model.plant import plant_from_dict, plant_to_toml

from helpers import random_frequency
from sim.reference import simulate_reference  # tests/sim/reference.py

PLANTS = Path(__file__).resolve().parents[2] / "data" / "plants"
PAPER = str(PLANTS / "paper.toml")
WORN = str(PLANTS / "worn_unit_low_inertia.toml")
T0 = pd.Timestamp("2020-01-01", tz="UTC")

# non-default actuator, turbine and grid constants, and settings in service
CONSTANTS = """# test plant
[settings]
kp = 1.5
ki = 0.6
[actuator]
ty_s = 0.4          # s
backlash_pu = 0.0006
delay_s = 0.13
[turbine]
tw_s = 1.9
k_pu = 0.55
[grid]
m_s = 9.5
d_pu = 0.8
"""
INDICATORS = ("distance_pu", "movements", "raw_distance_pu", "freq_mean_offset_hz",
              "freq_std_hz", "measured_mean_offset_hz", "measured_std_hz", "duration_s")


def _csv(path, df):
    t = pd.date_range(T0, periods=df.size, freq="1s")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%d %H:%M:%S"),
                  "frequency_hz": 50 * (1 + df)}).to_csv(path, index=False)
    return str(path)


@pytest.fixture(scope="module")
def two_hours(tmp_path_factory):
    return _csv(tmp_path_factory.mktemp("plant") / "two_hours.csv", random_frequency(7200, seed=7))


@pytest.fixture(scope="module")
def constants(tmp_path_factory):
    p = tmp_path_factory.mktemp("plant") / "constants.toml"
    p.write_text(CONSTANTS)
    return str(p)


def run_json(capsys, argv):
    assert main(argv + ["--json", "--no-progress"]) == 0
    return json.loads(capsys.readouterr().out)


def run_error(capsys, argv):
    assert main(argv + ["--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    return err


# ------------------------------------------------------------------------- plant show
def test_plant_show_json_to_file_gives_the_same_plant(capsys, tmp_path):
    d = run_json(capsys, ["plant", "show", "--plant", WORN])
    assert d["source"] == WORN and d["unit"]["name"] == "G2 (worn linkage)"
    assert d["actuator"] == {"ty_s": 0.5, "backlash_pu": 0.0009, "delay_s": 0.15}
    f = tmp_path / "copy.toml"
    f.write_text(plant_to_toml(plant_from_dict(d)))
    d2 = run_json(capsys, ["plant", "show", "--plant", str(f)])
    assert d2 == dict(d, source=str(f))
    # the text output is itself a plant file
    assert main(["plant", "show", "--plant", WORN, "--ty", "0.7"]) == 0
    text = capsys.readouterr().out
    g = tmp_path / "text.toml"
    g.write_text(text)
    d3 = run_json(capsys, ["plant", "show", "--plant", str(g)])
    assert d3["actuator"]["ty_s"] == 0.7
    assert {k: d3[k] for k in ("settings_in_service", "turbine", "grid", "unit")} == \
        {k: d[k] for k in ("settings_in_service", "turbine", "grid", "unit")}


def test_plant_show_default_and_out(capsys, tmp_path):
    d = run_json(capsys, ["plant", "show"])
    assert d["source"] == "Table 1-2" and d["grid"] == {"m_s": 13.0, "d_pu": 0.5, "tp_s": 0.1}
    out = tmp_path / "mine.toml"
    d = run_json(capsys, ["plant", "show", "--grid-m", "8", "--kp", "2", "--out", str(out)])
    assert d["overrides"] == {"grid.m_s": "--grid-m", "settings.kp": "--kp"}
    assert d["settings_in_service"]["kp"] == 2.0
    assert "settings.kp (--kp)" in out.read_text().splitlines()[2]
    back = run_json(capsys, ["plant", "show", "--plant", str(out)])
    assert back["grid"]["m_s"] == 8.0 and back["settings_in_service"]["kp"] == 2.0
    assert "overrides" not in back
    # a setting equal to the file's (kp = 2.0 in service) is no override; the others are
    d = run_json(capsys, ["plant", "show", "--plant", WORN, "--kp", "2.0",
                          "--floating-dead-zone", "0.0004"])
    assert d["overrides"] == {"settings.floating_dead_zone": "--floating-dead-zone"}
    assert d["settings_in_service"]["floating_dead_zone"] == 0.0004


# ------------------------------------------------------------------------- bad files
@pytest.mark.parametrize("text,line,words", [
    ("[actuator]\nty_s = 0.3\nbaclash_pu = 0.001\n", 3, ["baclash_pu", "backlash_pu"]),
    ("[unit]\nname = 'G1'\n\n[actuator]\nty_s = -0.25\n", 5, ["ty_s", "-0.25"]),
    ("[grid]\nm_s = 'thirteen'\n", 2, ["m_s", "number"]),
    ("[actuator]\nty_s = 0.3\n[turbines]\ntw_s = 1.5\n", 3, ["turbines", "turbine"]),
    ("[actuator]\nty_s = \n", 2, ["TOML"]),
])
def test_bad_plant_file_is_one_line_naming_key_file_and_line(capsys, tmp_path, text, line,
                                                             words):
    f = tmp_path / "unit.toml"
    f.write_text(text)
    err = run_error(capsys, ["simulate", "--days", "0.01", "--plant", str(f)])
    assert f"{f}:{line}:" in err
    for w in words:
        assert w in err
    assert run_error(capsys, ["plant", "show", "--plant", str(f)]) == err.replace(
        "govjax simulate", "govjax plant show")


def test_bad_flag_and_missing_file(capsys, tmp_path):
    err = run_error(capsys, ["simulate", "--days", "0.01", "--td", "-0.1"])
    assert "--td" in err and "delay" in err
    err = run_error(capsys, ["simulate", "--days", "0.01", "--plant", str(tmp_path / "no.toml")])
    assert "no.toml" in err


# ------------------------------------------------------------------------- figures
def test_paper_plant_file_equals_no_file_bit_for_bit(capsys, two_hours):
    a = run_json(capsys, ["simulate", "--data", two_hours, "--kp", "2", "--ki", "0.8333"])
    b = run_json(capsys, ["simulate", "--data", two_hours, "--kp", "2", "--ki", "0.8333",
                          "--plant", PAPER])
    for k in INDICATORS:
        assert a[k] == b[k], k
    assert b["plant"]["source"] == PAPER and a["plant"]["source"] == "Table 1-2"


def test_more_backlash_fewer_movements(capsys, two_hours):
    base = run_json(capsys, ["simulate", "--data", two_hours])
    worn = run_json(capsys, ["simulate", "--data", two_hours, "--by", "0.0015"])
    assert worn["plant"]["overrides"] == {"actuator.backlash_pu": "--by"}
    # the backlash absorbs every reversal smaller than its width: fewer, and shorter, moves
    assert worn["movements"] < 0.8 * base["movements"]
    assert worn["distance_pu"] < base["distance_pu"]


def _linear_std_hz(df, k, study, ref=(1.0, 5 / 12, 0.04), ty=0.25, td=0.097, tw=1.5, m=13.0,
                   d=0.5):
    """Std [Hz] of the closed-loop frequency by the linearised model (no backlash, no tp pole),
    in the frequency domain: df_cl = (1 + G P H_ref) / (1 + G P H) df_meas, with
    H = C L / (1 + bp C L), C = Kp + Ki/s, L = exp(-s Td) / (Ty s + 1), P = K (1 - Tw s) /
    (1 + 0.5 Tw s), G = 1 / (M s + D) (docs/model.md sections 2-3)."""
    s = 2j * np.pi * np.fft.rfftfreq(df.size, 1.0)
    s[0] = 1e-12j

    def gov(kp, ki, bp):
        cl = (kp + ki / s) * np.exp(-s * td) / (ty * s + 1)
        return cl / (1 + bp * cl)

    gp = k * (1 - tw * s) / (1 + 0.5 * tw * s) / (m * s + d)
    r = (1 + gp * gov(*ref)) / (1 + gp * gov(*study))
    return 50 * np.fft.irfft(np.fft.rfft(df) * r, n=df.size).std()


def test_turbine_gain_changes_the_frequency_std_as_the_linear_model_says(capsys, two_hours):
    """Settings stronger than those in service (Kp 2, Ki 10/12) lower the frequency std, and
    more so with a stronger plant (K 0.2 -> 0.4); the simulated std follows the linearised
    model within 2 % for K = 0.2, 0.4, 0.6 (at larger K the loop nears instability: the
    turbine's non-minimum-phase zero, and the std rises again). With the in-service settings
    themselves the measured frequency comes back whatever K."""
    df = read_frequency(two_hours).df
    study = ["--kp", "2", "--ki", str(10 / 12)]
    sim = {k: run_json(capsys, ["simulate", "--data", two_hours, "--turbine-k", str(k)] + study)
           ["freq_std_hz"] for k in (0.2, 0.4, 0.6)}
    for k, v in sim.items():
        assert v == pytest.approx(_linear_std_hz(df, k, (2.0, 10 / 12, 0.04)), rel=0.02), k
    assert sim[0.4] < sim[0.2]
    assert _linear_std_hz(df, 0.4, (2.0, 10 / 12, 0.04)) < _linear_std_hz(df, 0.2,
                                                                           (2.0, 10 / 12, 0.04))
    same = run_json(capsys, ["simulate", "--data", two_hours, "--turbine-k", "0.6"])
    assert same["freq_std_hz"] == pytest.approx(same["measured_std_hz"], rel=0.01)


def test_plant_file_against_the_independent_simulator(capsys, tmp_path, constants):
    """Held out: non-default actuator and grid constants, one hour, the plain-Python loop
    of tests/sim/reference.py (written from docs/model.md) against ``simulate --plant``."""
    path = _csv(tmp_path / "one_hour.csv", random_frequency(3600, seed=11))
    study = dict(kp=2.0, ki=10 / 12, floating_dead_zone=0.0002)
    got = run_json(capsys, ["simulate", "--data", path, "--plant", constants, "--kp", "2",
                            "--ki", str(10 / 12), "--floating-dead-zone", "0.0002"])
    assert got["numerics"]["input_interp"] == "linear"
    assert got["settings"]["bp"] == 0.04          # from the in-service settings (Table 1 here)
    df = read_frequency(path).df
    ref = simulate_reference(df, ty=0.4, by=0.0006, td=0.13, Tw=1.9, K=0.55, M=9.5, D=0.8,
                             reference=dict(kp=1.5, ki=0.6), **study)
    assert got["distance_pu"] == pytest.approx(ref["distance_pu"], rel=0.02)
    assert got["freq_std_hz"] == pytest.approx(ref["freq_std_hz"], rel=0.02)
    assert got["movements"] == pytest.approx(ref["movements"], rel=0.05)
    # the same model, so in fact to rounding
    assert got["distance_pu"] == pytest.approx(ref["distance_pu"], rel=1e-9)
    assert got["freq_std_hz"] == pytest.approx(ref["freq_std_hz"], rel=1e-9)
    assert got["movements"] == ref["movements"]
    # and the constants matter: the paper's plant is far from it
    paper = simulate_reference(df, **study)
    assert abs(paper["freq_std_hz"] / ref["freq_std_hz"] - 1) > 0.02
    assert abs(paper["distance_pu"] / ref["distance_pu"] - 1) > 0.02


def test_in_service_settings_give_back_the_measured_frequency(capsys, two_hours):
    """No settings flags: the governor under study is the one in service, whose frequency was
    measured; the settings flags default to the file's."""
    r = run_json(capsys, ["simulate", "--data", two_hours, "--plant", WORN])
    assert r["settings"]["kp"] == 2.0 and r["settings"]["ki"] == 10 / 12
    assert r["freq_std_hz"] == pytest.approx(r["measured_std_hz"], rel=0.01)
    same = run_json(capsys, ["simulate", "--data", two_hours, "--plant", WORN, "--kp", "2",
                             "--ki", str(10 / 12)])
    for k in INDICATORS:
        assert same[k] == r[k], k
    # Table 1's settings on this plant: weaker than those in service, a larger std
    weak = run_json(capsys, ["simulate", "--data", two_hours, "--plant", WORN, "--kp", "1",
                             "--ki", str(5 / 12)])
    assert weak["freq_std_hz"] > 1.02 * r["freq_std_hz"]


# ------------------------------------------------------------------------- every command
def test_plant_object_in_simulate_trace_reproduce(capsys, two_hours, constants, tmp_path):
    for argv in (["simulate", "--data", two_hours, "--end", "1800"],
                 ["trace", "--data", two_hours, "--at", "600", "--duration", "300"],
                 ["reproduce", "--table", "3", "--data", two_hours, "--end", "900", "--dt",
                  "0.05"]):
        r = run_json(capsys, argv + ["--plant", constants, "--grid-d", "0.9"])
        assert r["plant"]["source"] == constants, argv[0]
        assert r["plant"]["actuator"] == {"ty_s": 0.4, "backlash_pu": 0.0006, "delay_s": 0.13}
        assert r["plant"]["grid"] == {"m_s": 9.5, "d_pu": 0.9, "tp_s": 0.1}
        assert r["plant"]["overrides"] == {"grid.d_pu": "--grid-d"}


def test_reproduce_uses_the_plant(capsys, two_hours, constants):
    argv = ["reproduce", "--table", "3", "--data", two_hours, "--end", "900", "--dt", "0.05"]
    a = run_json(capsys, argv)
    b = run_json(capsys, argv + ["--plant", constants])
    assert a["rows"][0]["sim"]["movements"] != b["rows"][0]["sim"]["movements"]


def test_plant_object_in_fcr(capsys, constants):
    r = run_json(capsys, ["fcr", "--plant", constants, "--by", "0.001"])
    assert r["plant"]["actuator"]["backlash_pu"] == 0.001
    assert r["plant"]["turbine"]["tw_s"] == 1.9
    r0 = run_json(capsys, ["fcr", "--plant", constants, "--tw", "0"])
    assert r0["plant"]["turbine"]["tw_s"] == 0.0 and r0["plant"]["overrides"]["turbine.tw_s"]


def test_plant_object_in_gvo_and_its_actuator_used(capsys, tmp_path, two_hours, constants):
    """A GVO made with the plant's actuator matches the simulation with that plant better than
    with the paper's."""
    tr = tmp_path / "tr.csv"
    assert main(["trace", "--data", two_hours, "--at", "1200", "--duration", "1800", "--csv",
                 str(tr), "--plant", constants, "--no-progress"]) == 0
    capsys.readouterr()
    t = pd.read_csv(tr)
    g = tmp_path / "gvo.csv"
    times = T0 + pd.to_timedelta(t["t_s"], unit="s")
    g.write_text("time,gvo\n" + "".join(f"{a:%Y-%m-%d %H:%M:%S.%f},{0.6 + b:.9f}\n"
                                        for a, b in zip(times, t["y_open"])))
    mine = run_json(capsys, ["gvo", str(g), "--data", two_hours, "--plant", constants,
                             "--gvo-unit", "pu"])
    paper = run_json(capsys, ["gvo", str(g), "--data", two_hours, "--gvo-unit", "pu"])
    assert mine["plant"]["source"] == constants
    assert mine["compare"]["rms_difference_pu"] < 0.5 * paper["compare"]["rms_difference_pu"]


def test_plant_object_in_tune(capsys, tmp_path):
    f = tmp_path / "slow_servo.toml"
    f.write_text("[actuator]\nty_s = 0.4\n[grid]\nm_s = 10.0\n")
    r = run_json(capsys, ["tune", "--days", "0.1", "--max-freq-std", "default", "--params",
                          "kp,ki", "--iterations", "3", "--dt", "0.05", "--proxy-days", "all",
                          "--plant", str(f)])
    assert r["plant"]["actuator"]["ty_s"] == 0.4 and r["plant"]["grid"]["m_s"] == 10.0


@pytest.mark.slow
def test_plant_object_in_pareto_and_report(capsys, tmp_path):
    f = tmp_path / "slow_servo.toml"
    f.write_text("[actuator]\nty_s = 0.4\n")
    js = tmp_path / "f.json"
    assert main(["pareto", "--days", "0.1", "--dt", "0.05", "--params", "kp,ki", "--points", "2",
                 "--iterations", "2", "--proxy-days", "all", "--json", str(js), "--plant",
                 str(f), "--no-progress"]) == 0
    assert json.loads(js.read_text())["plant"]["actuator"]["ty_s"] == 0.4
    capsys.readouterr()
    r = run_json(capsys, ["report", "--days", "0.05", "--quick", "--out", str(tmp_path / "r"),
                          "--plant", str(f)])
    assert r["plant"]["actuator"]["ty_s"] == 0.4
