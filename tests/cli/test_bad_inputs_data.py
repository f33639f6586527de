"""Bad frequency and GVO inputs on the command line: each is refused with exit status 2 and a
one-line message that names the problem and the fix, and no file is changed; the awkward
but valid ones (a constant record, unambiguous day-first dates) are read right."""

import hashlib
import json
import os

import numpy as np
import pandas as pd
import pytest

from govjax.cli import main
from govjax.cli.options import GVO_FLAGS, cli_words

N = 120


def _times(n=N, fmt="%Y-%m-%d %H:%M:%S", start="2015-01-01"):
    return pd.date_range(start, periods=n, freq="1s").strftime(fmt)


def _values(n=N):
    return np.round(50 + 0.02 * np.sin(np.arange(n) / 10), 4)


def write(tmp_path, name, header, times, values, fmt="{:.6g}"):
    p = tmp_path / name
    p.write_text(header + "\n" + "".join(f"{t},{fmt.format(v)}\n" for t, v in zip(times, values)))
    return p


def snapshot(folder):
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(
        folder.rglob("*")) if p.is_file()}


def refused(capsys, tmp_path, argv, *words):
    """Run; exit status 2, one line naming every word (the problem and the fix), no file
    changed, no traceback. Returns the message."""
    before = snapshot(tmp_path)
    rc = main(argv + ["--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)
    assert snapshot(tmp_path) == before
    return err


def inspect_json(capsys, argv):
    assert main(["data", "inspect"] + argv + ["--json", "--no-progress"]) == 0
    return json.loads(capsys.readouterr().out)


# ----------------------------------------------------------------------------- units
@pytest.mark.parametrize("unit, words", [
    ("mhz-deviation", ["'frequency'", "--unit mhz-deviation", "absolute frequency in Hz",
                       "pass --unit hz"]),
    ("hz-deviation", ["'frequency'", "--unit hz-deviation", "absolute frequency in Hz",
                      "pass --unit hz"]),
])
def test_hz_values_given_as_a_deviation_are_refused(capsys, tmp_path, unit, words):
    p = write(tmp_path, "hz.csv", "time,frequency", _times(), _values())
    refused(capsys, tmp_path, ["data", "inspect", str(p), "--unit", unit], *words)


def test_khz_column_is_refused_naming_the_likely_unit(capsys, tmp_path):
    p = write(tmp_path, "khz.csv", "time,f_khz", _times(), _values() / 1000, "{:.8f}")
    refused(capsys, tmp_path, ["data", "inspect", str(p)], "'f_khz'", "kHz",
            "multiply by 1000")


def test_mhz_deviation_given_as_hz_deviation_is_refused(capsys, tmp_path):
    p = write(tmp_path, "d.csv", "time,df", _times(), (_values() - 50) * 1000, "{:.2f}")
    refused(capsys, tmp_path, ["data", "inspect", str(p), "--unit", "hz-deviation"], "'df'",
            "mHz", "--unit mhz-deviation")


def test_all_zero_column_is_not_a_perfect_50_hz(capsys, tmp_path):
    p = write(tmp_path, "z.csv", "time,frequency", _times(), np.zeros(N))
    refused(capsys, tmp_path, ["data", "inspect", str(p)], "'frequency'", "every value is 0",
            "--unit hz-deviation")
    refused(capsys, tmp_path, ["simulate", "--data", str(p)], "'frequency'", "every value is 0")
    # the unit saying deviation: a constant record at 50 Hz (valid)
    s = inspect_json(capsys, [str(p), "--unit", "hz-deviation"])
    assert s["std_hz"] == 0 and s["mean_offset_hz"] == 0 and s["dominant_period_s"] is None


# ----------------------------------------------------------------------------- constant records
@pytest.mark.parametrize("vals, extra", [(np.full(10, 50.0), []),
                                         (np.zeros(10), ["--unit", "hz-deviation"])])
def test_constant_record_is_reported(capsys, tmp_path, vals, extra):
    p = write(tmp_path, "c.csv", "time,frequency", _times(10), vals, "{:.3f}")
    assert main(["data", "inspect", str(p), "--no-progress"] + extra) == 0
    text = capsys.readouterr().out
    assert "std of the raw samples 0.0000 Hz" in text and "constant record" in text
    s = inspect_json(capsys, [str(p)] + extra)
    assert s["std_hz"] == 0.0 and s["std_hz_raw_samples"] == 0.0 and s["samples"] == 10
    assert s["dominant_period_s"] is None and s["effective_resolution_s"] is None


def test_inspect_names_its_std_after_its_reading(capsys, tmp_path):
    p = write(tmp_path, "hz.csv", "time,frequency", _times(), _values())
    s = inspect_json(capsys, [str(p)])
    assert s["std_hz_raw_samples"] == s["std_hz"] == pytest.approx(np.std(_values()), rel=1e-9)
    assert "not comparable with simulate" in s["std_hz_reading"]


# ----------------------------------------------------------------------------- layouts
def test_local_zone_on_a_utc_column_is_refused(capsys, tmp_path):
    p = write(tmp_path, "u.csv", "time_utc,frequency_hz", _times(), _values())
    refused(capsys, tmp_path, ["data", "inspect", str(p), "--tz", "Europe/Oslo"],
            "--tz Europe/Oslo", "'time_utc'", "UTC", "leave --tz out")


def test_fingrid_layout_on_another_file_is_refused(capsys, tmp_path):
    p = write(tmp_path, "s.csv", "time_utc,frequency_hz", _times(), _values())
    refused(capsys, tmp_path, ["simulate", "--data", str(p), "--format", "fingrid"],
            "--format fingrid", "'time_utc,frequency_hz'", "Time,Value", "leave --format out")


# ----------------------------------------------------------------------------- dates
def test_ambiguous_day_month_is_refused(capsys, tmp_path):
    p = write(tmp_path, "d.csv", "time,frequency", _times(fmt="%d/%m/%Y %H:%M:%S",
                                                          start="2015-01-02"), _values())
    refused(capsys, tmp_path, ["data", "inspect", str(p)], "line 2", "'02/01/2015 00:00:00'",
            "day first or month first", "--dayfirst", "--date-format")


@pytest.mark.parametrize("argv, day", [(["--dayfirst"], "2015-01-02"),
                                       (["--date-format", "%m/%d/%Y %H:%M:%S"], "2015-02-01")])
def test_day_month_order_as_said(capsys, tmp_path, argv, day):
    p = write(tmp_path, "d.csv", "time,frequency", _times(fmt="%d/%m/%Y %H:%M:%S",
                                                          start="2015-01-02"), _values())
    s = inspect_json(capsys, [str(p)] + argv)
    assert s["start"] == f"{day} 00:00:00+00:00"
    assert s["date_format"]["how"].startswith("day first" if "--dayfirst" in argv else "given")


def test_unambiguous_day_first_is_read_and_reported(capsys, tmp_path):
    p = write(tmp_path, "d.csv", "time,frequency", _times(fmt="%d.%m.%Y %H:%M:%S",
                                                          start="2015-01-13"), _values())
    s = inspect_json(capsys, [str(p)])
    assert s["start"] == "2015-01-13 00:00:00+00:00"
    assert s["date_format"]["format"] == "%d.%m.%Y %H:%M:%S"
    assert "day above 12" in s["date_format"]["how"]


def test_mixed_time_formats_name_the_first_offending_line(capsys, tmp_path):
    t = list(_times()[:50]) + list(_times(fmt="%d/%m/%Y %H:%M:%S", start="2015-01-01 00:00:50")
                                   [:N - 50])
    p = write(tmp_path, "m.csv", "time,frequency", t, _values())
    refused(capsys, tmp_path, ["data", "inspect", str(p)], "mixes time formats", "line 52",
            "'01/01/2015 00:00:50'", "one format")


# ----------------------------------------------------------------------------- gvo
def test_frequency_file_given_as_gvo_is_refused(capsys, tmp_path):
    p = write(tmp_path, "f.csv", "time,frequency", _times(), _values())
    err = refused(capsys, tmp_path, ["gvo", str(p)], "'frequency'", "looks like a frequency "
                  "record", "--gvo-column")
    assert "--column" not in err.replace("--gvo-column", "")


def test_opening_near_50_percent_says_what_was_read(capsys, tmp_path):
    p = write(tmp_path, "g.csv", "time,value", _times(), _values())
    assert main(["gvo", str(p), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "column 'value' read as the opening in percent" in out
    assert "warning:" in out and "grid frequency in Hz" in out


def test_gvo_messages_name_gvo_flags(capsys, tmp_path):
    p = tmp_path / "g.csv"
    p.write_text("time,opening\n" + "".join(f"{t},0.5\n" for t in _times(5)[::-1]))
    err = refused(capsys, tmp_path, ["gvo", str(p)], "timestamps go backwards")
    assert "--order" not in err                      # gvo's --order is the frequency's


# ----------------------------------------------------------------------------- messages
@pytest.mark.parametrize("body, argv, words", [
    ("time,frequency\n", [], ["no data rows"]),
    ("time,f\n2015-01-01 00:00:00,abc\n2015-01-01 00:00:01,abc\n", [], ["'abc'", "--column"]),
    ("t|x\n", [], ["no data rows"]),
    ("x,y\na,1\nb,2\n", [], ["no time column", "--time-column"]),
    ("time,frequency\n2015-01-01 00:00:00,\n2015-01-01 00:00:01,\n", [],
     ["has no values", "--column"]),
])
def test_message_templates_are_whole(capsys, tmp_path, body, argv, words):
    p = tmp_path / "x.csv"
    p.write_text(body)
    err = refused(capsys, tmp_path, ["data", "inspect", str(p)] + argv, *words)
    for broken in ("time_--", "--column  ", "--unit ,", "=,", "load_frequency", "(--column)  "):
        assert broken not in err, err


def test_missing_and_unreadable_paths_in_plain_words(capsys, tmp_path, monkeypatch):
    refused(capsys, tmp_path, ["data", "inspect", str(tmp_path / "nope.csv")],
            "nope.csv does not exist", "check the path")
    refused(capsys, tmp_path, ["gvo", str(tmp_path / "nope.csv")], "does not exist")
    p = write(tmp_path, "hz.csv", "time,frequency", _times(), _values())
    import govjax.data.sources as sources

    def denied(path, mode="r"):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(sources, "open", denied, raising=False)
    err = refused(capsys, tmp_path, ["data", "inspect", str(p)], "hz.csv cannot be read",
                  "permission denied", "check them")
    assert "Errno" not in err


def test_start_after_end_is_said_so(capsys, tmp_path):
    p = write(tmp_path, "hz.csv", "time,frequency", _times(), _values())
    refused(capsys, tmp_path, ["data", "inspect", str(p), "--start", "100", "--end", "50"],
            "--start 100 is not before --end 50", "earlier than the end")
    refused(capsys, tmp_path, ["simulate", "--days", "0.01", "--start", "100", "--end", "50"],
            "--start 100 is not before --end 50")


def test_cli_words_say_only_the_commands_flags():
    m = ("sort the rows by time (order='sort', --order sort) or fix the times; pass "
         "column= one of those, time_column= (timestamps), start=/end=, unit='hz' or "
         "unit='mhz-deviation'")
    assert cli_words(m) == ("sort the rows by time (--order sort) or fix the times; pass "
                            "--column one of those, --time-column (timestamps), --start/--end, "
                            "--unit hz or --unit mhz-deviation")
    assert cli_words(m, GVO_FLAGS) == ("sort the rows by time or fix the times; pass "
                                       "--gvo-column one of those, --gvo-time-column "
                                       "(timestamps), --gvo-start/--gvo-end, --gvo-unit hz or "
                                       "--gvo-unit mhz-deviation")


# ----------------------------------------------------------------------------- further kinds
def test_year_long_gap_splits_without_the_memory_of_the_gap(capsys, tmp_path):
    t = list(_times()) + ["2025-01-01 00:00:00"]
    p = write(tmp_path, "y.csv", "time,frequency", t, list(_values()) + [50.0])
    s = inspect_json(capsys, [str(p)])
    gap = (pd.Timestamp("2025-01-01") - pd.Timestamp("2015-01-01 00:02:00")).total_seconds()
    assert s["gaps"] == [dict(start="2015-01-01 00:02:00+00:00", length_s=gap, action="split")]
    assert s["end"] == "2025-01-01 00:00:01+00:00" and s["segments"] == 2
    refused(capsys, tmp_path, ["data", "inspect", str(p), "--allow-long-gaps"],
            "interpolated over more samples than it holds", "without --allow-long-gaps")


@pytest.mark.parametrize("scale, word", [(1000, "milliseconds"), (10 ** 9, "nanoseconds")])
def test_epoch_subseconds(capsys, tmp_path, scale, word):
    t0 = 1420070400                                   # 2015-01-01 00:00:00 UTC
    p = write(tmp_path, "e.csv", "time,frequency", [(t0 + i) * scale for i in range(N)],
              _values())
    s = inspect_json(capsys, [str(p)])
    assert s["start"] == "2015-01-01 00:00:00+00:00" and s["sampling_s"] == 1.0
    assert word in s["time_zone"]


def test_space_separated_columns_are_refused(capsys, tmp_path):
    p = tmp_path / "s.txt"
    p.write_text("time frequency\n" + "".join(f"{t} {v}\n" for t, v in zip(
        _times(fmt="%Y-%m-%dT%H:%M:%S"), _values())))
    refused(capsys, tmp_path, ["data", "inspect", str(p)], "no column separator", "commas")


def test_pipe_separated_file_is_read(capsys, tmp_path):
    p = tmp_path / "p.csv"
    p.write_text("time|frequency\n" + "".join(f"{t}|{v}\n" for t, v in zip(_times(), _values())))
    s = inspect_json(capsys, [str(p)])
    assert s["samples"] == N and s["std_hz"] == pytest.approx(np.std(_values()), rel=1e-9)


def test_negative_frequency_column_is_refused(capsys, tmp_path):
    p = write(tmp_path, "n.csv", "time,frequency", _times(), -_values())
    refused(capsys, tmp_path, ["data", "inspect", str(p)], "negative frequency", "sign")


def test_files_are_left_as_they_were_after_a_good_read(capsys, tmp_path):
    p = write(tmp_path, "hz.csv", "time,frequency", _times(), _values())
    before = snapshot(tmp_path)
    inspect_json(capsys, [str(p)])
    assert snapshot(tmp_path) == before and os.listdir(tmp_path) == ["hz.csv"]
