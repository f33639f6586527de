"""A further set of bad inputs (a fresh sweep over every command): each ends in a clear one-line
error (exit 2, or 3 for unstable settings) naming the problem and the fix, writes nothing, or
gives the right result checked by hand. Tiny records (minutes), so the module is cheap."""

import json
import os

import numpy as np
import pytest

from govjax.cli.app import main


def _csv(path, times, values, header="time,frequency_hz"):
    with open(path, "w") as fh:
        fh.write(header + "\n")
        for t, v in zip(times, values):
            fh.write(f"{t},{v}\n")
    return str(path)


def _iso(n):
    return [f"2015-01-05T00:{i // 60:02d}:{i % 60:02d}Z" for i in range(n)]


def _hz(n, seed=1):
    rng = np.random.default_rng(seed)
    return 50 + 0.05 * np.sin(2 * np.pi * np.arange(n) / 120) + 0.01 * rng.standard_normal(n)


@pytest.fixture
def ok_csv(tmp_path):
    return _csv(tmp_path / "ok.csv", _iso(180), _hz(180))


def _snapshot(folder):
    return {p: os.path.getmtime(os.path.join(folder, p)) for p in sorted(os.listdir(folder))}


def _run(argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err.strip()


def _one_line(err):
    assert "Traceback" not in err and "internal error" not in err
    assert len(err.splitlines()) == 1, err
    return err


def test_negative_min_segment_is_refused(ok_csv, tmp_path, capsys):
    before = _snapshot(tmp_path)
    code, out, err = _run(["simulate", "--data", ok_csv, "--dt", "0.05", "--min-segment", "-5"],
                          capsys)
    assert code == 2 and out == ""
    assert "--min-segment -5" in _one_line(err) and "0 s or more" in err
    assert _snapshot(tmp_path) == before


def test_nan_min_segment_is_refused(ok_csv, capsys):
    code, _, err = _run(["simulate", "--data", ok_csv, "--min-segment", "nan"], capsys)
    assert code == 2 and "--min-segment nan" in _one_line(err)


def test_record_shorter_than_min_segment_is_refused(tmp_path, capsys):
    # two samples one second apart: 1 s of data, which no segment of a split record may be
    path = _csv(tmp_path / "two.csv", _iso(2), [50.01, 49.99])
    code, out, err = _run(["simulate", "--data", path, "--dt", "0.05", "--json"], capsys)
    assert code == 2 and out == ""
    assert "spans only 1 s (2 samples)" in _one_line(err) and "--min-segment 60" in err
    assert "longer record" in err


def test_dt_far_too_fine_is_refused_not_aborted(ok_csv, capsys):
    # dt 1e-9 s used to abort the process in XLA (a delay buffer of 1e8 entries)
    code, out, err = _run(["simulate", "--data", ok_csv, "--dt", "1e-9"], capsys)
    assert code == 2 and out == ""
    assert "dt = 1e-09 s" in _one_line(err) and "use dt >= 0.0001 s" in err


def test_tune_zero_iterations_is_refused(ok_csv, capsys):
    with pytest.raises(SystemExit) as e:
        main(["tune", "--data", ok_csv, "--max-freq-std", "default", "--iterations", "0"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert e.value.code == 2 and "--iterations" in err and "at least 1" in err


def test_tune_zero_proxy_dt_is_refused(ok_csv, capsys):
    # it used to fall back to --dt without a word
    code, out, err = _run(["tune", "--data", ok_csv, "--dt", "0.05", "--max-freq-std", "default",
                           "--proxy-dt", "0", "--json"], capsys)
    assert code == 2 and out == ""
    assert "--proxy-dt 0 must be > 0 s" in _one_line(err)


def test_millisecond_times_are_not_read_as_seconds(tmp_path, capsys):
    path = _csv(tmp_path / "ms.csv", np.arange(180) * 1000.0, _hz(180))
    code, out, err = _run(["simulate", "--data", path, "--json"], capsys)
    assert code == 2 and out == ""
    assert "1000 apart" in _one_line(err) and "milliseconds, divide them by 1000" in err
    code, _, err = _run(["data", "inspect", path], capsys)
    assert code == 2 and "milliseconds" in err


def _low_inertia_plant(tmp_path):
    # a slow servo, a long delay and a small inertia: Table 3's second row (kp 2, ki 0.833)
    # has a growing mode on it, the in-service Table 1 settings do not
    p = tmp_path / "slow.toml"
    p.write_text("[actuator]\nty_s = 1.5\ndelay_s = 0.4\n[grid]\nm_s = 2.0\n")
    return str(p)


def test_reproduce_marks_and_warns_of_rows_unstable_on_the_plant(ok_csv, tmp_path, capsys):
    plant = _low_inertia_plant(tmp_path)
    code, out, err = _run(["reproduce", "--table", "3", "--data", ok_csv, "--plant", plant,
                           "--dt", "0.05", "--json"], capsys)
    res = json.loads(out)
    assert code == 0
    # rows 2-6 have a growing mode on this plant (the linearised loop), row 1 does not
    assert [r["stable"] for r in res["rows"]] == [True] + [False] * 5
    assert [u["row"] for u in res["unstable_rows"]][0] == "2: Kp 2.0, Ki 0.833"
    warn = err.splitlines()
    assert len(warn) == 5 and all("warning" in w and "check the plant's constants" in w
                                  for w in warn)


def test_report_checks_the_tables_not_only_the_settings_in_service(ok_csv, tmp_path, capsys):
    plant = _low_inertia_plant(tmp_path)
    out_dir = tmp_path / "rep"
    code, _, err = _run(["report", "--data", ok_csv, "--plant", plant, "--no-tune",
                         "--out", str(out_dir)], capsys)
    assert code == 3 and "Table 3's row" in _one_line(err) and "plant's constants" in err
    assert not out_dir.exists() or os.listdir(out_dir) == []


def test_inspect_span_and_duration(tmp_path, capsys):
    # 180 samples one second apart: span 180 s (to the end of the last), duration 179 s
    path = _csv(tmp_path / "secs.csv", np.arange(180) * 1.0, _hz(180))
    code, out, _ = _run(["data", "inspect", path, "--json"], capsys)
    s = json.loads(out)
    assert code == 0 and s["span_s"] == 180.0 and s["duration_s"] == 179.0
    assert [g["duration_s"] for g in s["report"]["segments"]] == [179.0]
    code, out, _ = _run(["data", "inspect", path], capsys)
    assert "from 0 s to 180 s:" in out and "duration 179 s" in out


def test_inspect_segments_agree_with_simulate(tmp_path, capsys):
    # 300 s, a 200 s hole, 300 s: two segments of 299 s each, split (max gap 60 s)
    t = np.concatenate([np.arange(300), 500 + np.arange(300)]) * 1.0
    path = _csv(tmp_path / "gap.csv", t, _hz(600))
    code, out, _ = _run(["data", "inspect", path, "--max-gap", "60", "--json"], capsys)
    s = json.loads(out)
    assert code == 0 and s["duration_s"] == 598.0
    assert [g["duration_s"] for g in s["report"]["segments"]] == [299.0, 299.0]


def test_tune_estimates_its_cost_and_refuses_hours(ok_csv, capsys):
    # 1e9 iterations on 179 s at dt 0.05 s (3580 steps; the proxy is the whole record at the
    # same step): 2 members (the start and the box's centre) x (1 + 4 tangents) x (1e9 first
    # round + half of a 5e8 second round) = 1.25e10 full simulations, x 3580 steps at 1e7
    # steps/s: about 1243 h
    code, out, err = _run(["tune", "--data", ok_csv, "--dt", "0.05", "--max-freq-std", "default",
                           "--iterations", "1000000000"], capsys)
    assert code == 2 and out == ""
    assert "about 1.24e+03 h" in _one_line(err) and "fewer --iterations" in err


def test_synthetic_days_zero_names_only_days(capsys):
    code, _, err = _run(["simulate", "--days", "0"], capsys)
    assert code == 2 and "--days 0" in _one_line(err) and "interval_s" not in err.split(" (")[0]


def test_gvo_file_given_as_frequency_is_refused(tmp_path, capsys):
    # an opening of 0.5 pu used to be read as a +0.5 Hz deviation (10 min outside the band)
    path = _csv(tmp_path / "gvo.csv", _iso(180), 0.5 + 0.01 * np.sin(np.arange(180) / 30),
                header="time,gvo")
    before = _snapshot(tmp_path)
    code, out, err = _run(["data", "inspect", path], capsys)
    assert code == 2 and out == ""
    assert "'gvo' is named as a guide-vane opening" in _one_line(err) and "--column" in err
    code, _, err = _run(["simulate", "--data", path, "--dt", "0.05"], capsys)
    assert code == 2 and "govjax gvo" in err
    assert _snapshot(tmp_path) == before


def test_report_refuses_a_file_that_holds_no_front(ok_csv, tmp_path, capsys):
    bad = tmp_path / "notfront.json"
    bad.write_text('{"a": 1}')
    code, _, err = _run(["report", "--data", ok_csv, "--pareto", str(bad), "--no-tune",
                         "--out", str(tmp_path / "rep")], capsys)
    assert code == 2 and "holds no front" in _one_line(err) and "govjax pareto --json" in err
    assert not (tmp_path / "rep" / "report.html").exists()


@pytest.mark.parametrize("flag,value,words", [
    ("--settle", "-1", "--settle -1 must be >= 0 s"),
    ("--starts", "0", "--starts 0 must be at least 1"),
    ("--iterations", "0", "--iterations 0 must be at least 1"),
    ("--plot-window", "0", "--plot-window '0': give START,LENGTH"),
])
def test_calibrate_checks_its_options_before_reading(ok_csv, tmp_path, capsys, flag, value,
                                                     words):
    gvo = _csv(tmp_path / "gvo.csv", _iso(180), np.full(180, 0.5), header="time,gvo")
    code, _, err = _run(["calibrate", gvo, "--data", ok_csv, flag, value], capsys)
    assert code == 2 and words in _one_line(err)


def test_calibrate_names_the_gvo_flags(ok_csv, tmp_path, capsys):
    # a GVO in percent given as pu: the fix must name --gvo-unit, not the frequency's --unit
    gvo = _csv(tmp_path / "gvo.csv", _iso(180), np.full(180, 50.0), header="time,gvo")
    code, _, err = _run(["calibrate", gvo, "--data", ok_csv, "--gvo-unit", "pu"], capsys)
    assert code == 2 and "--gvo-unit percent" in _one_line(err)
    assert "--unit pu" not in err.replace("--gvo-unit", "") and "stroke=" not in err


def _fcr_log(path, f, p):
    t = np.arange(f.size) * 0.1
    with open(path, "w") as fh:
        fh.write("time_s,frequency_hz,power_pu\n")
        for row in zip(t, f, p):
            fh.write("%g,%.6f,%.6f\n" % row)
    return str(path)


def test_fcr_sine_log_of_noise_is_refused(tmp_path, capsys):
    # noise crosses 50 Hz every few tenths of a second: it used to be "evaluated" as a 0.4 s sine
    rng = np.random.default_rng(3)
    path = _fcr_log(tmp_path / "noise.csv", 50 + 0.1 * rng.standard_normal(3000),
                    0.01 * rng.standard_normal(3000))
    code, out, err = _run(["fcr", "evaluate", path, "--test", "sine", "--json"], capsys)
    assert code == 2 and out == ""
    assert "no sine test in the frequency" in _one_line(err) and "--test" in err


def test_fcr_ideal_sine_log_passes(tmp_path, capsys):
    # a 60 s sine of 0.1 Hz and a unit answering in phase with the full capacity
    # (0.1 Hz / 50 / bp 0.04 = 0.05 pu): |F| = 1, phase 0 by hand
    t = np.arange(3000) * 0.1
    f = 50 + 0.1 * np.sin(2 * np.pi * t / 60)
    path = _fcr_log(tmp_path / "ideal.csv", f, -0.05 * (f - 50) / 0.1)
    code, out, _ = _run(["fcr", "evaluate", path, "--test", "sine", "--json"], capsys)
    res = json.loads(out)
    assert code == 0
    flat = json.dumps(res)
    assert '"gain": 1.0' in flat or abs(_first(res, "gain") - 1.0) < 0.01


def _first(obj, key):
    if isinstance(obj, dict):
        if key in obj and isinstance(obj[key], (int, float)):
            return obj[key]
        obj = list(obj.values())
    if isinstance(obj, list):
        for v in obj:
            got = _first(v, key)
            if got is not None:
                return got
    return None


@pytest.mark.parametrize("argv,words", [
    (["fcr", "--test", "sine"], "--test sine names the test of measured logs"),
    (["fcr", "evaluate", "LOG", "--test", "sine", "--write-logs", "W"],
     "--write-logs simulates the tests, evaluate reads measured logs"),
    (["fcr", "evaluate", "LOG", "--test", "sine", "--paper-tables"],
     "--paper-tables simulates the tests"),
])
def test_fcr_options_that_contradict_are_refused(tmp_path, capsys, argv, words):
    t = np.arange(3000) * 0.1
    log = _fcr_log(tmp_path / "log.csv", 50 + 0.1 * np.sin(2 * np.pi * t / 60), np.zeros(3000))
    argv = [log if a == "LOG" else str(tmp_path / "w") if a == "W" else a for a in argv]
    code, out, err = _run(argv, capsys)
    assert code == 2 and out == "" and words in _one_line(err)
    assert sorted(os.listdir(tmp_path)) == ["log.csv"]


def test_zero_output_step_says_it_must_be_positive(ok_csv, capsys):
    assert main(["simulate", "--data", str(ok_csv), "--output-step", "0", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "output step 0.0 s must be > 0" in err and "e.g. 0.2 s" in err
