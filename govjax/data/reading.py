"""How a record is read between its samples: decided once, on the measured samples.

Much published 1 s frequency data is a staircase: sampled every ~10 s and held, though stamped
every second. A governor driven by it would see steps that the grid never made, so such data is
read *between change points* (linear from each new value to the next); data that changes about
every sample is read *linearly* between samples; ``hold`` holds each sample over its interval.

:func:`decide` makes that choice once for a whole record (every segment of a record split by
long gaps gets the same reading) and returns a :class:`Reading`; every command, report and
library entry reads its record through one. ``auto`` decides on the *measured* samples alone:
the ramps that ``long_gaps='interpolate'`` put into long gaps change every sample, and would
otherwise switch a staircase record to linear.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..defaults import INPUT_INTERPS
from .records import (DataError, change_point_interpolate, effective_resolution_s,
                      pooled_resolution_s)

STAIRCASE_FACTOR = 3
"""``auto`` reads between change points when the values change only every this many sampling
intervals or more (a staircase), else linearly."""


@dataclass(frozen=True)
class Reading:
    """The reading of one record (:func:`decide`)."""

    requested: str
    """What was asked: ``auto``, ``hold``, ``linear`` or ``change-point``."""
    used: str
    """What the record gets: ``hold``, ``linear`` or ``change-point``."""
    why: str
    """In words, what was used and why (every result's ``input_interp_used``)."""
    effective_resolution_s: float = math.nan
    """Median time between value changes of the measured samples [s] (NaN: not looked at,
    inf: the values never change)."""
    bridged_gaps: tuple = ()
    """(start, length_s) of the long gaps the reader interpolated (``long_gaps='interpolate'``),
    left out of the decision."""

    @property
    def scan(self) -> str:
        """What the scan does between its input samples: ``hold``, or ``linear`` (also after a
        change-point interpolation, which is done on the samples first)."""
        return "hold" if self.used == "hold" else "linear"

    def input_of(self, segment) -> np.ndarray:
        """The scan's input for one segment (a FrequencyRecord): df = (f - 50) / 50 [pu],
        interpolated between change points when the reading says so."""
        df = segment.df
        return change_point_interpolate(df) if self.used == "change-point" else df

    def as_dict(self) -> dict:
        """The reading as a result's JSON has it: ``requested``, ``used``, ``scan_interp``
        (``scan``) and ``why``; ``effective_resolution_s`` [s] where it was measured (finite),
        and ``long_gaps_interpolated`` where the reader bridged long gaps."""
        d = dict(requested=self.requested, used=self.used, scan_interp=self.scan, why=self.why)
        if math.isfinite(self.effective_resolution_s):
            d["effective_resolution_s"] = self.effective_resolution_s
        if self.bridged_gaps:
            d["long_gaps_interpolated"] = [dict(start=s, length_s=n) for s, n in self.bridged_gaps]
        return d


def bridged_gaps(record) -> tuple:
    """The gaps longer than the reader's ``max_gap_s`` that it interpolated
    (``long_gaps='interpolate'``), from the record's report: ((start, length_s), ...)."""
    g = record.report.get("gaps", {}) if isinstance(getattr(record, "report", None), dict) else {}
    if g.get("long_gaps") != "interpolate":
        return ()
    limit = g.get("max_gap_s", math.inf)
    return tuple((d["start"], float(d["length_s"])) for d in g.get("listed", [])
                 if d.get("action") == "interpolated" and d["length_s"] > limit + 1e-9)


def _gap_index(seg, start: str):
    """Sample index of a gap start as the report writes it (a timestamp, or 'X s')."""
    try:
        if str(start).endswith(" s") and seg.start is None:
            return int(round(float(start[:-2]) / seg.interval_s))
        import pandas as pd

        return int(round((pd.Timestamp(start) - seg.start).total_seconds() / seg.interval_s))
    except (ValueError, TypeError):
        return None


def _measured_pieces(segments, bridged) -> list:
    """The segments' samples with the bridged gaps' interpolated stretches cut out."""
    pieces = []
    for s in segments:
        keep = np.ones(s.n, bool)
        for start, length_s in bridged:
            i0 = _gap_index(s, start)
            if i0 is not None:
                keep[max(i0, 0):max(i0 + int(round(length_s / s.interval_s)), 0)] = False
        edges = np.flatnonzero(np.diff(np.concatenate([[0], keep.astype(int), [0]])))
        pieces += [s.hz[a:b] for a, b in zip(edges[::2], edges[1::2])]
    return pieces


def decide(record, interp: str = "auto") -> Reading:
    """The reading of ``record`` (a FrequencyRecord, a SegmentedRecord or a list of records)
    for the requested ``interp`` (:data:`govjax.defaults.INPUT_INTERPS`).

    ``hold`` / ``linear``: as asked. ``change-point``: linear between change points.
    ``auto``: change-point when the measured values change only every
    ``STAIRCASE_FACTOR`` sampling intervals or more (pooled over the segments), else linear.
    """
    from .segments import segments_of

    if interp not in INPUT_INTERPS:
        raise DataError(f"interp={interp!r} is not known: use one of {INPUT_INTERPS}")
    segs = segments_of(record)
    bridged = bridged_gaps(record)
    if interp in ("hold", "linear"):
        return Reading(interp, interp, f"{interp} (as requested)", math.nan, bridged)
    iv = segs[0].interval_s
    if bridged:
        eff = pooled_resolution_s(_measured_pieces(segs, bridged), iv)
    elif len(segs) > 1:
        eff = pooled_resolution_s([s.hz for s in segs], iv)
    else:
        eff = effective_resolution_s(segs[0].hz, iv)
    note = (f"; decided on the measured samples, the {len(bridged)} long gap(s) that the reader "
            "interpolated left out" if bridged else "")
    if interp == "change-point":
        why = ("change-point (as requested; " + (f"values change every ~{eff:g} s" if
                                                  np.isfinite(eff) else "the values never change"))
        return Reading(interp, "change-point", why + ")", eff, bridged)
    if not np.isfinite(eff):
        return Reading(interp, "change-point",
                       f"change-point (auto: the values never change{note})", eff, bridged)
    if eff >= STAIRCASE_FACTOR * iv:
        return Reading(interp, "change-point",
                       f"change-point (auto: values change every ~{eff:g} s >= "
                       f"{STAIRCASE_FACTOR} x the {iv:g} s interval{note})", eff, bridged)
    return Reading(interp, "linear", f"linear (auto: values change every ~{eff:g} s, < "
                                     f"{STAIRCASE_FACTOR} x the {iv:g} s interval{note})",
                   eff, bridged)
