"""Reading dates from text in one format per record, and the day/month order.

``02/01/2015`` is 2 January (day first) or 1 February (month first): a reader that guesses
is silently wrong on one side of the Atlantic. :class:`DateReading` holds what the caller
said (``date_format=``, ``dayfirst=True``) and what the data decided across every block of
every file of a record: ISO 8601 is read as such; a date with day and month before the year
is read both ways (vectorised, ``pd.to_datetime`` with an explicit format) and the order is
decided where only one reading is valid (a day above 12 anywhere in the record); a record
that never decides it is refused unless the caller said. Every time of a record must be in
one format: the first line in another is refused with its number and text.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import pandas as pd

from .records import DataError

ISO = "ISO 8601"
_ISO_START = re.compile(r"^\d{4}-\d{2}")


@dataclass
class DateReading:
    """The date format asked for (``given``: a strftime format, or None), whether the day
    comes first (``dayfirst``: True when said), and what the record decided: the format in
    use and where it was decided, the month-first parts still waiting for the day/month
    order (``pending``: (row offset in the sink, day-first times [ns], where))."""

    given: Optional[str] = None
    dayfirst: bool = False
    format: Optional[str] = None
    how: str = ""
    order: Optional[str] = None          # "day" or "month" once decided
    order_where: str = ""
    pending: list = field(default_factory=list)
    ambiguous_where: str = ""

    def report(self) -> Optional[dict]:
        """``date_format`` of the report: the format used and how it was chosen."""
        if self.format is None:
            return None
        return dict(format=self.format, how=self.how)

    def family(self, fmt: str, what: str, where: str, how: str) -> None:
        """Every block of a record in one format: the first decides, another is refused."""
        if self.format is None:
            self.format, self.how = fmt, how
            return
        same = {self.format, fmt} <= {ISO} or _unordered(self.format) == _unordered(fmt)
        if not same:
            raise DataError(f"{where} ({what!r}) is not in the format of the times before it "
                            f"({self.format}): the record mixes time formats; give every time "
                            "in one format (or date_format= for the one to use)")


def _unordered(fmt: str) -> str:
    return fmt.replace("%d", "%D").replace("%m", "%D")


def _first_bad(ok: np.ndarray) -> int:
    return int(np.flatnonzero(~ok)[0])


def _guess(first: str) -> Optional[str]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            from pandas.tseries.api import guess_datetime_format
        except ImportError:  # older pandas
            from pandas.core.tools.datetimes import guess_datetime_format
        return guess_datetime_format(first, dayfirst=False)


def _as_times(st: pd.Series, fmt: str) -> pd.Series:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pd.to_datetime(st, format=fmt, errors="coerce")


def read_dates(st: pd.Series, name, lines, where: str, dr: DateReading
               ) -> tuple[pd.Series, Optional[pd.Series]]:
    """Timestamps of the stripped strings ``st`` (lines ``lines`` of ``where``): (times,
    the day-first reading when the day/month order is not decided yet, else None)."""
    col = f"{where}: the time column {str(name)!r}"

    def at(i):
        return f"line {lines[i]}"

    def fail(ts, fmt, how):
        i = _first_bad(ts.notna().to_numpy())
        raise DataError(f"{col} has a value that is not a time in the format {fmt} ({how}) at "
                        f"{at(i)} ({st.iloc[i]!r}): fix that line, or give the format of every "
                        "time (date_format=)")

    if dr.given:
        ts = _as_times(st, dr.given)
        if ts.isna().any():
            fail(ts, dr.given, "date_format=")
        dr.family(dr.given, st.iloc[0], f"{where}, {at(0)}", "given (date_format=)")
        return ts, None
    iso_first = bool(_ISO_START.match(st.iloc[0]))
    iso = pd.to_datetime(st, errors="coerce", format="ISO8601", utc=_has_offsets(st)) \
        if iso_first else None
    ok = iso.notna().to_numpy() if iso_first else np.zeros(1, bool)
    if ok.all():
        dr.family(ISO, st.iloc[0], f"{where}, {at(0)}", "ISO 8601 (year first)")
        return iso, None
    if ok[0]:
        i = _first_bad(ok)
        raise DataError(f"{col} mixes time formats: {at(i)} ({st.iloc[i]!r}) is not ISO 8601 "
                        f"like {at(0)} ({st.iloc[0]!r}): give every time in one format")
    fmt = _guess(st.iloc[0])
    if fmt is None:
        raise DataError(f"{col} has a value that is not a timestamp at {at(0)} "
                        f"({st.iloc[0]!r}): fix it (e.g. '2015-01-01 00:00:00.1'), give its "
                        "format (date_format=, e.g. '%d.%m.%Y %H:%M:%S'), or pass time_column= "
                        "for another column")
    if not _day_month_first(fmt):
        ts = _as_times(st, fmt)
        if ts.isna().any():
            fail(ts, fmt, f"the format of {at(0)}")
        dr.family(fmt, st.iloc[0], f"{where}, {at(0)}", f"detected from {at(0)}")
        return ts, None
    return _day_month(st, fmt, col, lines, where, dr)


def _has_offsets(st: pd.Series) -> bool:
    """Whether the first time carries a UTC offset (then mixed offsets are converted)."""
    s = st.iloc[0]
    return s.endswith("Z") or (len(s) > 6 and s[-6] in "+-" and s[-3] == ":")


def _day_month_first(fmt: str) -> bool:
    """A format with day and month before the year (``%d/%m/%Y``, ``%m/%d/%Y``)."""
    y = max(fmt.find("%Y"), fmt.find("%y"))
    d, m = fmt.find("%d"), fmt.find("%m")
    return d >= 0 and m >= 0 and y > max(d, m)


def _day_month(st, fmt, col, lines, where, dr: DateReading):
    """Read D/M/Y or M/D/Y dates: both readings, the order decided where only one is valid
    (or as said); (times, day-first times while undecided)."""
    d_first = fmt if fmt.find("%d") < fmt.find("%m") else \
        fmt.replace("%d", "\0").replace("%m", "%d").replace("\0", "%m")
    m_first = d_first.replace("%d", "\0").replace("%m", "%d").replace("\0", "%m")
    if dr.dayfirst:
        day = _as_times(st, d_first)
        ok_d = day.notna().to_numpy()
        if not ok_d.all():
            i = _first_bad(ok_d)
            raise DataError(f"{col}: line {lines[i]} ({st.iloc[i]!r}) is not a time in the "
                            f"format {d_first} (day first, as dayfirst=True says): fix that "
                            "line, or give the format (date_format=)")
        dr.family(d_first, st.iloc[0], f"{where}, line {lines[0]}", "day first (dayfirst=True)")
        return day, None
    month, day = _both_readings(st, d_first, m_first)
    ok_d, ok_m = day.notna().to_numpy(), month.notna().to_numpy()
    if not (ok_d | ok_m).all():
        i = _first_bad(ok_d | ok_m)
        raise DataError(f"{col} mixes time formats: line {lines[i]} ({st.iloc[i]!r}) is not in "
                        f"the format of line {lines[0]} ({st.iloc[0]!r}, {d_first} or "
                        f"{m_first}): give every time in one format")
    if not ok_d.all() and not ok_m.all():
        i, j = _first_bad(ok_d), _first_bad(ok_m)
        k = max(i, j)
        raise DataError(f"{col} mixes day/month orders: line {lines[j]} ({st.iloc[j]!r}) can "
                        f"only be day first but line {lines[i]} ({st.iloc[i]!r}) only month "
                        f"first (first offending line {lines[k]}): give every date in one order")
    if ok_d.all() and ok_m.all():
        same = (day.to_numpy() == month.to_numpy()).all()
        if not same and not dr.ambiguous_where:
            dr.ambiguous_where = f"{where}, line {lines[0]} ({st.iloc[0]!r})"
        if dr.order is None:
            dr.family(m_first, st.iloc[0], f"{where}, line {lines[0]}", "")
            return month, (None if same else day)
        return (day if dr.order == "day" else month), None
    order, i = ("day", _first_bad(ok_m)) if ok_d.all() else ("month", _first_bad(ok_d))
    here = f"{where}, line {lines[i]} ({st.iloc[i]!r})"
    if dr.order is not None and dr.order != order:
        raise DataError(f"{here} can only be read {order} first, but {dr.order_where} only "
                        f"{dr.order} first: the record mixes day/month orders; give every "
                        "date in one order")
    if dr.order is None:
        dr.order, dr.order_where = order, here
        dr.format = d_first if order == "day" else m_first
        dr.how = (f"{order} first: {here} has a day above 12 in the "
                  + ("first" if order == "day" else "second") + " place")
    return (day if order == "day" else month), None


def _both_readings(st: pd.Series, d_first: str, m_first: str) -> tuple[pd.Series, pd.Series]:
    """(month-first, day-first) times of the strings (NaT where a reading is invalid), with
    one full parse: the day-first reading of a valid month-first time swaps its day and
    month (valid when that day is a month and that month a day of it); only the strings
    that are not month first are parsed again, day first."""
    month = _as_times(st, m_first)
    ok_m = month.notna().to_numpy()
    y = month.dt.year.to_numpy(np.float64)
    mo = month.dt.month.to_numpy(np.float64)
    d = month.dt.day.to_numpy(np.float64)
    with np.errstate(invalid="ignore"):
        swap_ok = ok_m & (d <= 12)
    yi, mi, di = (np.where(swap_ok, a, 1).astype(np.int64) for a in (y, mo, d))
    leap = ((yi % 4 == 0) & (yi % 100 != 0)) | (yi % 400 == 0)
    swap_ok &= mi <= (_DIM[di] - ((di == 2) & ~leap))      # month m as a day of month d
    shift = (_days(yi, di, mi) - _days(yi, mi, di)) * 86_400 * 10 ** 9
    day_ns = np.where(swap_ok, month.to_numpy("datetime64[ns]").view(np.int64) + shift, 0)
    day_ok = swap_ok.copy()
    if not ok_m.all():
        rest = _as_times(st[~ok_m], d_first)
        day_ns[~ok_m] = rest.to_numpy("datetime64[ns]").view(np.int64)
        day_ok[~ok_m] = rest.notna().to_numpy()
    day = pd.Series(pd.to_datetime(np.where(day_ok, day_ns, np.iinfo(np.int64).min).view(
        "datetime64[ns]")), index=st.index)
    return month, day


_DIM = np.array([0, 31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


def _days(y, m, d):
    """Days from 1970-01-01 of a civil date (vectorised)."""
    y = y - (m <= 2)
    era = np.floor_divide(y, 400)
    yoe = y - era * 400
    doy = (153 * ((m + 9) % 12) + 2) // 5 + d - 1
    return era * 146097 + yoe * 365 + yoe // 4 - yoe // 100 + doy - 719468


def resolve(dr: DateReading, ns: np.ndarray) -> None:
    """At the end of a record: the parts read before the order was decided get the day-first
    times when it is day first; an order never decided is refused."""
    if not dr.pending:
        if dr.format is not None and dr.how == "":
            dr.how = "day and month read alike (every day equals its month)"
        return
    if dr.order is None:
        raise DataError(f"{dr.ambiguous_where}: the dates could be day first or month first (no "
                        "day above 12 anywhere in the data, e.g. 02/01/2015 is 2 January or 1 "
                        "February): say which (dayfirst=True, or date_format= such as "
                        "'%m/%d/%Y %H:%M:%S' for month first)")
    if dr.order == "day":
        for off, alt, _ in dr.pending:
            ns[off:off + alt.size] = alt
    dr.pending = []
