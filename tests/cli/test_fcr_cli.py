"""``govjax fcr`` on the command line: --write-logs, and ``fcr evaluate`` of those logs giving the
in-memory result of the simulated tests (to 1e-9); the logging rules; bad input."""

import json

import numpy as np
import pytest

from govjax.cli import main as cli_main
from govjax.analysis import fcr
from govjax.analysis.fcr import logs

SETTING = ["--kp", "3", "--ki", "0.8", "--dt", "0.02"]


def _run(capsys, argv):
    assert cli_main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("prod,test", [("fcr-n", "steps"), ("fcr-d-up", "ramps")])
def test_written_logs_evaluate_to_the_in_memory_result(tmp_path, capsys, prod, test):
    """The logs in MW (rated 120 MW) read back, normalised by bp and the rated power, the sine
    periods found from the frequency: every requirement's value within 1e-9 of the simulated one."""
    sim = _run(capsys, ["fcr", "--product", prod, *SETTING, "--rated-mw", "120",
                        "--write-logs", str(tmp_path)])
    files = sim["logs"]
    assert len([f for f in files if "sine_T" in f]) == len(fcr.product(prod).periods())
    mem = {(r["id"], r["name"]): r["value"] for r in sim["requirements"]
           if r["basis"] == "simulated"}
    sine = _run(capsys, ["fcr", "evaluate", *[f for f in files if "sine_T" in f], "--test",
                         "sine", "--product", prod, "--rated-mw", "120"])
    other = _run(capsys, ["fcr", "evaluate", *[f for f in files if "sine_T" not in f],
                          "--test", test, "--product", prod, "--rated-mw", "120"])
    got = sine["requirements"] + other["requirements"]
    assert {(r["id"], r["name"]) for r in got} == \
        {k for k in mem if "closed-loop poles" not in k[1]}
    for r in got:
        assert r["basis"] == "measured"
        assert abs(r["value"] - mem[(r["id"], r["name"])]) < 1e-9, r["name"]
    assert sine["logging"] == [] and other["logging"] == []
    assert [s["period_s"] for s in sine["sine_tests"]] == list(fcr.product(prod).periods())


def test_one_file_with_all_periods_and_logging_rules(tmp_path):
    """A log with three sine periods one after another (25, 60, 150 s, an ideal unit F = 1 at
    bp 0.05) sampled at 2 Hz with the frequency rounded to 10 mHz: the periods are found from the
    frequency, |F| = 1 and phase 0 (within the rounding), and both logging rules are broken."""
    dt, bp = 0.5, 0.05
    parts, t0 = [], 0.0
    for period, n in ((25.0, 12), (60.0, 6), (150.0, 4)):
        t = t0 + np.arange(int(round(n * period / dt))) * dt
        parts.append((t, 50.0 - 0.1 * np.sin(2 * np.pi * (t - t0) / period)))
        t0 = t[-1] + dt
    t = np.concatenate([p[0] for p in parts])
    f = np.round(np.concatenate([p[1] for p in parts]) / 0.01) * 0.01
    p_pu = 0.7 + (50.0 - f) / 50.0 / bp            # the droop, instantly, on 0.7 pu
    path = logs.write_log(str(tmp_path / "all.csv"), t, f, p_pu)
    res = logs.evaluate([path], "fcr-n", "sine", bp, t_fme=0.0)
    assert [s["period_s"] for s in res["sine_tests"]] == [25.0, 60.0, 150.0]
    for s in res["sine_tests"]:
        assert abs(s["gain"] - 1.0) < 1e-9 and abs(s["phase_deg"]) < 1e-6
    assert len(res["logging"]) == 2
    assert "2 Hz" in res["logging"][0] and ">= 5 Hz" in res["logging"][0]
    assert "10 mHz" in res["logging"][1]


def test_log_errors_are_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,f,p\n0,50,0\n1,50,0\n2,50,0\n")
    assert cli_main(["fcr", "evaluate", str(bad), "--test", "sine"]) == 2
    assert "time_s, frequency_hz and power_mw or power_pu" in capsys.readouterr().err
    mw = tmp_path / "mw.csv"
    mw.write_text("time_s,frequency_hz,power_mw\n0,50,0\n1,50,0\n2,50,0\n")
    assert cli_main(["fcr", "evaluate", str(mw), "--test", "sine"]) == 2
    assert "--rated-mw" in capsys.readouterr().err
    assert cli_main(["fcr", "evaluate", str(mw)]) == 2
    assert "--test" in capsys.readouterr().err
    assert cli_main(["fcr", "--t-fme", "-1"]) == 2


def test_t_fme_is_reported_and_changes_the_verdict(capsys):
    """Table 3 row 4 passes FCR-N Req. 8 (linear) without the measurement lag, not with 1 s."""
    row4 = ["fcr", "--kp", "5", "--ki", str(10 / 12), "--dt", "0.02"]
    with_fme = _run(capsys, row4)
    without = _run(capsys, row4 + ["--t-fme", "0"])
    assert with_fme["t_fme_s"] == 1.0 and without["t_fme_s"] == 0.0

    def req8(res):
        return [r for r in res["requirements"] if r["id"] == "Req. 8" and r["basis"] == "linear"
                and "min" in r["name"]][0]

    assert req8(without)["passed"] and not req8(with_fme)["passed"]
    cap = with_fme["capacity"]
    assert set(cap) >= {"k_ss", "k_dyn", "k", "capacity_pu"} and "capacity_mw" not in cap


def test_fcr_d_plot_mode_shifting_and_readings(tmp_path, capsys):
    """FCR-D: Req. 9 is evaluated (10-70 s, with --mode-shifting 10-300 s), the six-panel plot is
    written, the readings are reported, and the JSON names every requirement's source."""
    out = tmp_path / "d.png"
    res = _run(capsys, ["fcr", "--product", "fcr-d-up", *SETTING, "--plot", str(out),
                        "--ramp-times", "printed", "--req4-integrand", "positive",
                        "--rated-mw", "50"])
    assert res["periods_s"] == [10.0, 15.0, 25.0, 40.0, 50.0, 60.0, 70.0]
    assert res["readings"] == {"ramp_times": "printed", "req4_integrand": "positive"}
    ids = {(r["id"], r["basis"]) for r in res["requirements"]}
    assert {("Req. 9", "simulated"), ("Req. 9", "linear"), ("Req. 1b", "simulated"),
            ("Req. 4", "simulated"), ("Req. 10", "simulated")} <= ids
    assert all(r["source"] for r in res["requirements"])
    cap = res["capacity"]
    assert cap["capacity_mw"] == pytest.approx(cap["capacity_pu"] * 50)
    assert out.stat().st_size > 20_000
    ms = _run(capsys, ["fcr", "--product", "fcr-d-up", *SETTING, "--mode-shifting"])
    assert ms["periods_s"][-3:] == [90.0, 150.0, 300.0] and len(ms["sine_tests"]) == 10
