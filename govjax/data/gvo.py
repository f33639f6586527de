"""Reading a measured guide-vane opening (GVO) into a :class:`GVORecord`.

:func:`read_gvo` reads a plant's logged GVO through the frequency reader's pipeline
(:func:`govjax.data.readers.read_series`: any layout it reads, CSV, Parquet, folders,
archives; a time column and an opening column) in per unit of full stroke. Units: ``pu``
(0..1 of stroke), ``percent`` (0..100), or any unit with ``stroke=`` full stroke in it (e.g.
mm); ``auto`` takes percent when the values exceed 1.5, else pu (reported). Cleaning as for
frequency (order, duplicates, spikes outside -5..105 % of stroke, gaps interpolated up to
``max_gap_s``, longer ones split). The movement indicators and the comparison with a
simulation are :mod:`govjax.analysis.gvo`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import pandas as pd

from .._json import jsonable
from .readers import header_names, read_series
from .records import DataError, UniformSeries, _check_interval, _checked_samples, utc
from .units import Quantity
from ..defaults import GVO_MAX_GAP_S, GVO_UNITS

GVO_BAND_PU = (-0.05, 1.05)
"""Plausible band of an absolute opening [pu of stroke]; outside, a sample is a spike."""
GVO_NAMES = ("gvo", "guide_vane", "guidevane", "opening", "gv", "servo", "stroke", "wicket",
             "position")


# ============================================================================ the record
@dataclass(frozen=True, eq=False)
class GVORecord(UniformSeries):
    """Guide-vane opening [pu of stroke] on a uniform grid: ``y`` (no NaN), one sample every
    ``interval_s`` from ``start`` (UTC, or None); ``segments`` when long gaps split it.
    ``duration_s`` (first to last sample), ``span_s``, ``end`` and ``time_s`` as every record
    has them (:class:`~govjax.data.records.UniformSeries`)."""

    y: np.ndarray
    interval_s: float
    start: Optional[pd.Timestamp] = None
    source: str = ""
    report: dict = field(default_factory=dict)
    segments: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "y", _checked_samples(
            self.y, "GVO record", "NaN are gaps: read it with read_gvo"))
        object.__setattr__(self, "interval_s", _check_interval(self.interval_s))
        if self.start is not None:
            object.__setattr__(self, "start", utc(self.start))

    def _values(self) -> np.ndarray:
        return self.y


def _detect_gvo(v: np.ndarray):
    p99 = float(np.percentile(np.abs(v), 99)) if v.size else 0.0
    if p99 > 1.5:
        return "percent", f"99 % of |values| <= {p99:.3g} (> 1.5): percent of stroke"
    return "pu", f"99 % of |values| <= {p99:.3g} (<= 1.5): per unit of stroke"


def _quantity(stroke: Optional[float]) -> Quantity:
    def convert(v, unit):
        if stroke is not None:
            return v / stroke
        return v / 100.0 if unit == "percent" else v

    hint = "unit='pu' or unit='percent', or stroke= (full stroke) for other units"
    return Quantity("GVO", "pu", _detect_gvo, convert, hint)


def _says_frequency(name) -> bool:
    n = str(name).strip().lower().replace(" ", "_").replace("-", "_")
    return "freq" in n or n in ("hz", "f_hz", "f", "df", "df_hz", "df_mhz", "deviation_hz",
                                "deviation_mhz", "mhz")


def _not_frequency(segs, rep: dict, column, src: str) -> None:
    """Refuse a GVO read from a column whose name says frequency (unless it was chosen by
    name), and warn when an opening in percent lies where a frequency in Hz would."""
    name = rep.get("columns", {}).get("frequency")
    if column is None and _says_frequency(name):
        f = (rep.get("files") or [src])[0]
        raise DataError(f"{f} looks like a frequency record (its column {name!r} is named as "
                        "a grid frequency), not a guide-vane opening: give the file of the opening here (the frequency "
                        "is given as the frequency data), or pass column= if that column "
                        "really is an opening")
    v = np.concatenate([x for x, _, _ in segs])
    if rep.get("unit", {}).get("unit") == "percent" and 49.0 <= float(np.median(v)) * 100 <= 51.0:
        w = (f"the column {name!r} was read as an opening in percent of stroke (median "
             f"{float(np.median(v)) * 100:.3f} %); values so near 50 that vary so little (std "
             f"{float(np.std(v)) * 100:.3g} %) also look like a grid frequency in Hz: check "
             "that this is the guide-vane opening file")
        rep.setdefault("warnings", []).append(w)


def _check_reader_keywords(kw: dict) -> None:
    """TypeError for a keyword that ``read_series`` does not take (before any file is read)."""
    import inspect

    known = set(inspect.signature(read_series).parameters) - {"source", "quantity"}
    bad = sorted(set(kw) - known)
    if bad:
        raise TypeError(f"read_gvo() got unexpected keyword argument(s) {bad}; the reader "
                        f"takes {sorted(known)}")


def read_gvo(source, *, column: Optional[str] = None, time_column: Optional[str] = None,
             unit: str = "auto", stroke: Optional[float] = None,
             max_gap_s: float = GVO_MAX_GAP_S,
             long_gaps: str = "split", band=GVO_BAND_PU, start=None, end=None,
             **kw) -> GVORecord:
    """Read a measured guide-vane opening (see the module docstring). ``column``: the GVO
    column (default: a name with gvo/opening/guide vane/servo/stroke..., else detected);
    ``stroke``: full stroke in the file's unit (values are divided by it). Long gaps split
    the record: ``GVORecord.segments`` holds the parts (the indicators are summed over
    them).

    ``source``: a file, folder, archive, glob pattern or list of files; ``time_column``: the
    time column (default: detected); ``unit``: ``auto``, ``pu`` or ``percent`` (ignored when
    ``stroke`` is given); ``max_gap_s``: gaps up to this [s] are interpolated (default 10 s);
    ``long_gaps``: what longer ones do, ``split`` (default), ``refuse`` or ``interpolate``;
    ``band``: (low, high) [pu of stroke] outside which a sample is a spike (default -0.05 to
    1.05); ``start`` / ``end``: keep [start, end) (timestamps, or seconds from the first
    time). ``kw``: the other keywords of :func:`govjax.data.readers.read_series` (``format``,
    ``tz``, ``duplicates``, ``order``, ``resample``, ``dayfirst``, ``date_format``); any other
    raises TypeError before a file is read."""
    _check_reader_keywords(kw)
    u = str(unit or "auto").lower()
    if stroke is not None:
        if not (stroke > 0):
            raise DataError(f"stroke={stroke} must be > 0 (full stroke in the file's unit)")
        u = f"stroke={stroke:g}"
    elif u not in GVO_UNITS:
        raise DataError(f"unit={unit!r} is not known for a GVO: use 'auto', 'pu' or 'percent' "
                        "(or stroke= for another unit)")
    if column is None:
        names = header_names(source)
        for key in GVO_NAMES:
            hits = [n for n in names if key in str(n).lower().replace(" ", "_")]
            if hits:
                column = hits[0]
                break
    q = _quantity(stroke)
    segs, rep, src = read_series(source, q, band=band, column=column, time_column=time_column,
                                 unit=u if stroke is None else "given", max_gap_s=max_gap_s,
                                 long_gaps=long_gaps, start=start, end=end, **kw)
    if stroke is not None:
        rep["unit"] = dict(unit=f"values / {stroke:g} (full stroke)", how="given")
    _not_frequency(segs, rep, column, src)
    rep = jsonable(rep)
    src = src.replace("measured (", "measured GVO (", 1)
    parts = tuple(GVORecord(x, iv, t, src, rep) for x, iv, t in segs)
    if len(parts) == 1:
        return parts[0]
    y = np.concatenate([p.y for p in parts])
    return GVORecord(y, parts[0].interval_s, parts[0].start, src, rep, parts)

