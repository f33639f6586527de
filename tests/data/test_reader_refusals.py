"""The reader's refusals of units the values rule out, of layouts the file's names contradict,
and its reading of day/month dates (decided by the data across blocks and files, or as said),
checked against pandas with an explicit format and hand-made times."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from govjax.data import DataError, parse, read_frequency
from govjax.data.units import detect_unit, unit_contradiction

N = 100


def write(path, header, times, values):
    path.write_text(header + "\n" + "".join(f"{t},{v:.6g}\n" for t, v in zip(times, values)))
    return path


def hz(n=N):
    return np.round(50 + 0.02 * np.sin(np.arange(n) / 7), 4)


# ----------------------------------------------------------------------------- units
def test_detect_refuses_zeros_and_khz_and_keeps_real_deviations():
    assert detect_unit(np.zeros(50))[0] is None
    assert "every value is 0" in detect_unit(np.zeros(50))[1]
    assert detect_unit(hz() / 1000)[0] is None and "kHz" in detect_unit(hz() / 1000)[1]
    assert detect_unit(hz() - 50)[0] == "hz-deviation"
    assert detect_unit((hz() - 50) * 1000)[0] == "mhz-deviation"
    assert detect_unit(hz())[0] == "hz"


@pytest.mark.parametrize("unit, values, word", [
    ("mhz-deviation", hz(), "unit='hz'"),
    ("hz-deviation", hz(), "unit='hz'"),
    ("hz-deviation", (hz() - 50) * 1000, "mhz-deviation"),
    ("mhz-deviation", hz() - 50, "hz-deviation"),
])
def test_given_unit_that_the_range_rules_out(unit, values, word):
    why = unit_contradiction(unit, values)
    assert why is not None and word in why


@pytest.mark.parametrize("unit, values", [
    ("hz-deviation", hz() - 50), ("mhz-deviation", (hz() - 50) * 1000),
    ("hz-deviation", np.zeros(10)), ("mhz-deviation", np.zeros(10)), ("hz", hz())])
def test_given_unit_that_fits(unit, values):
    assert unit_contradiction(unit, values) is None


def test_reader_refuses_hz_as_mhz_and_accepts_zero_deviation(tmp_path):
    t = pd.date_range("2015-01-01", periods=N, freq="1s").strftime("%Y-%m-%d %H:%M:%S")
    p = write(tmp_path / "a.csv", "time,frequency", t, hz())
    with pytest.raises(DataError, match="implausible.*absolute frequency in Hz"):
        read_frequency(p, unit="mhz-deviation")
    z = write(tmp_path / "z.csv", "time,frequency", t, np.zeros(N))
    with pytest.raises(DataError, match="'frequency'.*every value is 0"):
        read_frequency(z)
    rec = read_frequency(z, unit="hz-deviation")
    assert np.all(rec.hz == 50.0)


# ----------------------------------------------------------------------------- layouts
def test_time_zone_against_offsets_and_epoch_seconds(tmp_path):
    t = pd.date_range("2015-01-01", periods=N, freq="1s", tz="UTC")
    p = write(tmp_path / "o.csv", "time,frequency", t.strftime("%Y-%m-%dT%H:%M:%S+00:00"), hz())
    with pytest.raises(DataError, match="carry their own UTC offset"):
        read_frequency(p, tz="Europe/Helsinki")
    secs = (t - pd.Timestamp("1970-01-01", tz="UTC")) // pd.Timedelta(seconds=1)
    e = write(tmp_path / "e.csv", "time,frequency", secs.astype(str), hz())
    with pytest.raises(DataError, match="epoch seconds"):
        read_frequency(e, tz="Europe/Helsinki")
    assert read_frequency(e, tz="UTC").start == t[0]


def test_offsets_that_change_with_summer_time_are_converted(tmp_path):
    t = pd.date_range("2015-03-29 00:00", periods=N, freq="1min", tz="UTC")
    local = [x.isoformat() for x in t.tz_convert("Europe/Helsinki")]
    assert local[0].endswith("+02:00") and local[-1].endswith("+03:00")
    rec = read_frequency(write(tmp_path / "d.csv", "time,frequency", local, hz()),
                         resample=None)
    assert rec.start == t[0] and rec.interval_s == 60.0 and rec.n == N


# ----------------------------------------------------------------------------- dates
def test_order_decided_in_a_later_block_applies_to_the_earlier(tmp_path, monkeypatch):
    """Days 1-12 in the first blocks, day 13 in a later one: every block is day first."""
    monkeypatch.setattr(parse, "BLOCK_BYTES", 1 << 10)
    t = pd.date_range("2015-01-12 23:58:00", periods=240, freq="1s")
    p = write(tmp_path / "b.csv", "time,frequency", t.strftime("%d/%m/%Y %H:%M:%S"), hz(240))
    rec = read_frequency(p, resample=None)
    assert rec.start == pd.Timestamp("2015-01-12 23:58:00", tz="UTC") and rec.n == 240
    assert rec.report["date_format"]["format"] == "%d/%m/%Y %H:%M:%S"
    assert "line 122" in rec.report["date_format"]["how"]   # 13/01 00:00:00: row 121, line 122


def test_order_decided_by_another_file_of_the_record(tmp_path):
    a = write(tmp_path / "a.csv", "time,frequency", pd.date_range(
        "2015-01-12 23:59:00", periods=60, freq="1s").strftime("%d/%m/%Y %H:%M:%S"), hz(60))
    b = write(tmp_path / "b.csv", "time,frequency", pd.date_range(
        "2015-01-13 00:00:00", periods=60, freq="1s").strftime("%d/%m/%Y %H:%M:%S"), hz(60))
    rec = read_frequency([a, b], resample=None)
    assert rec.start == pd.Timestamp("2015-01-12 23:59:00", tz="UTC") and rec.n == 120


def test_contradicting_orders_are_refused(tmp_path):
    t = ["13/01/2015 00:00:00", "13/01/2015 00:00:01", "01/14/2015 00:00:02"]
    p = write(tmp_path / "c.csv", "time,frequency", t, [50.0, 50.01, 50.02])
    with pytest.raises(DataError, match="mixes day/month orders.*line 4"):
        read_frequency(p)


def test_dayfirst_refuses_a_month_first_date(tmp_path):
    p = write(tmp_path / "m.csv", "time,frequency",
              ["01/13/2015 00:00:00", "01/13/2015 00:00:01"], [50.0, 50.01])
    with pytest.raises(DataError, match="line 2.*day first"):
        read_frequency(p, dayfirst=True)
    assert read_frequency(p).start == pd.Timestamp("2015-01-13", tz="UTC")   # month first


def test_a_date_format_that_is_not_one_is_refused(tmp_path):
    p = write(tmp_path / "m.csv", "time,frequency", ["2015-01-01 00:00:00"] * 1, [50.0])
    with pytest.raises(DataError, match="not a strftime format"):
        read_frequency(p, date_format="dd/mm/yyyy")


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(start=st.datetimes(min_value=pd.Timestamp("2000-01-01").to_pydatetime(),
                          max_value=pd.Timestamp("2030-12-31").to_pydatetime()),
       n=st.integers(3, 40), step=st.sampled_from([1, 60, 3600, 86400]),
       sep=st.sampled_from(["/", ".", "-"]), dayfirst=st.booleans(), said=st.booleans())
def test_day_month_dates_read_back_exactly(tmp_path, start, n, step, sep, dayfirst, said):
    """Random D/M/Y or M/D/Y times read back as written where the data or the caller
    decide the order, and refused where neither does (checked against pandas with the
    explicit format)."""
    t = pd.date_range(pd.Timestamp(start).floor("s"), periods=n, freq=pd.Timedelta(seconds=step))
    fmt = (f"%d{sep}%m{sep}%Y %H:%M:%S" if dayfirst else f"%m{sep}%d{sep}%Y %H:%M:%S")
    text = t.strftime(fmt)
    p = write(tmp_path / "r.csv", "time,frequency", text, hz(n))
    kw = dict(date_format=fmt) if said else {}
    both = (pd.to_datetime(pd.Series(text), format=fmt.replace("%d", "%D").replace(
        "%m", "%d").replace("%D", "%m"), errors="coerce"))
    ambiguous = both.notna().all() and not (both.to_numpy() == t.to_numpy()).all()
    if ambiguous and not said:
        with pytest.raises(DataError, match="day first or month first"):
            read_frequency(p, resample=None, max_gap_s=1e6, **kw)
        return
    rec = read_frequency(p, resample=None, max_gap_s=1e6, **kw)
    assert rec.start == t[0].tz_localize("UTC")
    assert rec.n == n and rec.interval_s == step
