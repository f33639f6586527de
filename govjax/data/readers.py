"""Reading the frequency records users have, with cleaning that says what it did.

:func:`read_frequency` reads one record from

- a single file: CSV / TSV / TXT (optionally gzipped) or Parquet (needs ``pyarrow``:
  ``pip install 'govjax[parquet]'``);
- a folder (its data files, read in time order), a ``.zip`` or ``.7z`` archive (``.7z``
  needs ``py7zr``: ``pip install 'govjax[7z]'``), a glob pattern, or a list of files;

in one of these layouts (``format=``):

``fingrid``
    Fingrid's open data "Frequency - historical data" (0.1 s, 2015 onward): monthly archives
    of daily CSV files, each with the header ``Time,Value`` and rows
    ``YYYY-MM-DD HH:MM:SS.f,49.984`` (the layout Fingrid documents). The times are Finnish
    local time (Europe/Helsinki) without an offset, so the day summer time begins skips the
    hour 03:00-04:00 and the day it ends repeats 03:00-04:00: the repeated hour's first pass
    is read as summer time (+03:00), its second as standard time (+02:00). A repeated hour
    present only once is placed where it continues the times before it (or, at the start of
    the data, the times after it); the report says which. Values are absolute Hz.
    ``auto`` picks this layout for a header of exactly ``Time,Value`` sampled every 0.1 s.
``dtu``
    DTU's "Grid Frequency Measurements of the Nordic Power System" (Thingvad & Marinelli;
    2018 at 1 s, doi 10.11583/DTU.12240260; 2019 at 0.5 s, doi 10.11583/DTU.12758573). Their
    file layout could not be checked here; assumed: CSV files (one per period, possibly in a
    zip) with one header line, a time column (ISO 8601 timestamps in UTC, or Unix epoch
    seconds) and a frequency column in Hz (its name contains "freq", or it is the only
    numeric column). Days without measurements become gaps (so segments).
``statnett``
    The layout of ``../shared/data``: ``time_utc`` (``YYYY-MM-DD HH:MM:SS``, UTC),
    ``frequency_hz`` (Hz), 1 s; values published ~10 s apart and held (see
    :func:`govjax.data.reading.decide`).
``csv`` / ``parquet``
    Generic: long (a time column and a value column) or wide (a time column and one column
    per site: choose with ``column=``). Times: ISO timestamps (with an offset, or naive =
    ``tz``, default UTC), Unix epoch seconds (numbers >= 1e9), seconds from the start
    (smaller numbers), or times of day without a date (read as one day, and said so).
    Values: absolute Hz, or deviations in Hz or mHz (``unit=``, else detected; always
    reported).

The cleaning (:mod:`govjax.data.pipeline`) is the same for every source and every quantity
(:func:`read_series`; the GVO reader is :func:`govjax.data.gvo.read_gvo`): times that jump
back, duplicated times, spikes outside ``spike_band_hz`` (default 47.5..52.5 Hz, beyond which
the Nordic grid code lets generators trip; more than 5 % of them is refused as a wrong unit
or a broken file), gaps interpolated up to ``max_gap_s`` and longer ones splitting the record
into segments (a :class:`govjax.data.segments.SegmentedRecord`), and data sampled faster than
1 s low-pass filtered and decimated to 1 s, the paper's input step. :func:`load_frequency` is
the same reader with every rule strict. Every refusal is a :class:`govjax.data.DataError`
that names the file, the line (or time) and the fix. Memory: a month of 0.1 s data, 26.8
million rows, in well under 2 GiB.
"""

from __future__ import annotations

import contextlib
from typing import Any, Optional, Sequence

from .._json import jsonable
from .parse import column_names, read_all
from .pipeline import MAX_LISTED, Rules, assemble
from .records import F0, DataError, FrequencyRecord, mean_std
from .dates import DateReading
from .sources import os_error, resolve_source
from .units import FREQUENCY, Quantity, frequency_unit
from ..defaults import SPIKE_BAND_HZ
from ..defaults import MAX_GAP_S



OTHER_QUANTITY_WORDS = ("gvo", "guide_vane", "guidevane", "opening", "servo", "stroke", "wicket",
                        "power", "mw")
"""Words in a column's name that say it holds a guide-vane opening or a power, not a frequency."""


def _not_other_quantity(rep: dict, column, src: str) -> None:
    """Refuse a frequency read from a column that was not chosen by the user and whose name
    says it holds an opening or a power (e.g. a GVO file given as the frequency data)."""
    name = str(rep.get("columns", {}).get("frequency"))
    norm = name.strip().lower().replace(" ", "_").replace("-", "_")
    other = any(w in norm for w in OTHER_QUANTITY_WORDS[:-1]) or "mw" in norm.split("_")
    if column is None and "freq" not in norm and other:
        f = (rep.get("files") or [src])[0]
        raise DataError(f"{f}: its column {name!r} is named as a guide-vane opening or a power, "
                        "not a grid frequency: give the frequency file here (a GVO file goes to "
                        "govjax gvo or calibrate), or pass column= if that column really is a "
                        "frequency")


def read_frequency(source, *, format: str = "auto", column: Optional[str] = None,
                   time_column: Optional[str] = None, unit: str = "auto",
                   tz: Optional[str] = None, max_gap_s: float = MAX_GAP_S,
                   long_gaps: str = "split", duplicates: str = "refuse", order: str = "refuse",
                   spike_band_hz: Optional[Sequence[float]] = SPIKE_BAND_HZ,
                   resample="auto", start=None, end=None, dayfirst: bool = False,
                   date_format: Optional[str] = None):
    """Read a frequency record (see the module docstring for sources, layouts and cleaning).

    Returns a :class:`govjax.data.FrequencyRecord` (no long gap), or a
    :class:`govjax.data.segments.SegmentedRecord` when gaps longer than ``max_gap_s`` split
    it (``long_gaps='split'``). ``start`` / ``end`` keep [start, end) (timestamps, naive =
    UTC, or seconds from the first time) before gaps are examined. ``resample``: ``'auto'``
    (to 1 s when sampled faster), ``None`` / ``'none'`` (as sampled), or a step in seconds.
    ``spike_band_hz=None``: no spikes are taken out; a value outside 45..55 Hz is refused.
    Dates with day and month before the year (``02/01/2015``) are read day first or month
    first where the data decide it (a day above 12 anywhere); a record that never decides
    it is refused unless ``dayfirst=True`` or ``date_format=`` (a strftime format, e.g.
    ``'%m/%d/%Y %H:%M:%S'``) says. The report's ``date_format`` says what was used.

    ``source``: a file, folder, archive, glob pattern or list of files; ``format``: the layout
    (``auto``, ``fingrid``, ``dtu``, ``statnett``, ``csv``, ``parquet``); ``column``: the
    frequency column (default: detected; needed for a wide file); ``time_column``: the time
    column (default: detected); ``unit``: ``hz`` (absolute), ``hz-deviation``,
    ``mhz-deviation`` or ``auto`` (detected, reported); ``tz``: the time zone of naive
    timestamps (default UTC; Europe/Helsinki for the Fingrid layout); ``max_gap_s``: gaps up
    to this [s] are interpolated (default 300 s); ``long_gaps``: what longer ones do,
    ``split`` (segments, default), ``refuse`` or ``interpolate`` (with a warning);
    ``duplicates``: rows at one time with differing values are refused (``refuse``, default)
    or resolved (``first``, ``last``, ``mean``), identical ones always dropped; ``order``: times
    that jump back are refused (``refuse``, default) or the rows sorted (``sort``);
    ``spike_band_hz``: (low, high) [Hz] outside which a sample is a spike (default 47.5 to
    52.5 Hz; it must contain 50 Hz).
    """
    seg_recs, rep, src = read_series(source, FREQUENCY, band=_band(spike_band_hz), format=format,
                                     column=column, time_column=time_column,
                                     unit=frequency_unit(unit), tz=tz, max_gap_s=max_gap_s,
                                     long_gaps=long_gaps, duplicates=duplicates, order=order,
                                     resample=resample, start=start, end=end,
                                     dayfirst=dayfirst, date_format=date_format)
    _not_other_quantity(rep, column, src)
    mean, std = mean_std([x for x, _, _ in seg_recs])
    rep["mean_offset_hz"] = float(F0 - mean)
    rep["std_hz"] = std
    rep = jsonable(rep)
    recs = [FrequencyRecord(x, iv, t, src, dict(rep, segment=i) if len(seg_recs) > 1 else rep)
            for i, (x, iv, t) in enumerate(seg_recs)]
    if len(recs) == 1:
        return recs[0]
    from .segments import SegmentedRecord

    rep["span_s"] = None if recs[0].start is None else (recs[-1].end
                                                        - recs[0].start).total_seconds()
    return SegmentedRecord(tuple(recs), src, rep)


def load_frequency(path, *, unit: str = "auto", column: Optional[str] = None,
                   time_column: Optional[str] = None, max_gap_s: float = MAX_GAP_S,
                   allow_long_gaps: bool = False, start=None, end=None) -> FrequencyRecord:
    """:func:`read_frequency` with every rule strict: one uninterrupted record as sampled.

    ``unit``: ``hz`` (absolute, near 50), ``hz-deviation``, ``mhz-deviation`` or ``auto``
    (detected, see :func:`govjax.data.units.detect_unit`; the report says what and why).
    ``column`` / ``time_column`` choose the columns (default: detected). Times that jump back
    and times duplicated with a different value are refused (identical duplicates dropped);
    no spike is taken out (a value outside 45..55 Hz is refused with its line); gaps are
    interpolated up to ``max_gap_s`` [s] and longer ones refused unless
    ``allow_long_gaps=True`` (then interpolated, with a warning); nothing is resampled.
    ``start`` / ``end``: keep [start, end) only (timestamps, or seconds from the file's first
    time), applied before gaps are checked.

    ``path``: a file, folder, archive, glob pattern or list of files (as
    :func:`read_frequency`'s ``source``); the layout is detected.
    """
    return read_frequency(path, unit=unit, column=column, time_column=time_column,
                          max_gap_s=max_gap_s,
                          long_gaps="interpolate" if allow_long_gaps else "refuse",
                          duplicates="refuse", order="refuse", spike_band_hz=None,
                          resample=None, start=start, end=end)


def read_series(source, quantity: Quantity, *, band=None, format: str = "auto",
                column: Optional[str] = None, time_column: Optional[str] = None,
                unit: str = "auto", tz: Optional[str] = None, max_gap_s: float = MAX_GAP_S,
                long_gaps: str = "split", duplicates: str = "refuse", order: str = "refuse",
                resample=None, start=None, end=None, dayfirst: bool = False,
                date_format: Optional[str] = None):
    """The reader for any measured quantity (frequency, a guide-vane opening): returns
    (segments as [(values, interval_s, start)], report, source text). ``unit`` is passed
    to ``quantity.detect`` / ``quantity.convert``; ``band`` (low, high) in the converted
    unit: values outside are spikes.

    ``source``: a file, folder, archive, glob pattern or list of files; ``quantity``: what is
    read (its unit detection and conversion, e.g. ``units.FREQUENCY``). The other keywords
    are :func:`read_frequency`'s, with its defaults except ``resample`` (default None: as
    sampled): ``format`` (the layout), ``column`` / ``time_column`` (default: detected),
    ``tz`` (of naive timestamps, default UTC), ``max_gap_s`` [s] and ``long_gaps`` (the gap
    rules), ``duplicates`` and ``order`` (refuse, or resolve / sort), ``resample`` ('auto',
    None or a step [s]), ``start`` / ``end`` (keep [start, end)), ``dayfirst`` and
    ``date_format`` (how ambiguous dates are read)."""
    rules = Rules(fmt=(format or "auto").lower(), unit=unit, tz=tz, max_gap_s=float(max_gap_s),
                  long_gaps=long_gaps, duplicates=duplicates, order=order, band=band,
                  resample=resample, start=start, end=end).check()
    rep: dict[str, Any] = {}
    with contextlib.ExitStack() as stack:
        try:
            members, src_notes = resolve_source(source, stack)
            rep.update(src_notes)
            rep["files"] = [m.name for m in members[:MAX_LISTED]]
            rep["file_count"] = len(members)
            dates = DateReading(given=_date_format(date_format), dayfirst=bool(dayfirst))
            raw = read_all(members, rules.fmt, column, time_column, dates)
        except OSError as e:
            if isinstance(e, DataError):
                raise
            raise os_error(e) from None
    if dates.report() is not None:
        rep["date_format"] = dates.report()
    return assemble(raw, members, rep, rules, source, quantity)


def header_names(source) -> list:
    """Column names of the first data file of ``source`` (for choosing a column)."""
    with contextlib.ExitStack() as stack:
        try:
            members, _ = resolve_source(source, stack)
            return column_names(members[0])
        except OSError as e:
            if isinstance(e, DataError):
                raise
            raise os_error(e) from None


def _date_format(fmt: Optional[str]) -> Optional[str]:
    """A strftime format with a date (and time) in it; DataError otherwise."""
    if fmt is None:
        return None
    if "%" not in str(fmt):
        raise DataError(f"date_format={fmt!r} is not a strftime format: give one such as "
                        "'%d/%m/%Y %H:%M:%S' (day first) or '%m/%d/%Y %H:%M:%S' (month first)")
    return str(fmt)


def _band(b):
    if b is None:
        return None
    lo, hi = float(b[0]), float(b[1])
    if not (lo < F0 < hi):
        raise DataError(f"spike_band_hz= {lo:g} {hi:g} must contain 50 Hz (low < 50 < high): "
                        "give a low bound below 50 and a high one above it, e.g. 47.5 52.5")
    return lo, hi
