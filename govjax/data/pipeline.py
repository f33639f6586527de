"""The reader's cleaning, step by step, on the parsed rows of a source.

:func:`assemble` takes the rows of every file (:mod:`govjax.data.parse`) to segments on a
uniform grid; every step is written into the report:

1. the files in time order, the layout and the time axis (UTC, or relative; local times
   converted by :mod:`govjax.data.timezones`);
2. times that jump back: refused (``order='refuse'``) or sorted (``'sort'``);
3. duplicated times: identical rows dropped; differing values refused (``'refuse'``) or
   resolved (``'first'``, ``'last'``, ``'mean'``);
4. the period [start, end), then rows without a value at either edge dropped;
5. the grid: the most common time step, every time snapped to it (within :data:`SNAP_TOL`);
6. the unit (given, or detected on at most a million values), converted; spikes outside the
   plausible band taken out; values still implausible refused (the quantity's check);
7. gaps linearly interpolated up to ``max_gap_s``; longer ones split the record into
   segments (``long_gaps='split'``), are refused (``'refuse'``) or interpolated with a warning
   (``'interpolate'``);
8. resampling to a longer step, anti-aliased (``scipy.signal.resample_poly``), each segment
   started on a whole multiple of the step.

Memory: the arrays of a month of 0.1 s data (26.8 million rows) are filtered in place or in
chunks where they can be.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Optional

import numpy as np
import pandas as pd

from .records import DataError, as_seconds, parse_bound, pooled_resolution_s, \
    resolution_note, runs
from .layouts import EPOCH_WORDS, FINGRID_TZ, LAYOUT_TEXT, layout_contradictions
from .timezones import localize
from .units import Quantity
from ..defaults import DUPLICATE_RULES, FORMATS, LONG_GAP_RULES, MAX_GAP_S, ORDER_RULES


MAX_SPIKE_FRACTION = 0.05
"""More than this fraction of samples (and more than 3) outside the plausible band is refused
(a wrong unit or a broken file, not spikes)."""
RESAMPLE_TO_S = 1.0
"""Input step [s] that ``resample='auto'`` gives data sampled faster (the paper's 1 s)."""
MAX_LISTED = 200
MAX_NUMERIC_STEP_S = 60.0
"""Numeric times (seconds from the start) further apart than this [s] are refused (ms?)."""
"""At most this many gaps, spikes, files and segments are listed in a report."""
SNAP_TOL = 0.01
"""Timestamps within this fraction of the interval of a grid point are snapped to it."""
CHUNK = 1 << 22
"""Rows per chunk where a pass over the whole record is done in chunks (memory)."""

@dataclass(frozen=True)
class Rules:
    """The cleaning asked for (see :func:`govjax.data.readers.read_frequency`): layout, unit,
    time zone, the gap, duplicate and order rules, the spike band (low, high) in the
    quantity's converted unit (None: no spikes), the resampling, the period."""

    fmt: str = "auto"
    unit: str = "auto"
    tz: Optional[str] = None
    max_gap_s: float = MAX_GAP_S
    long_gaps: str = "split"
    duplicates: str = "refuse"
    order: str = "refuse"
    band: Optional[tuple] = None
    resample: Any = None
    start: Any = None
    end: Any = None

    def check(self) -> "Rules":
        """Refuse unknown rules."""
        for value, allowed, what in ((self.fmt, FORMATS, "format"),
                                     (self.long_gaps, LONG_GAP_RULES, "long_gaps"),
                                     (self.duplicates, DUPLICATE_RULES, "duplicates"),
                                     (self.order, ORDER_RULES, "order")):
            if value not in allowed:
                raise DataError(f"{what}={value!r} is not known: use one of {allowed}")
        if not (self.max_gap_s >= 0):
            raise DataError(f"max_gap_s={self.max_gap_s} must be >= 0 s")
        return self


class _Rows:
    """The rows being cleaned (times [ns], values, line numbers, file index), filtered
    together, and how a message names row ``i``."""

    def __init__(self, ns, vals, lines, mem, members):
        self.ns, self.vals, self.lines, self.mem = ns, vals, lines, mem
        self.members = members
        self.multi = len(members) > 1

    def take(self, sel) -> None:
        """Keep the rows of a mask, permutation or slice."""
        self.ns, self.vals = self.ns[sel], self.vals[sel]
        self.lines, self.mem = self.lines[sel], self.mem[sel]

    def line(self, i: int) -> str:
        """'line 8' (one file) or 'line 8 of f.csv'."""
        i = int(i)
        return (f"line {self.lines[i]} of {self.members[self.mem[i]].name}" if self.multi
                else f"line {self.lines[i]}")

    def where(self, i: int) -> str:
        """'f.csv, line 8' (one file) or 'line 8 of f.csv': the start of a message."""
        return self.line(i) if self.multi else f"{self.members[0].name}, {self.line(i)}"

    def file_prefix(self) -> str:
        """'f.csv: ' for one file (the lines then name no file), else ''."""
        return "" if self.multi else f"{self.members[0].name}: "


def assemble(raw, members, rep: dict, rules: Rules, source, q: Quantity):
    """The cleaning on parsed members (``raw``: :func:`govjax.data.parse.read_all`):
    (segments as [(values, interval_s, start)], report, source text)."""
    raw, sink = raw
    lay0, kind = _layout(raw, members, rep)
    rows = _Rows(*sink.arrays(), members)
    del sink
    if rows.ns.size == 0:
        raise DataError(f"{members[0].name} has no data rows")
    rep["rows_read"] = int(rows.ns.size)
    _files_in_time_order(rows, raw, kind, rep)
    del raw
    layout, relative = _time_axis(rows, kind, lay0, rules, q, rep)
    _order(rows, kind, rules.order, rep)
    _duplicates(rows, rules.duplicates, relative, rep)
    _period(rows, rules.start, rules.end, relative, rep)
    _edges(rows, lay0.vname, q, rep)
    t_first = int(rows.ns[0])
    k, interval_ns = _grid(rows, rep)
    interval_s = interval_ns / 1e9
    unit = _unit(rows.vals, rules.unit, q, lay0.vname, rep)
    k, shift_pos, shift_cum = _compress_long_gaps(k, interval_s, rules)
    at = _Clock(t_first, interval_ns, relative, shift_pos, shift_cum)
    hz = _convert(rows, k, unit, rules.band, q, lay0.vname, at, rep)
    grid, bounds = _gaps(hz, k, interval_s, rules, at, rep)
    del hz, k, rows                     # not needed past here (memory)
    src = _source_text(source, members, layout)
    return _segments(grid, bounds, interval_s, rules.resample, at, rep), rep, src


# ============================================================================ steps
def _layout(raw, members, rep) -> tuple:
    """The first file's layout (every file must have its columns) and the form of the
    times (one form for all files); the columns, header and separator into the report."""
    lay0 = raw[0]["layout"]
    for r, m in zip(raw, members):
        lay = r["layout"]
        if (lay.tname, lay.vname) != (lay0.tname, lay0.vname):
            raise DataError(f"{m.name} has the columns ({lay.tname!r}, {lay.vname!r}) where "
                            f"{members[0].name} has ({lay0.tname!r}, {lay0.vname!r}): give files "
                            "of one layout")
    kinds = {r["kind"] for r in raw if r["kind"]}
    if not kinds:
        raise DataError(f"{members[0].name} has no data rows: give at least two rows of time and "
                        "frequency")
    if len(kinds) > 1:
        raise DataError("the files' times are in different forms ("
                        + ", ".join(sorted(kinds)) + "): give them all in one form")
    rep["columns"] = dict(time=str(lay0.tname), frequency=str(lay0.vname), **lay0.how)
    rep["header"] = lay0.header
    if lay0.sep:
        rep["separator"] = lay0.sep
    blank = sum(r["blank"] for r in raw)
    if blank:
        rep["blank_lines_dropped"] = int(blank)
    if any(r["decimal_comma"] for r in raw) or lay0.decimal == ",":
        rep["decimal_comma"] = True
    return lay0, kinds.pop()


def _files_in_time_order(rows: _Rows, raw, kind, rep) -> None:
    """Files (daily files of an archive, a list given out of order) by their first time."""
    spans = [(r["first_row"], r["end_row"]) for r in raw if r["end_row"] > r["first_row"]]
    if kind in ("time-of-day", "numeric") or len(spans) < 2:
        return
    by_time = sorted(spans, key=lambda ab: (rows.ns[ab[0]], ab[0]))
    if by_time != spans:
        rows.take(np.concatenate([np.arange(a, b) for a, b in by_time]))
        rep["files_reordered"] = "the files were read in time order (by their first time)"


def _time_axis(rows: _Rows, kind, lay0, rules: Rules, q: Quantity, rep) -> tuple[str, bool]:
    """(layout, whether the times are relative): detect the layout; local times to UTC."""
    fmt, tz = rules.fmt, rules.tz
    fingrid = fmt == "fingrid" or (
        q.name == "frequency" and fmt == "auto" and kind == "naive"
        and lay0.header.replace(" ", "") == "Time,Value" and _median_step_ns(rows.ns) == 10 ** 8)
    layout = "fingrid" if fingrid else (fmt if fmt != "auto" else (
        "statnett" if (str(lay0.tname), str(lay0.vname)) == ("time_utc", "frequency_hz")
        else ("parquet" if rows.members[0].kind == "parquet" else "csv")))
    rep["format"] = dict(layout=layout, how="given" if fmt != "auto" else "detected",
                         assumed=LAYOUT_TEXT[layout])
    layout_contradictions(rows.members[0].name, rows.ns, kind, lay0, fmt, tz)
    relative = False
    if kind == "naive":
        zone = tz or (FINGRID_TZ if fingrid else "UTC")
        if zone.upper() == "UTC":
            rep["time_zone"] = "none given: read as UTC" if tz is None else "given: UTC"
        else:
            rows.ns, notes = localize(rows.ns, zone, rows.where)
            rep.update(notes)
    elif kind == "utc":
        rep["time_zone"] = "given in the file (an offset), converted to UTC"
        if fingrid and tz is None:
            rep["time_zone"] += "; Fingrid layout, but the times carry their own offset"
    elif kind.startswith("epoch-"):
        rep["time_format"] = (f"numeric, read as Unix epoch {EPOCH_WORDS[kind]} (values >= "
                              f"1e{ {'epoch-ms': 11, 'epoch-us': 14, 'epoch-ns': 17}[kind]}), UTC")
    elif kind == "numeric":
        if rows.ns.min() >= 10 ** 18 and rows.ns.max() < 10 ** 19:
            rep["time_format"] = "numeric, read as Unix epoch seconds (values >= 1e9), UTC"
        else:
            rep["time_format"] = "numeric, read as seconds from the start"
            relative = True
            step = _median_step_ns(rows.ns) / 1e9
            if step >= MAX_NUMERIC_STEP_S:   # milliseconds read as seconds would look so
                raise DataError(f"{rows.members[0].name}: the time column {str(lay0.tname)!r} "
                                f"holds plain numbers {step:g} apart, as seconds one sample every "
                                f"{step:g} s, too sparse for a governor: if they are "
                                "milliseconds, divide them by 1000 (or give ISO 8601 times)")
    elif kind == "time-of-day":
        rep["time_format"] = ("times of day without a date: read as one day (seconds from "
                              "midnight); the record has no date")
        rep["no_date"] = True
        relative = True
    return layout, relative


def _order(rows: _Rows, kind, order, rep) -> None:
    """Times that jump back: refused with the line, or the rows sorted (stable)."""
    back = _diff_where(rows.ns, np.less)
    if not back.size:
        rep["backwards"] = dict(count=0)
        return
    i = int(back[0]) + 1
    if order == "refuse":
        hint = (" (times of day wrap past midnight: a file without dates must cover one "
                "day; give dates)" if kind == "time-of-day" else "")
        raise DataError(f"{rows.file_prefix()}timestamps go backwards at {rows.line(i)} (the "
                        f"time jumps back by {(rows.ns[i - 1] - rows.ns[i]) / 1e9:g} s, to "
                        f"before {rows.line(i - 1)}){hint}: sort the rows by time "
                        "(order='sort', --order sort) or fix the times")
    first = rows.where(i)
    rows.take(np.argsort(rows.ns, kind="stable"))
    rep["backwards"] = dict(count=int(back.size), first=first,
                            rule="rows sorted by time (order='sort')")


def _duplicates(rows: _Rows, rule, relative, rep) -> None:
    """Rows at the same time: identical ones dropped, differing ones refused or resolved."""
    dup = _diff_where(rows.ns, np.equal) + 1
    drep = dict(identical_dropped=0, differing=0, rule=rule)
    if dup.size:
        vals = rows.vals
        a, b = vals[dup - 1], vals[dup]
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        diff_at = dup[~same]
        if diff_at.size and rule == "refuse":
            raise DataError(_duplicate_message(rows, int(diff_at[0]), diff_at.size, relative))
        if rule == "mean":
            keep = _mean_of_equal_times(rows, dup)
        else:
            keep = np.ones(rows.ns.size, bool)
            keep[dup if rule in ("first", "refuse") else dup - 1] = False
        drep.update(identical_dropped=int(same.sum()), differing=int(diff_at.size))
        if diff_at.size:
            drep["first_differing"] = rows.where(int(diff_at[0]))
        rows.take(keep)
    rep["duplicates"] = drep
    rep["duplicates_dropped"] = int(dup.size)


def _duplicate_message(rows: _Rows, j: int, count: int, relative) -> str:
    v0, v1 = rows.vals[j - 1], rows.vals[j]
    if rows.mem[j - 1] == rows.mem[j]:
        pair = f"lines {rows.lines[j - 1]} ({v0:g}) and {rows.lines[j]} ({v1:g})"
        pair += "" if not rows.multi else f" of {rows.members[rows.mem[j]].name}"
    else:
        pair = f"{rows.line(j - 1)} ({v0:g}) and {rows.line(j)} ({v1:g})"
    return (f"{rows.where(j)}: the time {_fmt_ns(rows.ns[j], relative)} is duplicated with a "
            f"different value ({count} such row{'s' if count > 1 else ''}; the first "
            f"duplicated with different values at {pair}): keep one of them, or pass "
            "duplicates='first', duplicates='last' or duplicates='mean'")


def _mean_of_equal_times(rows: _Rows, dup) -> np.ndarray:
    """Each run of equal times gets the mean of its values (in its first row, the rows to
    keep)."""
    n = rows.ns.size
    grp_start = np.ones(n, bool)
    grp_start[dup] = False
    gid = np.cumsum(grp_start) - 1
    fin = np.isfinite(rows.vals)
    sums = np.bincount(gid, np.where(fin, rows.vals, 0.0))
    cnts = np.bincount(gid, fin.astype(np.float64))
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(cnts > 0, sums / np.maximum(cnts, 1), np.nan)
    rows.vals = rows.vals.copy()
    rows.vals[grp_start] = means
    return grp_start


def _period(rows: _Rows, start, end, relative, rep) -> None:
    """Keep [start, end): timestamps (naive = UTC) or seconds from the first time."""
    if start is None and end is None:
        return
    ns = rows.ns
    lo = -np.inf if start is None else _bound(start, ns[0], relative, "start")
    hi = np.inf if end is None else _bound(end, ns[0], relative, "end")
    if start is not None and end is not None and not hi > lo:
        raise DataError(f"start={start!r} is not before end={end!r}: give a start earlier than "
                        "the end")
    sel = (ns >= lo) & (ns < hi)
    if not sel.any():
        raise DataError(f"start={start!r}, end={end!r} leave no rows (the data run from "
                        f"{_fmt_ns(ns[0], relative)} to {_fmt_ns(ns[-1], relative)}): "
                        "choose a period inside them")
    rows.take(sel)
    rep["period"] = dict(start=None if start is None else str(start),
                         end=None if end is None else str(end))


def _edges(rows: _Rows, vname, q: Quantity, rep) -> None:
    """Rows without a value before the first value and after the last are dropped."""
    fin = np.isfinite(rows.vals)
    if not fin.any():
        where = (" in the chosen period (start=/end=)" if "period" in rep else "")
        raise DataError(f"the {q.name} column {str(vname)!r} has no values{where}: every cell is "
                        "empty or NaN; choose the column that holds the values (column=)")
    i0, i1 = int(np.argmax(fin)), int(fin.size - np.argmax(fin[::-1]))
    if i0 or i1 < fin.size:
        rep["edge_rows_without_value_dropped"] = int(i0 + fin.size - i1)
        rows.take(slice(i0, i1))
    if rows.ns.size < 2:
        raise DataError(f"{rows.members[0].name} has a single sample: give at least two to know "
                        "the sampling interval")


def _grid(rows: _Rows, rep) -> tuple[np.ndarray, int]:
    """Grid index of each time (computed in place: ``rows.ns`` becomes the indices), the
    interval [ns]. Refuses a sampling that is not a uniform grid."""
    ns = rows.ns
    interval = _median_step_ns(ns)
    if interval <= 0:
        raise DataError("more than half of the time steps are zero: the timestamps have too "
                        "little resolution for the sampling; give times with sub-second digits")
    t0 = int(ns[0])
    snapped, prev = 0, None
    for c0 in range(0, ns.size, CHUNK):         # in place and in chunks: memory
        rel = ns[c0:c0 + CHUNK]
        rel -= t0
        kk = (rel + interval // 2) // interval
        off = np.abs(rel - kk * interval)
        bad = off > SNAP_TOL * interval
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            p = rel[j - 1] if j > 0 else prev
            dt = 0.0 if p is None else (int(rel[j]) - int(p)) / 1e9
            raise DataError(f"{rows.where(c0 + j)}: the sampling is not a uniform grid: the time "
                            f"step is {dt:g} s, not a whole multiple of the usual "
                            f"{interval / 1e9:g} s (the times are not a uniform grid: at "
                            f"{rows.line(c0 + j)} they leave the grid of the rows before): "
                            "resample the data to a uniform interval first (e.g. pandas "
                            "resample().mean())")
        snapped += int(np.count_nonzero(off))
        prev = int(rel[-1])
        rel[:] = kk
    del rel, kk, off, bad
    same = _diff_where(ns, np.less_equal)
    if same.size:
        raise DataError(f"{rows.where(int(same[0]) + 1)}: the sampling is not a uniform grid: "
                        f"this time and the one before are less than the usual "
                        f"{interval / 1e9:g} s apart (they fall on one grid point): resample the "
                        "data to a uniform interval first (e.g. pandas resample().mean())")
    if snapped:
        rep["snapped_to_grid"] = snapped
    rep["sampling_s"] = interval / 1e9
    return ns, interval


def _unit(vals, unit, q: Quantity, vname, rep) -> str:
    """The unit as given (warned about when the values look otherwise) or detected, on at
    most ~1 million evenly spaced values (memory)."""
    sub = vals[::max(1, vals.size // 1_000_000)]
    sub = sub[np.isfinite(sub)]
    u_det, why = q.detect(sub)
    if unit == "auto":
        if u_det is None:
            raise DataError(f"column {str(vname)!r}: cannot tell the unit ({why}): pass "
                            f"{q.unit_hint}")
        rep["unit"] = dict(unit=u_det, how="detected", why=why)
        return u_det
    rep["unit"] = dict(unit=unit, how="given")
    why_not = q.contradicts(unit, sub) if q.contradicts is not None else None
    if why_not:
        raise DataError(f"column {str(vname)!r}: unit={unit!r} is implausible for these values: "
                        f"{why_not}")
    if u_det is not None and u_det != unit:
        w = f"unit given as {unit!r}, but the values look like {u_det!r} ({why}): check unit="
        rep["unit"]["warning"] = w
        rep.setdefault("warnings", []).append(w)
    return unit


@dataclass(frozen=True)
class _Clock:
    """Time of grid index k: from the first time [ns] and the interval [ns]."""

    t_first: int
    interval_ns: int
    relative: bool
    shift_pos: Any = None
    shift_cum: Any = None

    def index(self, k) -> int:
        """The true grid index of compact index k (long gaps were shortened in the grid)."""
        k = int(k)
        if self.shift_pos is None or not len(self.shift_pos):
            return k
        j = int(np.searchsorted(self.shift_pos, k, side="right"))
        return k + (int(self.shift_cum[j - 1]) if j else 0)

    def ns(self, k) -> int:
        return self.t_first + self.index(k) * self.interval_ns

    def text(self, k) -> str:
        return _fmt_ns(self.ns(k), self.relative)

    def stamp(self, k) -> Optional[pd.Timestamp]:
        return None if self.relative else pd.Timestamp(self.ns(k), unit="ns", tz="UTC")


def _convert(rows: _Rows, k, unit, band, q: Quantity, vname, at: _Clock, rep) -> np.ndarray:
    """Values in the converted unit; spikes outside ``band`` taken out (NaN), or refused
    when they are too many; then the quantity's plausibility check on the rest."""
    vals = rows.vals
    fin = np.isfinite(vals)
    hz = q.convert(vals, unit)
    lab = q.label
    spikes = {"count": 0, f"band_{lab.lower()}": None if band is None else list(band)}
    if band is not None:
        out = fin & ((hz < band[0]) | (hz > band[1]))
        n_out = int(out.sum())
        if n_out:
            frac = n_out / max(int(fin.sum()), 1)
            j = int(np.flatnonzero(out)[0])
            if (frac > MAX_SPIKE_FRACTION and n_out > 3) or frac > 0.5:
                med = float(np.median(hz[fin]))
                why = ""
                try:
                    if q.check is not None:
                        q.check(unit, hz, vals, vname, rows.where)
                except DataError as e:      # the quantity's reading of why: the unit
                    why = f" ({str(e).split('): ', 1)[-1]})"
                raise DataError(
                    f"{n_out} values ({frac:.1%}) are outside the plausible band "
                    f"{band[0]:g}..{band[1]:g} {lab} (first at {rows.where(j)}: {hz[j]:.6g} {lab} "
                    f"as unit={unit!r}; median {med:.6g} {lab}): the unit is wrong (pass "
                    f"{q.unit_hint}) or the file is broken; widen the band (spike_band_hz=) if "
                    f"such values are real{why}")
            idx = np.flatnonzero(out)
            spikes.update({"count": n_out, "listed": [
                {"time": at.text(k[i]), "where": rows.where(i),
                 f"value_{lab.lower()}": float(hz[i])} for i in idx[:MAX_LISTED]],
                "rule": "taken out and treated as missing (interpolated or a gap)"})
            hz[out] = np.nan
        del out
    rep["spikes"] = spikes
    if q.check is not None:
        q.check(unit, hz, vals, vname, rows.where)
    return hz


def _gaps(hz, k, interval_s, rules: Rules, at: _Clock, rep) -> tuple[np.ndarray, list]:
    """The values on the grid, gaps interpolated; the (start, end) grid indices of the
    segments that the long gaps leave (one when none splits)."""
    n = int(k[-1]) + 1
    grid = np.full(n, np.nan)
    grid[k] = hz
    g0, gl = runs(np.isnan(grid))
    gl_true = np.array([at.index(s + L) - at.index(s) for s, L in zip(g0, gl)], np.int64) \
        if at.shift_pos is not None and len(at.shift_pos) else gl
    gap_s = gl_true * interval_s
    max_gap_s, rule = float(rules.max_gap_s), rules.long_gaps
    long_ = gap_s > max_gap_s + 1e-9
    if long_.any() and rule == "refuse":
        j = int(np.flatnonzero(long_)[0])
        more = int(long_.sum()) - 1
        raise DataError(
            f"a gap of {gap_s[j]:g} s at {at.text(g0[j])} is longer than max_gap_s={max_gap_s:g} s"
            + (f" ({more} more such gaps, the longest {gap_s.max():g} s)" if more else "")
            + f": pass max_gap_s={math.ceil(gap_s.max()):g} (or more) to interpolate it, "
              "long_gaps='interpolate' (allow_long_gaps=True, --allow-long-gaps) to interpolate "
              "every gap, long_gaps='split' to simulate the parts separately, or start=/end= "
              "for a period without it")
    listed = [dict(start=at.text(s), length_s=float(L)) for s, L in zip(g0[:MAX_LISTED],
                                                                        gap_s[:MAX_LISTED])]
    if rule != "refuse":               # refused or not, every gap listed was interpolated
        for d, lg in zip(listed, long_[:MAX_LISTED]):
            d["action"] = "split" if (lg and rule == "split") else "interpolated"
    split = long_ & (rule == "split")
    for s, L in zip(g0[~split], gl[~split]):      # linear between the neighbours
        s, L = int(s), int(L)
        left = grid[s - 1] if s > 0 else grid[s + L]
        right = grid[s + L] if s + L < n else left
        grid[s:s + L] = left + (right - left) * (np.arange(1, L + 1) / (L + 1))
    rep["gaps"] = dict(count=int(gl.size), missing_samples=int(gl_true.sum()),
                       longest_s=float(gap_s.max()) if gap_s.size else 0.0,
                       max_gap_s=max_gap_s, interpolated="linear", long_gaps=rule,
                       split=int(split.sum()), listed=listed,
                       listed_all=bool(gl.size <= MAX_LISTED))
    if long_.any() and rule == "interpolate":
        rep["warnings"] = rep.get("warnings", []) + [
            f"gap of {gap_s[j]:g} s at {at.text(g0[j])} is longer than max_gap_s="
            f"{max_gap_s:g} s and was linearly interpolated (long_gaps='interpolate'): the "
            "governor sees a ramp there" for j in np.flatnonzero(long_)[:MAX_LISTED]]
    bounds, cur = [], 0
    for s, L in zip(g0[split], gl[split]):
        bounds.append((cur, int(s)))
        cur = int(s + L)
    bounds.append((cur, n))
    return grid, [(a, b) for a, b in bounds if b > a]


MAX_GRID_FACTOR = 4
"""A grid with more than this many times the rows (and more than :data:`MAX_GRID` samples)
is a record whose gaps would be interpolated over more samples than it holds."""
MAX_GRID = 50_000_000


def _compress_long_gaps(k, interval_s, rules: Rules):
    """Long gaps that split the record are shortened in the grid (to just over max_gap_s),
    so that a gap of years costs no memory; returns the compact indices and the table
    (positions, cumulative shifts) that gives the true index. A grid that would still hold
    far more samples than rows (long gaps interpolated) is refused."""
    keep = int(math.floor(rules.max_gap_s / interval_s)) + 2   # NaN samples: still long
    d = np.diff(k)
    pos = np.flatnonzero(d - 1 > keep)
    if pos.size and rules.long_gaps == "split":
        excess = d[pos] - 1 - keep
        k = k.copy()
        cum = np.cumsum(excess)
        shift = np.zeros(k.size, np.int64)
        shift[pos + 1] = excess
        k -= np.cumsum(shift)
        return k, k[pos + 1], cum
    n = int(k[-1]) + 1
    if n > MAX_GRID and n > MAX_GRID_FACTOR * k.size:
        raise DataError(f"the record spans {n} samples of {interval_s:g} s but holds only "
                        f"{k.size} rows: its gaps (the longest {float(d.max() - 1) * interval_s:g} "
                        "s) would be interpolated over more samples than it holds; let long gaps "
                        "split the record (without allow_long_gaps=True), lower max_gap_s=, or "
                        "choose a "
                        "period (start=/end=)")
    return k, None, None


def _segments(grid, bounds, interval_s, resample, at: _Clock, rep) -> list:
    """[(values, interval_s, start)] of each segment, resampled when asked; the resolution,
    resampling and segments into the report."""
    step = _resample_step(resample, interval_s)
    rep["interval_s"] = interval_s if step is None else step
    rep["effective_resolution_s"] = pooled_resolution_s([grid[a:b] for a, b in bounds],
                                                        interval_s)
    rep["effective_resolution_note"] = resolution_note(rep["effective_resolution_s"], interval_s)
    if step is not None and step != interval_s:
        rep["resampled"] = dict(from_s=interval_s, to_s=step, method=(
            "anti-aliased: scipy.signal.resample_poly (Kaiser-windowed FIR low-pass at the new "
            "Nyquist frequency, zero phase, line padding at the ends), each segment started on "
            "a whole multiple of the new step"))
    else:
        step = None
    seg_recs = []
    for a, b in bounds:
        x, t0, iv = grid[a:b], at.stamp(a), interval_s
        if step is not None:
            x, t0, iv = _resample(x, interval_s, step, at.ns(a), at.relative)
            if x is None:
                continue
        seg_recs.append((x, iv, t0))
    if not seg_recs:
        raise DataError("every segment is shorter than one resampled step: use resample=None "
                        "or a longer record")
    rep["samples"] = int(sum(x.size for x, _, _ in seg_recs))
    rep["start"] = None if seg_recs[0][2] is None else str(seg_recs[0][2])
    rep["segments"] = [dict(start=None if t is None else str(t), samples=int(x.size),
                            duration_s=float((x.size - 1) * iv))    # first to last sample
                       for x, iv, t in seg_recs[:MAX_LISTED]]
    rep["segment_count"] = len(seg_recs)
    return seg_recs


# ============================================================================ helpers
def _source_text(source, members, layout) -> str:
    if isinstance(source, (list, tuple)):
        s = f"{len(source)} files ({Path(str(source[0])).name} ...)"
    else:
        s = Path(str(source)).name
    return f"measured ({layout}): {s}" + (f", {len(members)} files" if len(members) > 1 and
                                          not isinstance(source, (list, tuple)) else "")


def _diff_where(x: np.ndarray, op) -> np.ndarray:
    """Indices i where op(x[i + 1] - x[i], 0), computed in chunks (memory)."""
    out = []
    for c0 in range(0, max(x.size - 1, 0), CHUNK):
        e = min(c0 + CHUNK, x.size - 1)
        out.append(np.flatnonzero(op(x[c0 + 1:e + 1] - x[c0:e], 0)) + c0)
    return np.concatenate(out) if out else np.zeros(0, np.int64)


def _median_step_ns(ns: np.ndarray) -> int:
    """The sampling interval [ns]: the most common time step (over the first 200,000 steps,
    rounded to 1/1000 of their median so that jitter does not matter; the smallest of equally
    common ones, so that a short file with gaps still gives its true step)."""
    if ns.size < 2:
        return 0
    d = np.diff(ns[: 200_001])
    d = d[d > 0]
    if not d.size:
        return 0
    q = max(1, int(np.median(d)) // 1000)
    r = (d + q // 2) // q
    u, c = np.unique(r, return_counts=True)
    best = u[c == c.max()].min()
    return int(np.median(d[r == best]))


def _fmt_ns(t, relative: bool) -> str:
    if relative:
        return f"{int(t) / 1e9:g} s"
    return str(pd.Timestamp(int(t), unit="ns", tz="UTC"))


def _bound(t, t0_ns: int, relative: bool, what: str) -> float:
    sec = as_seconds(t)
    if sec is not None:
        return t0_ns + sec * 1e9
    if relative:
        raise DataError(f"{what}={t!r} is a timestamp but the file's times are relative: give "
                        "seconds from the start instead")
    return float(parse_bound(t, what).value)


def _resample_step(resample, interval_s) -> Optional[float]:
    if resample is None or (isinstance(resample, str) and resample.lower() in ("none", "no")):
        return None
    if isinstance(resample, str) and resample.lower() == "auto":
        if interval_s < RESAMPLE_TO_S - 1e-12:
            r = RESAMPLE_TO_S / interval_s
            return RESAMPLE_TO_S if abs(r - round(r)) < 1e-6 else None
        return None
    step = float(resample)
    if not (step > 0):
        raise DataError(f"resample={resample!r} must be 'auto', 'none' or a step > 0 s")
    if step < interval_s - 1e-12:
        raise DataError(f"resample={step:g} s is shorter than the sampling {interval_s:g} s: "
                        "govjax only resamples to longer steps (the simulator interpolates "
                        "between samples itself)")
    return step


def _resample(x, interval_s, step, t0_ns, relative):
    """Anti-aliased decimation of one segment; aligns its start to a multiple of the step."""
    from scipy.signal import resample_poly

    fr = Fraction(step / interval_s).limit_denominator(1000)
    if abs(float(fr) - step / interval_s) > 1e-9:
        raise DataError(f"resample={step:g} s is not a rational multiple of the sampling "
                        f"{interval_s:g} s")
    up, down = fr.denominator, fr.numerator
    step_ns = int(round(step * 1e9))
    iv_ns = int(round(interval_s * 1e9))
    skip = 0
    if not relative:
        rem = (-int(t0_ns)) % step_ns
        if rem % iv_ns == 0:
            skip = rem // iv_ns
    x = x[skip:]
    if x.size < down:
        return None, None, None
    y = resample_poly(x, up, down, padtype="line")
    n_out = (x.size - 1) * up // down + 1
    y = y[:n_out]
    t = None if relative else pd.Timestamp(int(t0_ns + skip * iv_ns), unit="ns", tz="UTC")
    return y, t, step
