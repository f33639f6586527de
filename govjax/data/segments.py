"""Records split by long gaps: :class:`SegmentedRecord`.

A measured record whose gaps are longer than the reader's ``max_gap_s`` is never bridged:
:func:`govjax.data.readers.read_frequency` splits it into segments, each a uniform, NaN-free
:class:`~govjax.data.records.FrequencyRecord`, held together by a :class:`SegmentedRecord`.
Code that does not know about segments cannot use one by mistake: its ``hz`` / ``df`` raise a
:class:`~govjax.data.records.DataError` that says what to do instead. Every record has
``.segments`` (a plain record is its own single segment), so code that iterates over
``rec.segments`` works on both. Their simulation, segment by segment, is
``govjax.sim.study.Study``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import pandas as pd

from .records import DataError, FrequencyRecord


@dataclass(frozen=True, eq=False)
class SegmentedRecord:
    """Several :class:`FrequencyRecord` segments of one measured record, in time order, all
    with the same ``interval_s``, separated by gaps longer than the reader's limit.

    ``source`` and ``report`` describe the whole record (the report lists the gaps that split
    it); each segment has its own ``start`` and ``report``.
    """

    segments: tuple
    source: str = ""
    report: dict = field(default_factory=dict)

    def __post_init__(self):
        segs = tuple(self.segments)
        if not segs:
            raise DataError("a segmented record needs at least one segment")
        for s in segs:
            if not isinstance(s, FrequencyRecord):
                raise DataError(f"segments must be FrequencyRecord, got {type(s).__name__}")
        iv = {s.interval_s for s in segs}
        if len(iv) != 1:
            raise DataError(f"all segments need the same interval_s, got {sorted(iv)}")
        starts = [s.start for s in segs]
        if all(t is not None for t in starts):
            for a, b in zip(segs[:-1], segs[1:]):
                if b.start < a.end:
                    raise DataError(f"segments overlap or are out of order: one starting at "
                                    f"{b.start} begins before the previous one ends ({a.end})")
        object.__setattr__(self, "segments", segs)

    # --- what a FrequencyRecord has too
    @property
    def interval_s(self) -> float:
        return self.segments[0].interval_s

    @property
    def start(self) -> Optional[pd.Timestamp]:
        return self.segments[0].start

    @property
    def end(self) -> Optional[pd.Timestamp]:
        return self.segments[-1].end

    @property
    def n(self) -> int:
        """Samples in all segments together (gaps excluded)."""
        return int(sum(s.n for s in self.segments))

    @property
    def duration_s(self) -> float:
        """From each segment's first sample to its last, summed [s] (gaps excluded): the time a
        simulation covers."""
        return float(sum(s.duration_s for s in self.segments))

    @property
    def span_s(self) -> Optional[float]:
        """From the first sample to the end of the last, gaps included [s] (None without
        timestamps)."""
        if self.start is None:
            return None
        return (self.end - self.start).total_seconds()

    def _refuse(self, what):
        raise DataError(
            f"this record has {len(self.segments)} segments separated by gaps longer than the "
            f"reader's limit (see .report['gaps']); {what} of one array would bridge them "
            "silently: simulate it with govjax.Study(record) (each segment apart), or iterate over "
            "record.segments (or read with a larger max_gap_s / long_gaps='interpolate')")

    @property
    def hz(self):
        self._refuse("the frequency")

    @property
    def df(self):
        self._refuse("the deviation")

    def longest(self) -> FrequencyRecord:
        """The longest segment (the first of equal ones)."""
        return max(self.segments, key=lambda s: s.n)

    def slice(self, start=None, end=None):
        """The samples in [start, end) (timestamps, or seconds from the record's start, gaps
        counted): a FrequencyRecord when one segment remains, else a SegmentedRecord."""
        out = []
        t0 = self.start
        for s in self.segments:
            off = 0.0 if t0 is None or s.start is None else (s.start - t0).total_seconds()
            lo = _shift(start, off)
            hi = _shift(end, off)
            try:
                out.append(s.slice(lo, hi))
            except DataError:
                continue
        if not out:
            raise DataError(f"the slice start={start!r}, end={end!r} holds no samples of any of "
                            f"the {len(self.segments)} segments (from {self.start} to "
                            f"{self.end}): choose a period inside one")
        if len(out) == 1:
            return out[0]
        rep = dict(self.report)
        rep["slices"] = list(rep.get("slices", [])) + [dict(start=None if start is None else
                                                            str(start), end=None if end is None
                                                            else str(end))]
        return SegmentedRecord(tuple(out), self.source, rep)

    def __repr__(self) -> str:
        return (f"SegmentedRecord({len(self.segments)} segments, n={self.n}, "
                f"interval_s={self.interval_s:g}, start={self.start}, source={self.source!r})")


def _shift(t, off_s: float):
    """A bound given as seconds from the record's start, made relative to a segment."""
    if t is None:
        return None
    if isinstance(t, (int, float, np.integer, np.floating)) and not isinstance(t, bool):
        return float(t) - off_s
    if isinstance(t, str):
        try:
            return float(t) - off_s
        except ValueError:
            return t
    return t


def segments_of(rec) -> tuple:
    """The segments of any record (a FrequencyRecord is its own single segment)."""
    if isinstance(rec, SegmentedRecord):
        return rec.segments
    if isinstance(rec, FrequencyRecord):
        return (rec,)
    if isinstance(rec, (list, tuple)):
        return tuple(rec)
    raise DataError(f"expected a FrequencyRecord or SegmentedRecord, got {type(rec).__name__}")
