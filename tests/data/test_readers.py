"""Readers on small files written here in each published layout: Fingrid (daily CSVs in Finnish
local time, summer time included; folder, zip, 7z, list), DTU, Statnett, generic CSV/Parquet
(long and wide, units), cleaning (order, duplicates, spikes, gaps and segments), resampling,
and property-based tests that feed random valid and broken files."""

import gzip
import json
import math
import zipfile

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from govjax.data import parse
from govjax.data.inspect import summary
from govjax.data import DataError, FrequencyRecord
from govjax.data.readers import read_frequency
from govjax.data.segments import SegmentedRecord

HEL = "Europe/Helsinki"


def utc_times(start, n, step_s):
    return pd.date_range(pd.Timestamp(start, tz="UTC"), periods=n,
                         freq=pd.Timedelta(seconds=step_s))


def local_text(t_utc):
    """Fingrid's times: Finnish local time, no offset, tenths of a second."""
    return t_utc.tz_convert(HEL).tz_localize(None).strftime("%Y-%m-%d %H:%M:%S.%f").str[:-5]


def signal(t_utc, amp=0.05, period=60.0):
    s = (t_utc - pd.Timestamp("2015-01-01", tz="UTC")).total_seconds().to_numpy()
    return np.round(50 + amp * np.sin(2 * np.pi * s / period), 4)


def write_fingrid(path, t_utc, values=None):
    values = signal(t_utc) if values is None else values
    txt = "Time,Value\n" + "".join(f"{a},{b}\n" for a, b in zip(local_text(t_utc), values))
    path.write_text(txt)
    return path


# ============================================================================ Fingrid
def test_fingrid_daily_file_local_time_to_utc(tmp_path):
    t = utc_times("2015-06-01 21:00", 3000, 0.1)        # summer: +03:00
    p = write_fingrid(tmp_path / "2015-06-02.csv", t)
    rec = read_frequency(p, resample=None)
    assert isinstance(rec, FrequencyRecord)
    assert rec.start == t[0] and rec.interval_s == pytest.approx(0.1) and rec.n == 3000
    np.testing.assert_allclose(rec.hz, signal(t))
    r = rec.report
    assert r["format"]["layout"] == "fingrid" and r["format"]["how"] == "detected"
    assert "Europe/Helsinki" in r["time_zone"]
    assert r["unit"]["unit"] == "hz"


def test_fingrid_end_of_summer_time_repeated_hour(tmp_path):
    """2015-10-25: 04:00 summer time becomes 03:00 standard time; the file repeats 03:00-04:00
    local. Read back, the UTC axis is continuous and equals the one written."""
    t = utc_times("2015-10-25 00:30", 36000, 0.1)       # 03:30 EEST .. 03:30 EET
    lt = local_text(t)
    assert (pd.to_datetime(lt).to_series().diff().dt.total_seconds() < 0).sum() == 1
    rec = read_frequency(write_fingrid(tmp_path / "2015-10-25.csv", t), resample=None)
    assert isinstance(rec, FrequencyRecord) and rec.n == t.size and rec.start == t[0]
    np.testing.assert_allclose(rec.hz, signal(t))
    rh = rec.report["repeated_hours"]
    assert len(rh) == 1 and "first pass summer time" in rh[0]["rule"]
    assert rec.report["backwards"]["count"] == 0 and rec.report["gaps"]["count"] == 0


def test_fingrid_start_of_summer_time_skipped_hour(tmp_path):
    t = utc_times("2015-03-29 00:30", 36000, 0.1)       # 02:30 EET .. 05:30 EEST
    rec = read_frequency(write_fingrid(tmp_path / "d.csv", t), resample=None)
    assert rec.n == t.size and rec.start == t[0] and rec.report["gaps"]["count"] == 0


def test_fingrid_repeated_hour_present_once(tmp_path):
    """Only the first pass of the repeated hour is in the file: it continues the times before
    it (summer time), and the missing hour is a gap that splits the record."""
    a = utc_times("2015-10-24 23:30", 54000, 0.1)       # 02:30 .. 03:59:59.9 EEST
    b = utc_times("2015-10-25 02:00", 6000, 0.1)        # 04:00 EET ..
    t = a.append(b)
    rec = read_frequency(write_fingrid(tmp_path / "d.csv", t), resample=None)
    assert isinstance(rec, SegmentedRecord) and len(rec.segments) == 2
    assert rec.segments[0].start == a[0] and rec.segments[1].start == b[0]
    assert "summer" in rec.report["repeated_hours"][0]["rule"]
    g = rec.report["gaps"]["listed"]
    assert g == [dict(start=str(a[-1] + pd.Timedelta(seconds=0.1)), length_s=pytest.approx(3600.0),
                      action="split")]


def test_fingrid_nonexistent_local_time_is_refused(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("Time,Value\n2015-03-29 02:59:59.9,50.0\n2015-03-29 03:00:00.0,50.0\n"
                 "2015-03-29 03:00:00.1,50.0\n")
    with pytest.raises(DataError, match=r"line 3.*does not exist in Europe/Helsinki.*--tz UTC"):
        read_frequency(p, format="fingrid", resample=None)


def _month_files(tmp_path, days=3, per_day=600):
    """Daily Fingrid files (short days: ``per_day`` samples at 0.1 s from local midnight)."""
    files = []
    for d in range(days):
        day = pd.Timestamp(f"2015-12-{d + 1:02d}", tz=HEL).tz_convert("UTC")
        t = utc_times(day.tz_localize(None), per_day, 0.1)
        files.append(write_fingrid(tmp_path / f"2015-12-{d + 1:02d}.csv", t))
    return files


def test_fingrid_folder_zip_list_and_order(tmp_path):
    files = _month_files(tmp_path)
    by_folder = read_frequency(tmp_path, resample=None)
    assert isinstance(by_folder, SegmentedRecord) and len(by_folder.segments) == 3
    assert by_folder.report["file_count"] == 3
    z = tmp_path.parent / "2015-12.zip"
    with zipfile.ZipFile(z, "w") as zf:
        for f in files:
            zf.write(f, f"2015-12/{f.name}")
    by_zip = read_frequency(z, resample=None)
    rev = read_frequency(list(reversed(files)), resample=None)
    assert "files_reordered" in rev.report
    for r in (by_zip, rev):
        assert [s.start for s in r.segments] == [s.start for s in by_folder.segments]
        for a, b in zip(r.segments, by_folder.segments):
            np.testing.assert_array_equal(a.hz, b.hz)
    assert by_folder.segments[0].start == pd.Timestamp("2015-11-30 22:00", tz="UTC")


def test_fingrid_7z(tmp_path):
    py7zr = pytest.importorskip("py7zr", reason="py7zr (optional extra govjax[7z]) not installed")
    (tmp_path / "d").mkdir()
    files = _month_files(tmp_path / "d", days=2)
    a = tmp_path / "2015-12.7z"
    with py7zr.SevenZipFile(a, "w") as z:
        for f in files:
            z.write(f, f.name)
    rec = read_frequency(a, resample=None)
    ref = read_frequency(tmp_path / "d", resample=None)
    assert [s.start for s in rec.segments] == [s.start for s in ref.segments]
    assert rec.report["archives"][0]["members"] == 2


def test_7z_without_py7zr_says_how_to_install(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "py7zr":
            raise ImportError("no py7zr")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    (tmp_path / "x.7z").write_bytes(b"7z\xbc\xaf\x27\x1c")
    with pytest.raises(DataError, match=r"pip install 'govjax\[7z\]'"):
        read_frequency(tmp_path / "x.7z")


def test_fingrid_resampled_to_one_second_without_shift_or_alias(tmp_path):
    t = utc_times("2015-06-01 00:00:00.3", 36000, 0.1)           # starts off the second
    s = (t - t[0]).total_seconds().to_numpy()
    slow = 0.04 * np.sin(2 * np.pi * s / 60.0)
    fast = 0.01 * np.sin(2 * np.pi * 3.3 * s)                    # would alias to 0.3 Hz
    p = write_fingrid(tmp_path / "d.csv", t, np.round(50 + slow + fast, 6))
    rec = read_frequency(p)                                      # resample='auto'
    assert rec.interval_s == 1.0 and rec.report["resampled"]["to_s"] == 1.0
    assert rec.start == pd.Timestamp("2015-06-01 00:00:01", tz="UTC")   # on a whole second
    ts = (rec.start - t[0]).total_seconds() + rec.time_s()
    want = 50 + 0.04 * np.sin(2 * np.pi * ts / 60.0)
    inner = slice(20, -20)                                       # away from the ends
    assert np.max(np.abs(rec.hz[inner] - want[inner])) < 3e-4    # 3.3 Hz removed, no shift
    assert rec.report["sampling_s"] == pytest.approx(0.1)


# ============================================================================ DTU, Statnett
def test_dtu_2018_one_second_iso_utc(tmp_path):
    t = utc_times("2018-03-01", 500, 1.0)
    p = tmp_path / "dtu_2018_03.csv"
    p.write_text("Timestamp,Frequency\n" + "".join(
        f"{a:%Y-%m-%dT%H:%M:%SZ},{b}\n" for a, b in zip(t, signal(t))))
    rec = read_frequency(p, format="dtu")
    assert rec.start == t[0] and rec.interval_s == 1.0 and rec.n == 500
    np.testing.assert_allclose(rec.hz, signal(t))
    assert rec.report["format"]["layout"] == "dtu" and "UTC" in rec.report["time_zone"]


def test_dtu_2019_half_second_epoch(tmp_path):
    t = utc_times("2019-05-01", 600, 0.5)
    ep = (t - pd.Timestamp("1970-01-01", tz="UTC")).total_seconds().to_numpy()
    p = tmp_path / "dtu_2019.csv"
    p.write_text("time,frequency\n" + "".join(f"{a:.1f},{b}\n" for a, b in zip(ep, signal(t))))
    rec = read_frequency(p, format="dtu", resample=None)
    assert rec.start == t[0] and rec.interval_s == 0.5
    one = read_frequency(p, format="dtu")                        # resampled to 1 s
    assert one.interval_s == 1.0 and one.start == t[0]
    assert "Unix" in rec.report["time_format"]


def test_statnett_layout_with_empty_cells(tmp_path):
    t = utc_times("2015-01-01", 100, 1.0)
    v = [str(x) for x in signal(t)]
    for i in range(40, 45):
        v[i] = ""
    p = tmp_path / "s.csv.gz"
    with gzip.open(p, "wt") as fh:
        fh.write("time_utc,frequency_hz\n" + "".join(
            f"{a:%Y-%m-%d %H:%M:%S},{b}\n" for a, b in zip(t, v)))
    rec = read_frequency(p)
    assert rec.report["format"]["layout"] == "statnett"
    assert rec.report["gaps"]["listed"] == [dict(start=str(t[40]), length_s=5.0,
                                                 action="interpolated")]
    np.testing.assert_allclose(rec.hz[40:45], np.interp(np.arange(40, 45), [39, 45],
                                                        signal(t)[[39, 45]]))


# ============================================================================ generic
@pytest.mark.parametrize("unit, scale, offset", [("hz", 1, 50.0), ("hz-deviation", 1, 0.0),
                                                 ("mhz-deviation", 1000, 0.0)])
def test_generic_long_units_detected_and_reported(tmp_path, unit, scale, offset):
    t = utc_times("2020-01-01", 300, 1.0)
    dev = signal(t) - 50
    p = tmp_path / "x.csv"
    p.write_text("t,v\n" + "".join(f"{a:%Y-%m-%d %H:%M:%S},{offset + scale * b:.6f}\n"
                                   for a, b in zip(t, dev)))
    for u in ("auto", unit):
        rec = read_frequency(p, unit=u)
        assert rec.report["unit"]["unit"] == unit
        assert rec.report["unit"]["how"] == ("detected" if u == "auto" else "given")
        np.testing.assert_allclose(rec.hz, 50 + dev, atol=1e-6)


def test_generic_wide_choose_column(tmp_path):
    t = utc_times("2020-01-01", 200, 1.0)
    p = tmp_path / "wide.csv"
    a, b = signal(t), signal(t, amp=0.03)
    p.write_text("time;site_a;site_b\n" + "".join(
        f"{x:%Y-%m-%d %H:%M:%S};{y};{z}\n" for x, y, z in zip(t, a, b)))
    with pytest.raises(DataError, match="column="):
        read_frequency(p)
    np.testing.assert_allclose(read_frequency(p, column="site_b").hz, b)
    with pytest.raises(DataError, match="no frequency column 'site_c'"):
        read_frequency(p, column="site_c")


@pytest.mark.parametrize("wide", [False, True])
def test_parquet_long_and_wide(tmp_path, wide):
    pytest.importorskip("pyarrow", reason="pyarrow (optional extra govjax[parquet]) not installed")
    t = utc_times("2020-02-01", 400, 0.5)
    df = pd.DataFrame({"time": t, "frequency": signal(t)})
    if wide:
        df = pd.DataFrame({"time": t.tz_localize(None), "fi": signal(t), "se": signal(t, 0.02)})
    p = tmp_path / "f.parquet"
    df.to_parquet(p)
    rec = read_frequency(p, column="se" if wide else None, resample=None)
    assert rec.start == t[0] and rec.interval_s == 0.5 and rec.n == 400
    np.testing.assert_allclose(rec.hz, signal(t, 0.02) if wide else signal(t))


def test_parquet_without_pyarrow_says_how_to_install(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__
    monkeypatch.setattr(builtins, "__import__", lambda n, *a, **k: (_ for _ in ()).throw(
        ImportError(n)) if n == "pyarrow" else real(n, *a, **k))
    (tmp_path / "f.parquet").write_bytes(b"PAR1")
    with pytest.raises(DataError, match=r"pip install 'govjax\[parquet\]'"):
        read_frequency(tmp_path / "f.parquet")


def test_time_of_day_only_is_one_day(tmp_path):
    p = tmp_path / "tod.csv"
    p.write_text("time,freq\n" + "".join(f"{h:02d}:{m:02d}:{s:02d},{50 + 0.001 * (s % 7)}\n"
                                         for h in (10,) for m in range(3) for s in range(60)))
    rec = read_frequency(p)
    assert rec.start is None and rec.n == 180 and rec.report["no_date"]
    assert "one day" in rec.report["time_format"]
    assert "one day" in summary(rec)["no_date"]
    q = tmp_path / "wrap.csv"
    q.write_text("time,freq\n23:59:58,50\n23:59:59,50\n00:00:00,50\n")
    with pytest.raises(DataError, match="wrap past midnight"):
        read_frequency(q)


# ============================================================================ cleaning
def _csv(tmp_path, times, values, name="c.csv"):
    p = tmp_path / name
    p.write_text("time_utc,frequency_hz\n" + "".join(f"{a},{b}\n" for a, b in zip(times, values)))
    return p


def _ts(n, step=1.0):
    return list(utc_times("2015-01-01", n, step).strftime("%Y-%m-%d %H:%M:%S.%f").str[:-3])


def test_duplicates_identical_dropped_differing_refused_or_resolved(tmp_path):
    ts, v = _ts(10), [50.0 + 0.01 * i for i in range(10)]
    rec = read_frequency(_csv(tmp_path, ts[:4] + [ts[3]] + ts[4:], v[:4] + [v[3]] + v[4:]))
    assert rec.report["duplicates"]["identical_dropped"] == 1 and rec.n == 10
    p = _csv(tmp_path, ts[:4] + [ts[3]] + ts[4:], v[:4] + [v[3] + 0.02] + v[4:], "d.csv")
    with pytest.raises(DataError, match=r"line 6.*duplicated with a different value.*"
                                        r"duplicates='first'"):
        read_frequency(p)
    for rule, want in (("first", v[3]), ("last", v[3] + 0.02), ("mean", v[3] + 0.01)):
        r = read_frequency(p, duplicates=rule)
        assert r.hz[3] == pytest.approx(want) and r.report["duplicates"]["rule"] == rule
        assert r.report["duplicates"]["differing"] == 1


def test_backwards_refused_or_sorted(tmp_path):
    ts, v = _ts(10), [50.0 + 0.01 * i for i in range(10)]
    ts[5], ts[6], v[5], v[6] = ts[6], ts[5], v[6], v[5]
    p = _csv(tmp_path, ts, v)
    with pytest.raises(DataError, match=r"line 8.*jumps back by 1 s.*order='sort'"):
        read_frequency(p)
    rec = read_frequency(p, order="sort")
    np.testing.assert_allclose(rec.hz, sorted(v))
    assert rec.report["backwards"]["count"] == 1


def test_spikes_taken_out_and_listed(tmp_path):
    ts, v = _ts(50), [50.0 + 0.001 * i for i in range(50)]
    v[20] = 0.0
    rec = read_frequency(_csv(tmp_path, ts, v))
    sp = rec.report["spikes"]
    assert sp["count"] == 1 and sp["listed"][0]["where"].endswith("line 22")
    assert rec.hz[20] == pytest.approx(50.02)             # interpolated
    assert rec.report["gaps"]["count"] == 1
    v2 = [0.05 * math.sin(i) for i in range(50)]          # deviations read as Hz
    with pytest.raises(DataError, match="outside the plausible band.*unit"):
        read_frequency(_csv(tmp_path, ts, v2, "w.csv"), unit="hz")


def test_long_gap_splits_interpolates_or_refuses(tmp_path):
    t = utc_times("2015-01-01", 2000, 1.0)
    keep = np.r_[0:500, 1500:2000]
    p = _csv(tmp_path, t[keep].strftime("%Y-%m-%d %H:%M:%S"), signal(t)[keep])
    rec = read_frequency(p, max_gap_s=300)
    assert isinstance(rec, SegmentedRecord) and [s.n for s in rec.segments] == [500, 500]
    assert rec.segments[1].start == t[1500] and rec.n == 1000
    assert rec.report["gaps"]["listed"][0] == dict(start=str(t[500]), length_s=1000.0,
                                                   action="split")
    with pytest.raises(DataError, match="segments"):
        rec.df
    with pytest.raises(DataError, match="max_gap_s=1000"):
        read_frequency(p, long_gaps="refuse")
    r2 = read_frequency(p, long_gaps="interpolate")
    assert isinstance(r2, FrequencyRecord) and r2.n == 2000 and "warnings" in r2.report
    assert isinstance(read_frequency(p, max_gap_s=1000), FrequencyRecord)
    assert rec.slice(1500, 1600).n == 100 and rec.slice(0, 100).start == t[0]


def test_inspect_summary_keys(tmp_path):
    t = utc_times("2015-01-01", 3600, 1.0)
    hz = 50 + 0.12 * np.sin(2 * np.pi * np.arange(3600) / 67)
    keep = np.r_[0:1000, 1100:3600]
    p = _csv(tmp_path, t[keep].strftime("%Y-%m-%d %H:%M:%S"), np.round(hz[keep], 5))
    s = summary(read_frequency(p, max_gap_s=300))
    for k in ("span_s", "sampling_s", "effective_resolution_s", "gaps", "mean_offset_hz",
              "std_hz", "minutes_outside_49_9_50_1", "dominant_period_s", "unit"):
        assert k in s, k
    assert s["span_s"] == 3600 and s["sampling_s"] == 1 and s["unit"] == "hz"
    assert s["gaps"] == [dict(start=str(t[1000]), length_s=100.0, action="interpolated")]
    assert s["dominant_period_s"] == pytest.approx(3600 / 54)      # the bin nearest 67 s
    frac = np.mean(np.abs(read_frequency(p).hz - 50) > 0.1)
    assert s["minutes_outside_49_9_50_1"] == pytest.approx(frac * 60, rel=1e-9)
    assert s["mean_offset_hz"] == pytest.approx(50 - read_frequency(p).hz.mean())
    held = np.repeat(np.round(hz[::10], 4), 10)
    s2 = summary(read_frequency(_csv(tmp_path, t.strftime("%Y-%m-%d %H:%M:%S"), held,
                                             "h.csv")))
    assert s2["effective_resolution_s"] == 10.0
    json.dumps(s, allow_nan=False)


def test_truncated_and_corrupt_files(tmp_path):
    body = "time_utc,frequency_hz\n" + "".join(f"{a},50.0\n" for a in _ts(2000))
    p = tmp_path / "t.csv.gz"
    p.write_bytes(gzip.compress(body.encode())[:-200])
    with pytest.raises(DataError, match="truncated or corrupt"):
        read_frequency(p)
    z = tmp_path / "z.zip"
    z.write_bytes(b"PK\x03\x04not a zip")
    with pytest.raises(DataError, match="not a readable zip"):
        read_frequency(z)
    q = tmp_path / "cols.csv"
    q.write_text("time_utc,frequency_hz\n2015-01-01 00:00:00,50\n2015-01-01 00:00:01,50,7,8\n")
    with pytest.raises(DataError, match="line 3"):
        read_frequency(q)


def test_fast_and_slow_paths_agree(tmp_path, monkeypatch):
    t = utc_times("2015-02-01", 5000, 0.1)
    p = write_fingrid(tmp_path / "f.csv", t)
    fast = read_frequency(p, resample=None)
    monkeypatch.setattr(parse, "_fast_layout", lambda *a: None)
    slow = read_frequency(p, resample=None)
    assert fast.start == slow.start
    np.testing.assert_array_equal(fast.hz, slow.hz)


# ============================================================================ properties
FMTS = ("fingrid", "statnett", "csv-mhz", "dtu-epoch")


def _write_any(tmp_path, fmt, t, hz, name):
    p = tmp_path / name
    if fmt == "fingrid":
        return write_fingrid(p, t, hz)
    if fmt == "statnett":
        rows = [f"{a},{b}" for a, b in zip(t.strftime("%Y-%m-%d %H:%M:%S.%f").str[:-3], hz)]
        p.write_text("time_utc,frequency_hz\n" + "\n".join(rows) + "\n")
    elif fmt == "csv-mhz":
        rows = [f"{a};{(b - 50) * 1000:.3f}" for a, b in zip(t.strftime("%Y-%m-%dT%H:%M:%S.%f"
                                                                        "+00:00"), hz)]
        p.write_text("timestamp;df_mhz\n" + "\n".join(rows) + "\n")
    else:
        ep = (t - pd.Timestamp("1970-01-01", tz="UTC")) // pd.Timedelta(milliseconds=1)
        rows = [f"{a / 1000:.3f},{b}" for a, b in zip(ep, hz)]
        p.write_text("time,frequency\n" + "\n".join(rows) + "\n")
    return p


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fmt=st.sampled_from(FMTS), n=st.integers(4, 200), step=st.sampled_from([0.1, 0.5, 1.0]),
       start_s=st.integers(0, 365 * 86400), seed=st.integers(0, 10 ** 6),
       drop=st.lists(st.integers(1, 198), max_size=5))
def test_valid_files_read_back_exactly(tmp_path, fmt, n, step, start_s, seed, drop):
    """Random valid files: the values come back at their times, no NaN, no shifted axis."""
    rng = np.random.default_rng(seed)
    t = utc_times(pd.Timestamp("2015-01-01") + pd.Timedelta(seconds=start_s), n, step)
    hz = np.round(50 + rng.normal(0, 0.05, n), 3)
    keep = np.ones(n, bool)
    keep[[d for d in drop if d < n - 1]] = False           # short gaps (never the ends)
    p = _write_any(tmp_path, fmt, t[keep], hz[keep], f"v_{fmt}.csv")
    rec = read_frequency(p, format="fingrid" if fmt == "fingrid" else "auto", resample=None,
                         max_gap_s=10.0, unit="mhz-deviation" if fmt == "csv-mhz" else "auto")
    assert isinstance(rec, FrequencyRecord)
    assert np.all(np.isfinite(rec.hz))
    kept = np.flatnonzero(keep)
    if np.diff(kept).min() > 1:     # no two neighbours kept: the step cannot be known
        assert rec.interval_s == pytest.approx(np.diff(kept).min() * step)
        return
    assert rec.start == t[0] and rec.interval_s == pytest.approx(step) and rec.n == n
    np.testing.assert_allclose(rec.hz[keep], hz[keep], atol=1e-9)


BREAKS = ("text_value", "bad_time", "swap", "dup_diff", "extra_fields", "empty_time")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(brk=st.sampled_from(BREAKS), n=st.integers(6, 120), where=st.integers(1, 10 ** 6),
       gz=st.booleans())
def test_broken_files_name_the_line_and_the_fix(tmp_path, brk, n, where, gz):
    t = utc_times("2015-01-01", n, 1.0).strftime("%Y-%m-%d %H:%M:%S")
    rows = [f"{a},{50 + 0.001 * (i % 17):.3f}" for i, a in enumerate(t)]
    i = 1 + where % (n - 2)                         # a data row, not the first nor the last
    line = i + 2                                    # header is line 1
    if brk == "text_value":
        rows[i] = f"{t[i]},fifty"
    elif brk == "bad_time":
        rows[i] = f"2015-13-45 99:00:00,50.0"
    elif brk == "swap":
        rows[i], rows[i + 1] = rows[i + 1], rows[i]
        line = i + 3
    elif brk == "dup_diff":
        rows.insert(i + 1, f"{t[i]},49.5")
        line = i + 3
    elif brk == "extra_fields":
        rows[i] = rows[i] + ",1,2"
    elif brk == "empty_time":
        rows[i] = ",50.0"
    text = "time_utc,frequency_hz\n" + "\n".join(rows) + "\n"
    p = tmp_path / ("b.csv.gz" if gz else "b.csv")
    p.write_bytes(gzip.compress(text.encode()) if gz else text.encode())
    with pytest.raises(DataError) as e:
        read_frequency(p)
    msg = str(e.value)
    assert f"line {line}" in msg, msg
    assert ":" in msg and any(w in msg for w in ("fix", "sort", "keep", "delete", "pass",
                                                 "give")), msg


def test_non_uniform_sampling_is_refused_with_the_line(tmp_path):
    t = np.concatenate([np.arange(10.0), 10.5 + np.arange(10.0)])
    ts = (pd.Timestamp("2015-01-01", tz="UTC") + pd.to_timedelta(t, unit="s")).strftime(
        "%Y-%m-%d %H:%M:%S.%f")
    with pytest.raises(DataError, match=r"line 12: the sampling is not a uniform grid: the "
                                        r"time step is 1.5 s.*resample"):
        read_frequency(_csv(tmp_path, ts, [50.0] * 20))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(autumn=st.booleans(), offset_s=st.integers(-3 * 3600, 3600), step=st.sampled_from(
    [0.1, 0.5, 1.0]), n=st.integers(10, 3000), year=st.integers(2015, 2024))
def test_fingrid_around_summer_time_changes_reads_back_the_utc_axis(tmp_path, autumn,
                                                                    offset_s, step, n, year):
    """Files around either change of the clock (last Sunday of March / October, 01:00 UTC)
    come back on the UTC axis they were written from: no shift, no gap, no NaN."""
    month = 10 if autumn else 3
    last = max(d for d in pd.date_range(f"{year}-{month:02d}-01", periods=31, freq="D")
               if d.month == month and d.day_of_week == 6)
    t = utc_times(last + pd.Timedelta(hours=1, seconds=offset_s), n, step)
    hz = np.round(50 + 0.05 * np.sin(np.arange(n) / 7.0), 4)
    p = write_fingrid(tmp_path / "f.csv", t, hz)
    switch = last.tz_localize("UTC") + pd.Timedelta(hours=1)
    if autumn and ((t[0] >= switch - pd.Timedelta(hours=1) and t[-1] < switch)
                   or (t[0] >= switch and t[-1] < switch + pd.Timedelta(hours=1))):
        # all times in one pass of the repeated hour: it cannot be told, and is refused
        with pytest.raises(DataError, match="repeated when summer time ends.*Etc/GMT"):
            read_frequency(p, format="fingrid", resample=None)
        return
    rec = read_frequency(p, format="fingrid", resample=None)
    assert isinstance(rec, FrequencyRecord) and rec.start == t[0] and rec.n == n
    assert rec.interval_s == pytest.approx(step)
    np.testing.assert_array_equal(rec.hz, hz)
