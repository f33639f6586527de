"""Records split by long gaps, and their simulation segment by segment.

A measured record whose gaps are longer than the reader's ``max_gap_s`` is never bridged:
:func:`govjax.readers.read_frequency` splits it into segments, each a uniform, NaN-free
:class:`~govjax.data.FrequencyRecord`, held together by a :class:`SegmentedRecord`. Code
that does not know about segments cannot use one by mistake: its ``hz`` / ``df`` raise a
:class:`~govjax.data.DataError` that says what to do instead. Every record has
``.segments`` (a plain record is its own single segment), so code that iterates over
``rec.segments`` works on both.

:func:`simulate_segments` simulates each segment from steady state (all states zero, as
:func:`govjax.simulator.simulate` does for a whole record) and merges the indicators:
movement distance, amount and raw distance are summed; the frequency moments (count, mean,
standard deviation) of the closed loop and of the measured input are merged exactly, each
segment weighted by its number of statistics samples. Segments shorter than
``min_segment_s`` are left out and listed.
"""

from __future__ import annotations

from .._json import jsonable

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np
import pandas as pd

from ..data.records import DataError, FrequencyRecord, effective_resolution_s

MIN_SEGMENT_S = 60.0
"""Segments shorter than this [s] are not simulated by default: the start from steady state
would dominate them (the PI integrator's time constant is Kp / Ki = 2.4 s, the grid's
M / D = 26 s)."""


# ============================================================================ the record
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
        """Time covered by samples [s], gaps excluded."""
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
            "silently: use govjax.segments.simulate_segments(record, ...) or iterate over "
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


def pooled_effective_resolution_s(rec) -> float:
    """Median time between value changes over all segments together [s]."""
    steps = []
    for s in segments_of(rec):
        ch = np.flatnonzero(np.diff(s.hz) != 0)
        if ch.size >= 2:
            steps.append(np.diff(ch))
    if not steps:
        return math.inf
    return float(np.median(np.concatenate(steps)) * segments_of(rec)[0].interval_s)


def inputs_for_scan(rec, interp: str = "auto"):
    """(list of df [pu] per segment, scan interpolation, what was used and why).

    Like :func:`govjax.data.input_for_scan`, but decided once for the whole record (from the
    effective resolution pooled over the segments), so that every segment gets the same
    treatment."""
    from ..data.records import INPUT_INTERPS, change_point_interpolate

    segs = segments_of(rec)
    if interp not in INPUT_INTERPS:
        raise DataError(f"interp={interp!r} is not known: use one of {INPUT_INTERPS}")
    iv = segs[0].interval_s
    if interp in ("hold", "linear"):
        return [s.df for s in segs], interp, f"{interp} (as requested)"
    eff = pooled_effective_resolution_s(rec) if len(segs) > 1 else effective_resolution_s(
        segs[0].hz, iv)
    if interp == "auto" and eff < 3 * iv:
        return [s.df for s in segs], "linear", (f"linear (auto: values change every ~{eff:g} s, "
                                                f"< 3 x the {iv:g} s interval)")
    why = (f"change-point (auto: values change every ~{eff:g} s >= 3 x the {iv:g} s interval)"
           if interp == "auto" else f"change-point (as requested; values change every ~{eff:g} s)")
    return [change_point_interpolate(s.df) for s in segs], "linear", why


# ============================================================================ simulation
@dataclass
class SegmentsResult:
    """Merged indicators of a record simulated segment by segment.

    ``total`` is a :class:`govjax.simulator.SimResult` (sums and merged moments; its
    ``duration_s`` is the simulated time, gaps excluded); ``segments`` one dict per
    simulated segment (its start, length and indicators); ``skipped`` the segments left
    out (too short)."""

    total: object
    segments: list
    skipped: list

    def as_dict(self) -> dict:
        from ..sim.scan import result_dict

        d = result_dict(self.total)
        d["segments"] = dict(simulated=len(self.segments), skipped=len(self.skipped),
                             merge="distance, amount and raw distance summed; frequency mean "
                                   "and std merged from each segment's count, mean and std; "
                                   "each segment simulated from steady state",
                             per_segment=self.segments, skipped_segments=self.skipped)
        return jsonable(d)


def merge_moments(parts: Sequence[tuple]) -> tuple:
    """(count, mean, std) of the union of samples from [(count, mean, std), ...]
    (population std)."""
    n = float(sum(p[0] for p in parts))
    if n <= 0:
        return 0.0, math.nan, math.nan
    mean = sum(p[0] * p[1] for p in parts) / n
    m2 = sum(p[0] * (p[2] ** 2 + (p[1] - mean) ** 2) for p in parts) / n
    return n, float(mean), float(math.sqrt(max(m2, 0.0)))


def merge_results(results: Sequence, counts: Sequence[float]):
    """One SimResult from several, with ``counts[i]`` statistics samples in ``results[i]``."""
    from ..sim.scan import SimResult

    if not results:
        raise DataError("no segment was simulated: all are shorter than min_segment_s")
    add = lambda k: float(sum(getattr(r, k) for r in results))  # noqa: E731
    # frequency offsets are 50 - mean (i.e. -mean of the deviation): merge the means
    _, m_cl, s_cl = merge_moments([(c, -r.freq_mean_offset_hz, r.freq_std_hz)
                                   for r, c in zip(results, counts)])
    _, m_me, s_me = merge_moments([(c, -r.measured_mean_offset_hz, r.measured_std_hz)
                                   for r, c in zip(results, counts)])
    return SimResult(add("distance_pu"), add("movements"), add("raw_distance_pu"),
                     -m_cl, s_cl, -m_me, s_me, add("duration_s"))


def simulate_segments(rec, params=None, *, interp: str = "auto", numerics=None,
                      min_segment_s: float = MIN_SEGMENT_S, progress: bool = False,
                      inputs=None, **kw) -> SegmentsResult:
    """Simulate every segment of ``rec`` (a :class:`SegmentedRecord`, a FrequencyRecord or a
    list of them) from steady state and merge the indicators (see the module docstring).

    ``interp``: the input between samples (:func:`inputs_for_scan`; decided once for the
    record); ``numerics``: :class:`govjax.simulator.Numerics` (its ``input_interp`` is
    replaced by the scan interpolation that ``interp`` calls for); ``inputs``: precomputed
    (dfs, scan_interp) from :func:`inputs_for_scan` to skip that step; ``kw`` go to
    :func:`govjax.simulator.simulate` (mech, grid, mode, temperature, open_loop,
    closed_loop).
    """
    from dataclasses import replace

    from ..model.governor import GovernorParams
    from ..sim.scan import Numerics

    segs = segments_of(rec)
    params = GovernorParams() if params is None else params
    numerics = Numerics() if numerics is None else numerics
    if inputs is None:
        dfs, scan_interp, _ = inputs_for_scan(segs, interp)
    else:
        dfs, scan_interp = inputs
    nu = replace(numerics, input_interp=scan_interp)
    infos = [dict(index=i, start=None if s.start is None else str(s.start), samples=s.n,
                  duration_s=(s.n - 1) * s.interval_s) for i, s in enumerate(segs)]
    return _simulate_list(list(zip(infos, dfs, [s.interval_s for s in segs])), params, nu,
                          min_segment_s, progress, kw)


def simulate_dfs(dfs: Sequence, params=None, *, interval_s: float = 1.0, numerics=None,
                 min_segment_s: float = MIN_SEGMENT_S, progress: bool = False,
                 **kw) -> SegmentsResult:
    """:func:`simulate_segments` for inputs already prepared: one df [pu] array per segment,
    all sampled every ``interval_s``; ``numerics.input_interp`` is used as given."""
    from ..model.governor import GovernorParams
    from ..sim.scan import Numerics

    params = GovernorParams() if params is None else params
    numerics = Numerics() if numerics is None else numerics
    infos = [dict(index=i, samples=int(np.size(df)), duration_s=(np.size(df) - 1) * interval_s)
             for i, df in enumerate(dfs)]
    return _simulate_list([(inf, df, interval_s) for inf, df in zip(infos, dfs)], params,
                          numerics, min_segment_s, progress, kw)


def _simulate_list(items, params, nu, min_segment_s, progress, kw) -> SegmentsResult:
    from ..sim.scan import result_dict, simulate

    todo, skipped = [], []
    for info, df, iv in items:
        if info["duration_s"] < min_segment_s or np.size(df) < 2:
            skipped.append(dict(info, why=f"shorter than min_segment_s={min_segment_s:g} s"))
        else:
            todo.append((info, df, iv))
    it = todo
    if progress and len(todo) > 1:
        from tqdm.auto import tqdm

        it = tqdm(todo, desc="segments", unit="segment", leave=False)
    results, counts, per = [], [], []
    for info, df, iv in it:
        r = simulate(df, params, interval_s=iv, numerics=nu,
                     progress=progress and len(todo) == 1, **kw)
        results.append(r)
        counts.append(float(np.size(df) - 1))   # statistics are taken at each interval's start
        per.append(dict(info, **result_dict(r)))
    return SegmentsResult(merge_results(results, counts), per, skipped)
