"""Records split by long gaps (:class:`govjax.data.segments.SegmentedRecord`), simulated
segment by segment.

:func:`simulate_segments` simulates each segment from steady state (all states zero, as
:func:`govjax.sim.drivers.simulate` does for a whole record) and merges the indicators:
movement distance, amount and raw distance are summed; the frequency moments (count, mean,
standard deviation) of the closed loop and of the measured input are merged exactly, each
segment weighted by its number of statistics samples. Segments shorter than
``min_segment_s`` are left out and listed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from .._json import jsonable
from ..data.records import DataError
from ..data.segments import inputs_for_scan, segments_of
from ..model.governor import GovernorParams
from ..model.numerics import Numerics
from .indicators import merge_mean_std
from .drivers import SimResult, result_dict, simulate
from ..defaults import MIN_SEGMENT_S



@dataclass
class SegmentsResult:
    """Merged indicators of a record simulated segment by segment.

    ``total`` is a :class:`govjax.sim.drivers.SimResult` (sums and merged moments; its
    ``duration_s`` is the simulated time, gaps excluded); ``segments`` one dict per
    simulated segment (its start, length and indicators); ``skipped`` the segments left
    out (too short)."""

    total: object
    segments: list
    skipped: list

    def as_dict(self) -> dict:
        d = result_dict(self.total)
        d["segments"] = dict(simulated=len(self.segments), skipped=len(self.skipped),
                             merge="distance, amount, raw distance and minutes outside the band "
                                   "summed; frequency mean "
                                   "and std merged from each segment's count, mean and std; "
                                   "each segment simulated from steady state",
                             per_segment=self.segments, skipped_segments=self.skipped)
        return jsonable(d)


def merge_results(results: Sequence, counts: Sequence[float]):
    """One SimResult from several, with ``counts[i]`` statistics samples in ``results[i]``."""
    if not results:
        raise DataError("no segment was simulated: all are shorter than min_segment_s")
    add = lambda k: float(sum(getattr(r, k) for r in results))  # noqa: E731
    # frequency offsets are 50 - mean (i.e. -mean of the deviation): merge the means
    _, m_cl, s_cl = merge_mean_std([(c, -r.freq_mean_offset_hz, r.freq_std_hz)
                                    for r, c in zip(results, counts)])
    _, m_me, s_me = merge_mean_std([(c, -r.measured_mean_offset_hz, r.measured_std_hz)
                                    for r, c in zip(results, counts)])
    # minutes outside the band and the damage proxy are sums over the segments too (NaN where
    # a segment did not count them)
    return SimResult(add("distance_pu"), add("movements"), add("raw_distance_pu"),
                     -m_cl, s_cl, -m_me, s_me, add("duration_s"),
                     add("freq_minutes_outside_band"), add("measured_minutes_outside_band"),
                     add("damage_proxy"))


def simulate_segments(rec, params=None, *, interp: str = "auto", numerics=None,
                      min_segment_s: float = MIN_SEGMENT_S, progress: bool = False,
                      inputs=None, reference: GovernorParams = GovernorParams(),
                      **kw) -> SegmentsResult:
    """Simulate every segment of ``rec`` (a :class:`SegmentedRecord`, a FrequencyRecord or a
    list of them) from steady state and merge the indicators (see the module docstring).

    ``interp``: the input between samples (:func:`inputs_for_scan`; decided once for the
    record); ``numerics``: :class:`govjax.model.numerics.Numerics` (its ``input_interp`` is
    replaced by the scan interpolation that ``interp`` calls for); ``inputs``: precomputed
    (dfs, scan_interp) from :func:`inputs_for_scan` to skip that step; ``kw`` go to
    :func:`govjax.sim.drivers.simulate` (mech, grid, mode, temperature, open_loop,
    closed_loop); ``reference``: the settings in service (the grid inverse's reference governor).
    """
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
                          min_segment_s, progress, dict(kw, reference=reference))


def simulate_dfs(dfs: Sequence, params=None, *, interval_s: float = 1.0, numerics=None,
                 min_segment_s: float = MIN_SEGMENT_S, progress: bool = False,
                 reference: GovernorParams = GovernorParams(), **kw) -> SegmentsResult:
    """:func:`simulate_segments` for inputs already prepared: one df [pu] array per segment,
    all sampled every ``interval_s``; ``numerics.input_interp`` is used as given."""
    params = GovernorParams() if params is None else params
    numerics = Numerics() if numerics is None else numerics
    infos = [dict(index=i, samples=int(np.size(df)), duration_s=(np.size(df) - 1) * interval_s)
             for i, df in enumerate(dfs)]
    return _simulate_list([(inf, df, interval_s) for inf, df in zip(infos, dfs)], params,
                          numerics, min_segment_s, progress, dict(kw, reference=reference))


def _simulate_list(items, params, nu, min_segment_s, progress, kw) -> SegmentsResult:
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
