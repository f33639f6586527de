"""Tests of govjax.data: loading, units, errors, gaps, change points, spectra, synthetic month."""

import gzip
import json
import math
import time

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from govjax import Numerics, data
from govjax.data import DataError, FrequencyRecord, load_frequency

T0 = pd.Timestamp("2015-01-01 00:00:00", tz="UTC")


def times(n, step_s=1.0, t0="2015-01-01 00:00:00"):
    return pd.date_range(t0, periods=n, freq=pd.Timedelta(seconds=step_s)).strftime(
        "%Y-%m-%d %H:%M:%S.%f").str[:-3]


def write_csv(tmp_path, values, *, tcol="time_utc", fcol="frequency_hz", step_s=1.0, ts=None,
              name="f.csv", extra=None, sep=","):
    """A CSV with a time and a frequency column; None values are empty cells."""
    ts = list(times(len(values), step_s)) if ts is None else list(ts)
    cols = [tcol, fcol] + (list(extra) if extra else [])
    rows = [sep.join(cols)]
    for i, (t, v) in enumerate(zip(ts, values)):
        cells = [str(t), "" if v is None else str(v)]
        if extra:
            cells += [str(extra[c][i]) for c in extra]
        rows.append(sep.join(cells))
    p = tmp_path / name
    text = "\n".join(rows) + "\n"
    if name.endswith(".gz"):
        with gzip.open(p, "wt") as fh:
            fh.write(text)
    else:
        p.write_text(text)
    return p


def sine(n, amp=0.05, period=60.0, offset=50.0):
    return list(np.round(offset + amp * np.sin(2 * np.pi * np.arange(n) / period), 4))


# ----------------------------------------------------------------------------- basic loading
def test_load_shared_format(tmp_path):
    v = sine(120)
    rec = load_frequency(write_csv(tmp_path, v))
    assert rec.n == 120 and rec.interval_s == 1.0
    assert rec.start == T0
    np.testing.assert_allclose(rec.hz, v)
    np.testing.assert_allclose(rec.df, (np.array(v) - 50) / 50)
    assert rec.duration_s == 119.0 and rec.span_s == 120.0   # first to last; to the end
    assert rec.report["unit"]["unit"] == "hz" and rec.report["unit"]["how"] == "detected"
    assert rec.report["columns"]["time"] == "time_utc"
    assert rec.report["rows_read"] == 120 and rec.report["duplicates_dropped"] == 0
    json.dumps(rec.report, allow_nan=False)  # serialisable
    assert rec.hz.dtype == np.float64 and not rec.hz.flags.writeable


def test_gzip_semicolon_and_decimal_comma(tmp_path):
    v = sine(30)
    rec = load_frequency(write_csv(tmp_path, v, name="f.csv.gz"))
    np.testing.assert_allclose(rec.hz, v)
    p = tmp_path / "eu.csv"
    p.write_text("Time;Value\n" + "".join(f"{t};{str(x).replace('.', ',')}\n"
                                          for t, x in zip(times(30), v)))
    rec = load_frequency(p)
    np.testing.assert_allclose(rec.hz, v)
    assert rec.report["separator"] == ";" and rec.report["decimal_comma"]


def test_headerless_and_tz_aware(tmp_path):
    v = sine(20)
    p = tmp_path / "nohead.csv"
    p.write_text("".join(f"{t}+02:00,{x}\n" for t, x in zip(times(20), v)))
    rec = load_frequency(p)
    assert rec.report["header"].startswith("none")
    assert rec.start == T0 - pd.Timedelta(hours=2)
    np.testing.assert_allclose(rec.hz, v)


def test_tenth_second_grid(tmp_path):
    v = sine(50, period=6.0)
    rec = load_frequency(write_csv(tmp_path, v, step_s=0.1))
    assert rec.interval_s == pytest.approx(0.1) and rec.n == 50


# ----------------------------------------------------------------------------- units
@pytest.mark.parametrize("unit, scale, offset", [
    ("hz", 1.0, 50.0), ("hz-deviation", 1.0, 0.0), ("mhz-deviation", 1000.0, 0.0)])
def test_units_detected_and_given(tmp_path, unit, scale, offset):
    dev = 0.06 * np.sin(2 * np.pi * np.arange(200) / 60)      # Hz
    vals = list(np.round(offset + scale * dev, 6))
    p = write_csv(tmp_path, vals)
    for u in ("auto", unit):
        rec = load_frequency(p, unit=u)
        np.testing.assert_allclose(rec.hz, 50 + dev, atol=1e-6)
        assert rec.report["unit"]["unit"] == unit
    assert "why" in load_frequency(p).report["unit"]


def test_unit_ambiguous(tmp_path):
    p = write_csv(tmp_path, list(2.5 * np.sin(np.arange(100) / 5)))   # 2.5: Hz or mHz?
    with pytest.raises(DataError, match="unit="):
        load_frequency(p)
    assert load_frequency(p, unit="mhz-deviation").hz.max() < 50.003


def test_unit_neither(tmp_path):
    p = write_csv(tmp_path, sine(100, amp=0.02, offset=60.0))    # a 60 Hz grid
    with pytest.raises(DataError, match="60 Hz"):
        load_frequency(p)
    with pytest.raises(DataError, match="45..55"):
        load_frequency(p, unit="hz")


def test_unit_given_does_not_fit(tmp_path):
    p = write_csv(tmp_path, list(0.05 * np.sin(np.arange(100) / 5)))
    with pytest.raises(DataError, match="hz-deviation"):
        load_frequency(p, unit="hz")
    p = write_csv(tmp_path, sine(100), name="g.csv")
    with pytest.raises(DataError, match="implausible"):
        load_frequency(p, unit="hz-deviation")
    with pytest.raises(DataError, match="not known"):
        load_frequency(p, unit="kHz")


def test_hz_outlier_names_line(tmp_path):
    v = sine(40)
    v[9] = 0.0
    with pytest.raises(DataError, match=r"line 11: 0"):
        load_frequency(write_csv(tmp_path, v))


# ----------------------------------------------------------------------------- columns
def test_column_detection_and_choice(tmp_path):
    n = 50
    v, w = sine(n), sine(n, offset=49.9)
    p = write_csv(tmp_path, v, tcol="when", fcol="reading",
                  extra={"status": ["ok"] * n})
    rec = load_frequency(p)                 # time: first parseable; frequency: single numeric
    assert rec.report["columns"] == dict(time="when", frequency="reading",
                                         time_column="first column that parses as timestamps",
                                         frequency_column="the single numeric column")
    p = write_csv(tmp_path, v, fcol="a", extra={"b": w}, name="two.csv")
    with pytest.raises(DataError, match="column="):
        load_frequency(p)
    np.testing.assert_allclose(load_frequency(p, column="b").hz, w)
    p = write_csv(tmp_path, v, fcol="f_site1", extra={"Frequency": w}, name="named.csv")
    np.testing.assert_allclose(load_frequency(p).hz, w)


def test_missing_columns(tmp_path):
    p = write_csv(tmp_path, sine(10))
    with pytest.raises(DataError, match=r"no frequency column 'freq'.*'frequency_hz'"):
        load_frequency(p, column="freq")
    with pytest.raises(DataError, match=r"no time column 'ts'"):
        load_frequency(p, time_column="ts")
    q = tmp_path / "notime.csv"
    q.write_text("a,b\n1.0,50.0\n2.0x,50.1\n")
    with pytest.raises(DataError, match="time_column="):
        load_frequency(q)


def test_numeric_seconds_time(tmp_path):
    v = sine(30)
    rec = load_frequency(write_csv(tmp_path, v, tcol="t", ts=np.arange(30) * 0.5))
    assert rec.start is None and rec.interval_s == 0.5
    assert rec.slice(5.0, 10.0).n == 10


# ----------------------------------------------------------------------------- errors
def test_text_in_frequency_column(tmp_path):
    v = sine(30)
    v[15] = "abc"                           # data row 15 -> line 17 (header is line 1)
    with pytest.raises(DataError, match=r"column 'frequency_hz' holds text at line 17 \('abc'\)"):
        load_frequency(write_csv(tmp_path, v))


def test_bad_timestamp(tmp_path):
    ts = list(times(10))
    ts[4] = "yesterday"
    with pytest.raises(DataError, match=r"line 6 \('yesterday'\)"):
        load_frequency(write_csv(tmp_path, sine(10), ts=ts))


def test_backwards_timestamps(tmp_path):
    ts = list(times(10))
    ts[5], ts[6] = ts[6], ts[5]
    with pytest.raises(DataError, match="backwards at line 8.*sort"):
        load_frequency(write_csv(tmp_path, sine(10), ts=ts))


def test_duplicates(tmp_path):
    ts = list(times(10))
    v = sine(10)
    ts2, v2 = ts[:4] + [ts[3]] + ts[4:], v[:4] + [v[3]] + v[4:]
    rec = load_frequency(write_csv(tmp_path, v2, ts=ts2))
    assert rec.report["duplicates_dropped"] == 1 and rec.n == 10
    np.testing.assert_allclose(rec.hz, v)
    v3 = v[:4] + [v[3] + 0.01] + v[4:]
    with pytest.raises(DataError, match="duplicated with different values at lines 5"):
        load_frequency(write_csv(tmp_path, v3, ts=ts2, name="d.csv"))


@pytest.mark.parametrize("text", ["", "\n\n", "time_utc,frequency_hz\n"])
def test_empty_files(tmp_path, text):
    p = tmp_path / "e.csv"
    p.write_text(text)
    with pytest.raises(DataError, match="empty|no data rows"):
        load_frequency(p)


def test_all_values_empty(tmp_path):
    with pytest.raises(DataError, match="no values"):
        load_frequency(write_csv(tmp_path, [None] * 5))


def test_non_uniform_sampling(tmp_path):
    t = np.concatenate([np.arange(10.0), 10.5 + np.arange(10.0)])
    ts = (T0 + pd.to_timedelta(t, unit="s")).strftime("%Y-%m-%d %H:%M:%S.%f")
    with pytest.raises(DataError, match="not a uniform grid: at line 12.*resample"):
        load_frequency(write_csv(tmp_path, sine(20), ts=ts))


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_frequency(tmp_path / "nope.csv")


# ----------------------------------------------------------------------------- gaps
def test_gaps_interpolated_and_reported(tmp_path):
    n = 100
    v = list(50.0 + 0.001 * np.arange(n))
    for i in range(20, 25):                 # 5 empty cells
        v[i] = None
    keep = [i for i in range(n) if not 60 <= i < 70]   # 10 missing timestamps
    ts = list(times(n))
    rec = load_frequency(write_csv(tmp_path, [v[i] for i in keep], ts=[ts[i] for i in keep]))
    assert rec.n == n
    np.testing.assert_allclose(rec.hz, 50.0 + 0.001 * np.arange(n), atol=1e-12)
    g = rec.report["gaps"]
    assert g["count"] == 2 and g["missing_samples"] == 15 and g["longest_s"] == 10.0
    assert g["listed"] == [dict(start="2015-01-01 00:00:20+00:00", length_s=5.0),
                           dict(start="2015-01-01 00:01:00+00:00", length_s=10.0)]
    assert "warnings" not in rec.report


def test_long_gap(tmp_path):
    n = 100
    v = sine(n)
    for i in range(30, 70):
        v[i] = None
    p = write_csv(tmp_path, v)
    with pytest.raises(DataError) as e:
        load_frequency(p, max_gap_s=30)
    msg = str(e.value)
    assert "gap of 40 s at 2015-01-01 00:00:30" in msg and "max_gap_s=40" in msg
    assert "allow_long_gaps=True" in msg
    assert load_frequency(p, max_gap_s=40).report["gaps"]["longest_s"] == 40
    rec = load_frequency(p, max_gap_s=30, allow_long_gaps=True)
    assert rec.n == n and np.all(np.isfinite(rec.hz))
    assert "40 s" in rec.report["warnings"][0]
    # a period without the gap needs neither
    assert load_frequency(p, max_gap_s=30, start=70).n == 30


def test_edge_empty_cells_dropped(tmp_path):
    v = [None, None] + sine(10) + [None]
    rec = load_frequency(write_csv(tmp_path, v))
    assert rec.n == 10 and rec.start == T0 + pd.Timedelta(seconds=2)
    assert rec.report["edge_rows_without_value_dropped"] == 3


def test_start_end_at_load(tmp_path):
    v = sine(100)
    p = write_csv(tmp_path, v)
    rec = load_frequency(p, start="2015-01-01 00:00:10", end=30)
    assert rec.n == 20 and rec.start == T0 + pd.Timedelta(seconds=10)
    np.testing.assert_allclose(rec.hz, v[10:30])
    with pytest.raises(DataError, match="no rows"):
        load_frequency(p, start=500)


# ----------------------------------------------------------------------------- record
def test_record_slice():
    rec = FrequencyRecord(50 + 0.01 * np.arange(100.0), 1.0, T0, "test", {})
    a = rec.slice("2015-01-01 00:00:10", "2015-01-01 00:00:20")
    b = rec.slice(10, 20)
    c = rec.slice(pd.Timestamp("2015-01-01 00:00:10", tz="UTC"), "20")
    for s in (a, b, c):
        assert s.n == 10 and s.start == T0 + pd.Timedelta(seconds=10)
        np.testing.assert_allclose(s.hz, rec.hz[10:20])
    assert rec.slice(9.5).start == T0 + pd.Timedelta(seconds=10)
    assert rec.slice(end=5).n == 5 and "slices" in rec.slice(end=5).report
    with pytest.raises(DataError, match="no samples"):
        rec.slice(50, 40)
    with pytest.raises(DataError, match="seconds"):
        FrequencyRecord(rec.hz, 1.0).slice("2015-01-01")


def test_record_validation():
    with pytest.raises(DataError, match="NaN"):
        FrequencyRecord(np.array([50.0, np.nan]), 1.0)
    with pytest.raises(DataError, match="interval_s"):
        FrequencyRecord(np.array([50.0, 50.0]), 0.0)


# ----------------------------------------------------------------------------- change points
def staircase(n_steps=20, hold=10, seed=0):
    rng = np.random.default_rng(seed)
    levels = 50 + np.round(rng.normal(0, 0.05, n_steps), 3)
    return np.repeat(levels, hold), levels


def test_effective_resolution():
    x, _ = staircase(hold=10)
    assert data.effective_resolution_s(x, 1.0) == 10.0
    assert data.effective_resolution_s(x, 0.1) == pytest.approx(1.0)
    assert data.effective_resolution_s(np.arange(10.0), 1.0) == 1.0
    assert math.isinf(data.effective_resolution_s(np.ones(10), 1.0))


def test_change_point_on_held_staircase():
    x = np.repeat([1.0, 2.0, 4.0], 10)           # changes at samples 10 and 20
    y = data.change_point_interpolate(x)
    np.testing.assert_array_equal(data.change_points(x), [0, 10, 20, 29])
    expected = np.concatenate([1.0 + np.arange(10) / 10, 2.0 + 2 * np.arange(10) / 10,
                               np.full(10, 4.0)])
    np.testing.assert_allclose(y, expected)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.integers(-5, 5), st.integers(1, 12)), min_size=1, max_size=30))
def test_change_point_properties(steps):
    x = np.repeat([float(v) for v, _ in steps], [h for _, h in steps])
    y = data.change_point_interpolate(x)
    k = data.change_points(x)
    np.testing.assert_array_equal(y[k], x[k])   # passes through every knot
    assert k[0] == 0 and k[-1] == x.size - 1
    for a, b in zip(k[:-1], k[1:]):             # monotone ramp between knots
        seg = y[a:b + 1]
        assert np.all(np.diff(seg) >= -1e-12) or np.all(np.diff(seg) <= 1e-12)
    if np.all(np.diff(x) != 0):
        np.testing.assert_array_equal(y, x)


def _read(rec, interp="auto"):
    """(scan input, scan interpolation, what was used) of the record's reading."""
    r = data.decide(rec, interp)
    return r.input_of(rec), r.scan, r.why


def test_the_reading_modes():
    x, _ = staircase(hold=10)
    rec = FrequencyRecord(x, 1.0, None, "stairs", {})
    df, si, used = _read(rec)
    assert si == "linear" and used.startswith("change-point (auto")
    np.testing.assert_allclose(df, data.change_point_interpolate(rec.df))
    for mode in ("hold", "linear"):
        df, si, used = _read(rec, mode)
        assert si == mode and np.array_equal(df, rec.df)
    df, si, used = _read(rec, "change-point")
    assert si == "linear" and used.startswith("change-point (as requested")
    smooth = FrequencyRecord(50 + 0.01 * np.sin(np.arange(100) / 7), 1.0)
    df, si, used = _read(smooth)
    assert si == "linear" and used.startswith("linear (auto") and np.array_equal(df, smooth.df)
    with pytest.raises(DataError, match="interp"):
        _read(rec, "cubic")
    never = FrequencyRecord(np.full(100, 50.01), 1.0)
    for interp in ("auto", "change-point"):
        text = _read(never, interp)[2]
        assert "inf" not in text and "never change" in text


# ----------------------------------------------------------------------------- spectra
def test_amplitude_spectrum_and_dominant_period():
    t = np.arange(3600.0)
    x = 50 + 0.02 * np.sin(2 * np.pi * t / 60) + 0.005 * np.sin(2 * np.pi * t / 400)
    f, a = data.amplitude_spectrum(x, 1.0)
    assert f[0] == pytest.approx(1 / 3600) and f[-1] == pytest.approx(0.5)
    assert a[np.argmin(abs(f - 1 / 60))] == pytest.approx(0.02, rel=1e-9)
    assert data.dominant_period_s(x, 1.0) == pytest.approx(60.0)
    assert data.dominant_period_s(x, 1.0, band_s=(100, 1000)) == pytest.approx(400.0)
    peaks = data.spectrum_peaks(f, a, n=2)
    assert [round(1 / p[0]) for p in peaks] == [60, 400]
    with pytest.raises(DataError):
        data.dominant_period_s(x[:8], 1.0)   # longest period 8 s


# ----------------------------------------------------------------------------- synthetic
@pytest.fixture(scope="module")
def month():
    return data.synthetic_nordic()


def test_synthetic_month(month):
    coef = data.synthetic_coefficients()
    assert month.n == 31 * 86400 and month.interval_s == 1.0
    assert month.hz.std() == pytest.approx(coef["std_hz"], rel=1e-9)
    assert month.hz.mean() - 50 == pytest.approx(coef["mean_offset_hz"], abs=1e-9)
    # the 60 s peak (paper Fig. 9), as in the measured week
    assert coef["dominant_period_s"] == pytest.approx(60.0, rel=0.01)
    assert data.dominant_period_s(month) == pytest.approx(coef["dominant_period_s"], rel=0.01)
    assert 0.9 < month.report["rescaled_by"] < 1.1      # the PSD integrates to the fitted std
    assert month.report["seed"] == 2012 and "synthetic" in month.source
    assert "calibrated to" in month.source
    _, si, used = _read(month)
    assert si == "linear" and used.startswith("linear (auto")    # smooth: no staircase
    assert abs(month.df).max() < 0.01


def test_synthetic_deterministic(month):
    t = time.perf_counter()
    again = data.synthetic_nordic()
    assert time.perf_counter() - t < 5.0
    assert np.array_equal(again.hz, month.hz)
    other = data.synthetic_nordic(seed=7)
    assert not np.allclose(other.hz, month.hz)
    assert other.hz.std() == pytest.approx(month.hz.std(), rel=1e-9)
    assert data.dominant_period_s(other) == pytest.approx(60.0, rel=0.01)


def test_synthetic_lengths_and_steps():
    day = data.synthetic_nordic(days=1.5, interval_s=0.1)
    assert day.n == 1_296_000 and day.interval_s == 0.1
    assert data.dominant_period_s(day) == pytest.approx(60.0, rel=0.01)
    assert day.hz.std() == pytest.approx(data.synthetic_coefficients()["std_hz"], rel=1e-9)
    with pytest.raises(DataError):
        data.synthetic_nordic(days=0)


def test_synthetic_spectrum_follows_coefficients(month):
    """Refitting the month gives back the committed continuum (within 30 % per bin over
    15..3000 s, where bins hold many FFT lines; near the ~10 s notch of the change-point
    interpolation log-log interpolation between bin centres is off by up to 50 %) and the
    60 s line."""
    coef = data.synthetic_coefficients()
    re = data.fit_synthetic_coefficients(month.hz, 1.0, f_lo=1 / (7 * 86400.0))
    lf = np.log([b["f_hz"] for b in coef["psd"]])
    lp = np.log([b["psd"] for b in coef["psd"]])
    for b in re["psd"]:
        if 1 / 3000 <= b["f_hz"] <= 1 / 15:
            assert b["psd"] / np.exp(np.interp(np.log(b["f_hz"]), lf, lp)) == pytest.approx(
                1.0, rel=0.3)
    got = {round(ln["period_s"], 1): ln["amplitude_hz"] for ln in re["lines"]}
    want = {round(ln["period_s"], 1): ln["amplitude_hz"] for ln in coef["lines"]}
    assert got[60.0] == pytest.approx(want[60.0] * month.report["rescaled_by"], rel=0.02)


# ----------------------------------------------------------------------------- shared data
def test_shared_data_path_env(tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / data.SHARED_WEEK).write_text("x")
    monkeypatch.setenv("GOVJAX_SHARED", str(tmp_path))
    assert data.shared_data_path() == tmp_path / "data" / data.SHARED_WEEK


def test_shared_week(shared_week):
    rec = shared_week
    assert rec.n == 604_800 and rec.interval_s == 1.0 and rec.start == T0
    g = rec.report["gaps"]
    assert (g["count"], g["missing_samples"], g["longest_s"]) == (6, 426, 121.0)
    assert rec.report["unit"]["unit"] == "hz"
    assert rec.report["effective_resolution_s"] == 10.0
    assert rec.hz.std() == pytest.approx(0.0454, abs=2e-4)
    assert rec.hz.mean() - 50 == pytest.approx(0.00063, abs=5e-5)
    assert data.dominant_period_s(rec) == pytest.approx(60.0)
    _, si, used = _read(rec)
    assert si == "linear" and used.startswith("change-point")


def test_shared_week_loads_fast(shared_week_path):
    t = time.perf_counter()
    load_frequency(shared_week_path)
    assert time.perf_counter() - t < 5.0


def test_committed_coefficients_match_the_week(shared_week):
    """experiments/fit_synthetic.py's fit, redone: the committed JSON is what the week gives."""
    df_cp, _, _ = _read(shared_week, "change-point")
    fit = data.fit_synthetic_coefficients(50 + 50 * df_cp, 1.0, f_lo=1 / (7 * 86400.0))
    coef = data.synthetic_coefficients()
    for k in ("std_hz", "mean_offset_hz", "dominant_period_s"):
        assert fit[k] == pytest.approx(coef[k], rel=1e-6), k
    np.testing.assert_allclose([b["psd"] for b in fit["psd"]],
                               [b["psd"] for b in coef["psd"]], rtol=1e-6)
    np.testing.assert_allclose([ln["period_s"] for ln in fit["lines"]],
                               [ln["period_s"] for ln in coef["lines"]], rtol=1e-9)


def test_synthetic_drives_the_governor_like_the_week(shared_week):
    """Calibration check through the governor: the default governor's guide-vane distance over
    the synthetic week is within 10 % of the measured (change-point) week's (measured: 61.9 vs
    63.8 strokes, open loop, dt 0.01 s, GVO at 0.2 s)."""
    from govjax import Study

    out = [Study(rec).simulate(closed_loop=False).distance_pu
           for rec in (shared_week, data.synthetic_nordic(days=7))]
    assert out[1] == pytest.approx(out[0], rel=0.10)
