"""Bad or awkward inputs to the command line and the library: each gets a clear one-line error
naming the problem and the fix (or the right result), nothing is silently wrong, and no file
is changed."""

import json
import math
import os

import numpy as np
import pandas as pd
import pytest

import govjax
from govjax.cli import main
from govjax.cli import options as cli_options


def _csv(path, seconds, *, staircase=False, gap=None, seed=3):
    """A 1 s frequency file of ``seconds`` samples: a 60 s sine plus noise, or values held 10 s
    (``staircase``); ``gap``: (first, last) sample indices left out."""
    rng = np.random.default_rng(seed)
    k = np.arange(seconds)
    f = 50 + 0.03 * np.sin(2 * np.pi * k / 60) + 0.005 * rng.standard_normal(seconds)
    if staircase:
        f = f[(k // 10) * 10]
    keep = np.ones(seconds, bool)
    if gap:
        keep[gap[0]:gap[1]] = False
    t = pd.date_range("2015-01-01", periods=seconds, freq="1s", tz="UTC")
    pd.DataFrame({"time_utc": t[keep].strftime("%Y-%m-%dT%H:%M:%SZ"),
                  "frequency_hz": f[keep].round(4)}).to_csv(path, index=False)
    return str(path)


@pytest.fixture(scope="module")
def ten_min(tmp_path_factory):
    return _csv(tmp_path_factory.mktemp("bad") / "ten_min.csv", 600)


def _snapshot(folder):
    return {p: (os.path.getmtime(p), open(p, "rb").read()) for p in
            (os.path.join(d, f) for d, _, fs in os.walk(folder) for f in fs)}


def run(capsys, argv, folder=None):
    """(exit status, stdout, stderr) of the CLI; asserts no file under ``folder`` changed
    when the command failed."""
    before = _snapshot(folder) if folder else None
    rc = main(argv + ["--no-progress"])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    if rc != 0 and folder:
        assert _snapshot(folder) == before, "a failed command changed a file"
    return rc, out, err


def assert_one_line(err, *words):
    assert err.strip().count("\n") == 0, err
    for w in words:
        assert w in err, (w, err)


# ---------------------------------------------------------------- unstable settings
def _continuous_poles(kp, ki, bp=0.04, ty=0.25, td=0.097, tw=1.5, k=0.4, m=13.0, d=0.5):
    """Closed-loop poles of the linear model written out by hand (docs/model.md: eps = e - bp y,
    PI, servo lag, delay as a 6th-order Pade, plant K (1 - Tw s)/(1 + 0.5 Tw s), grid
    1/(M s + D), e = -df): the loop gain is D L PI (bp + P G)."""
    import control

    s = control.tf("s")
    num, den = control.pade(td, 6)
    loop = (control.tf(num, den) / (ty * s + 1) * (kp + ki / s)
            * (bp + k * (1 - tw * s) / (1 + 0.5 * tw * s) / (m * s + d)))
    return control.poles(control.feedback(1, loop))


@pytest.mark.parametrize("kp,ki", [(0.0, 5.0), (3.0, 5.0)])
def test_unstable_settings_exit_3_with_the_growing_mode(capsys, ten_min, kp, ki):
    assert max(_continuous_poles(kp, ki).real) > 0          # unstable by hand
    assert max(_continuous_poles(1.0, 5 / 12).real) < 0     # the default is not
    rc, out, err = run(capsys, ["simulate", "--data", ten_min, "--kp", str(kp), "--ki", str(ki),
                                "--json"])
    assert rc == 3
    res = json.loads(out)
    assert res["stable"] is False and res["slowest_mode"]["growth_rate_per_s"] > 0
    assert_one_line(err, "unstable", "growing at", "choose settings whose loop settles")


# ---------------------------------------------------------------- the reading of the input
def test_allow_long_gaps_does_not_change_the_reading(tmp_path):
    """A staircase record (values held 10 s) with a long gap: auto reads it between change
    points whether the gap splits the record or --allow-long-gaps bridges it with a ramp."""
    path = _csv(tmp_path / "gap.csv", 4000, staircase=True, gap=(1000, 3400))
    from govjax.cli.app import build_parser

    used = {}
    for extra in ([], ["--allow-long-gaps"]):
        args = build_parser().parse_args(["simulate", "--data", path, "--max-gap", "60"] + extra)
        used[bool(extra)] = cli_options.study_from(args).summary()
    assert used[False]["input_interp_used"].startswith("change-point")
    assert used[True]["input_interp_used"].startswith("change-point")
    assert "left out" in used[True]["input_interp_used"]
    assert used[True]["long_gaps_interpolated"][0]["length_s"] == 2400


# ---------------------------------------------------------------- smooth mode
@pytest.mark.parametrize("t", ["0", "-1e-6", "nan"])
def test_smooth_temperature_must_be_positive(capsys, ten_min, tmp_path, t):
    rc, _, err = run(capsys, ["simulate", "--data", ten_min, "--mode", "smooth",
                              f"--temperature={t}"], tmp_path)
    assert rc == 2
    assert_one_line(err, "--temperature", "positive", "1e-6")
    with pytest.raises(ValueError, match="temperature"):
        govjax.simulate(np.zeros(10), mode="smooth", temperature=float(t))


# ---------------------------------------------------------------- output paths
WRITERS = [  # (argv, the file it would write)
    (["plant", "show", "--out", "{d}/plant.toml"], "plant.toml"),
    (["trace", "--data", "{missing}", "--out", "{d}/hour.png"], "hour.png"),
    (["spectrum", "--data", "{missing}", "--out", "{d}/s.png"], "s.png"),
    (["fcr", "--plot", "{d}/fcr.png"], "fcr.png"),
    (["reproduce", "--table", "3", "--data", "{missing}", "--out", "{d}"], "table3.md"),
    (["report", "--data", "{missing}", "--out", "{d}"], "report.html"),
    (["pareto", "--data", "{missing}", "--json", "{d}/front.json"], "front.json"),
    (["gvo", "{missing}", "--plot", "{d}/sweep.png"], "sweep.png"),
    (["calibrate", "{missing}", "--data", "{missing}", "--out", "{d}/unit.toml"], "unit.toml"),
]


@pytest.mark.parametrize("argv,name", WRITERS, ids=[w[0][0] for w in WRITERS])
def test_earlier_results_are_not_overwritten(capsys, tmp_path, argv, name):
    """Refused before anything is read or computed (the data path does not even exist)."""
    (tmp_path / name).write_text("an earlier result")
    argv = [a.format(d=tmp_path, missing=tmp_path / "no_such.csv") for a in argv]
    rc, _, err = run(capsys, argv, tmp_path)
    assert rc == 2
    folder = name in ("table3.md", "report.html")     # --out DIR: the folder holds it
    assert_one_line(err, name, "holds" if folder else "exists already", "--force")
    assert (tmp_path / name).read_text() == "an earlier result"


def test_force_overwrites(capsys, tmp_path):
    (tmp_path / "plant.toml").write_text("old")
    rc, _, _ = run(capsys, ["plant", "show", "--out", str(tmp_path / "plant.toml"), "--force"])
    assert rc == 0 and "[actuator]" in (tmp_path / "plant.toml").read_text()


def test_output_folder_that_does_not_exist(capsys, tmp_path):
    rc, _, err = run(capsys, ["plant", "show", "--out", str(tmp_path / "no" / "p.toml")],
                     tmp_path)
    assert rc == 2
    assert_one_line(err, "does not exist", "mkdir -p")


def test_plot_given_a_folder_or_no_image_name(capsys, tmp_path):
    """fcr --plot DIR used to write DIR.png and say "wrote DIR"."""
    (tmp_path / "plots").mkdir()
    rc, _, err = run(capsys, ["fcr", "--plot", str(tmp_path / "plots")], tmp_path)
    assert rc == 2
    assert_one_line(err, "is a folder", "plots/out.png")
    rc, _, err = run(capsys, ["fcr", "--plot", str(tmp_path / "fcrplot")], tmp_path)
    assert rc == 2
    assert_one_line(err, "image file name", ".png")
    assert not (tmp_path / "fcrplot.png").exists()


def test_report_refuses_a_front_of_another_period(capsys, tmp_path, ten_min):
    front = tmp_path / "front.json"
    front.write_text(json.dumps({"points": [], "data": {
        "source": "other.csv", "start": "2014-06-01 00:00:00+00:00", "duration_s": 86399.0}}))
    rc, _, err = run(capsys, ["report", "--data", ten_min, "--pareto", str(front), "--out",
                              str(tmp_path / "rep")], tmp_path)
    assert rc == 2
    assert_one_line(err, "2014-06-01", "2015-01-01", "same --data")
    assert not (tmp_path / "rep").exists()


# ---------------------------------------------------------------- library inputs
def test_library_inputs_give_clear_errors():
    df = 0.0003 * np.sin(np.arange(100) / 10)
    with pytest.raises(TypeError, match="GovernorParams"):
        govjax.simulate(df, "kp=2")
    with pytest.raises(TypeError, match="params"):
        govjax.simulate(df, params=None)            # the settings are ``settings``
    with pytest.raises(ValueError, match="1-D"):
        govjax.simulate(np.zeros((10, 2)))
    with pytest.raises(TypeError, match="numbers"):
        govjax.simulate(np.array(["0.1", "0.2"]))
    with pytest.raises(TypeError, match="1-D array"):
        govjax.simulate("0.1,0.2")
    with pytest.raises(TypeError, match="kp must be a real number"):
        govjax.simulate(df, govjax.GovernorParams(kp="2"))


# ---------------------------------------------------------------- unexpected errors
def test_unexpected_error_is_one_line_and_debug_shows_it(capsys, monkeypatch):
    from govjax.cli import plant as plant_cmd

    def boom(args):
        raise RuntimeError("something broke")

    monkeypatch.setattr(plant_cmd, "run", boom)
    rc, _, err = run(capsys, ["plant", "show"])
    assert rc == 1
    assert_one_line(err, "internal error", "something broke", "--debug")
    with pytest.raises(RuntimeError):
        main(["plant", "show", "--debug"])


def test_keyboard_interrupt_is_status_130(capsys, monkeypatch):
    from govjax.cli import plant as plant_cmd

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(plant_cmd, "run", interrupted)
    rc, _, err = run(capsys, ["plant", "show"])
    assert rc == 130
    assert_one_line(err, "interrupted")


# ---------------------------------------------------------------- cost
def test_pareto_refuses_an_unbounded_front(capsys, tmp_path, ten_min):
    for points, words in (("100000", ["at most 200", "--points 12"]),
                          ("150", ["would take about", " h ", "fewer --points"])):
        rc, _, err = run(capsys, ["pareto", "--data", ten_min, "--points", points,
                                  "--proxy-days", "all", "--iterations", "100000"], tmp_path)
        assert rc == 2
        assert_one_line(err, *words)


# ---------------------------------------------------------------- settings values
@pytest.mark.parametrize("flag,value,words", [
    ("--kp", "nan", ["kp = nan", "finite"]), ("--kp", "inf", ["kp = inf", "finite"]),
    ("--bp", "0", ["bp = 0", "> 0"]), ("--plant", "/no/such/unit.toml", ["no such file", "TOML"]),
])
def test_bad_settings_values(capsys, ten_min, flag, value, words):
    rc, _, err = run(capsys, ["simulate", "--data", ten_min, flag, value])
    assert rc == 2
    assert_one_line(err, *words)


# ---------------------------------------------------------------- messages and results
def test_trace_window_and_results_agree(capsys, ten_min):
    """A 600-sample record spans 599 s: trace's default window is the whole of it, an explicit
    600 s says exactly what fits; simulate's results state the mean, the integer movements
    and the same duration as the data summary."""
    rc, _, err = run(capsys, ["trace", "--data", ten_min, "--dt", "0.05", "--duration", "600"])
    assert rc == 2
    assert_one_line(err, "0 to 599 s", "--duration 599 or less")
    rc, out, _ = run(capsys, ["trace", "--data", ten_min, "--dt", "0.05", "--json"])
    assert rc == 0 and json.loads(out)["window"]["duration_s"] == 599
    rc, out, _ = run(capsys, ["simulate", "--data", ten_min, "--dt", "0.05", "--json"])
    r = json.loads(out)
    assert rc == 0 and r["stable"] is True
    assert r["freq_mean_hz"] == pytest.approx(50 - r["freq_mean_offset_hz"], abs=1e-12)
    assert isinstance(r["movements"], int) and r["movements"] > 0
    assert r["duration_s"] == r["data"]["duration_s"] == 599
    assert "as the simulation reads it" in r["measured_reading"]
    assert all(math.isfinite(r[k]) for k in ("distance_pu", "freq_std_hz"))


@pytest.mark.slow
def test_fcr_fails_unstable_settings(capsys):
    rc, out, _ = run(capsys, ["fcr", "--kp", "0", "--ki", "5", "--json"])
    assert rc == 0 and json.loads(out)["passed"] is False
