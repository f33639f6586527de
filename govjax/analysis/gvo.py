"""Measured guide-vane opening (GVO): movement indicators and comparison with a simulation.

- The record and its reader, :class:`GVORecord` and :func:`read_gvo`, are
  :mod:`govjax.data.gvo` (re-imported here).
- :func:`movement_runs`, :func:`movements`, :func:`threshold_sweep`: the movement distance and
  amount of docs/model.md (a movement is a run of samples moving one way without stopping; one
  shorter than the threshold is noise, left out of both), vectorised, equal to
  :func:`govjax.sim.indicators.movements_numpy`; the sweep over thresholds is paper Figure 5.
  The indicators depend on the sampling step: every result says which.
- :func:`compare` simulates the governor driven by the measured frequency over the interval
  of a measured GVO and puts them side by side (paper Figure 4). The simulated GVO is a
  deviation from the operating point, the measured one an absolute opening: both are shown
  and compared as deviations from their own mean over the interval.
"""

from __future__ import annotations

from .._json import jsonable

import math
from typing import Sequence

import numpy as np
import pandas as pd

from ..data.gvo import GVORecord
from ..data.records import DataError, FrequencyRecord, input_for_scan
from ..sim.indicators import STOP_TOL
from ..defaults import PAPER_THRESHOLD_PU as PAPER_THRESHOLD

DEFAULT_THRESHOLDS = tuple([0.0] + list(np.round(np.geomspace(1e-6, 1e-2, 25), 12)))


# ============================================================================ indicators
def movement_runs(y, stop_tol: float = STOP_TOL) -> np.ndarray:
    """Distances [pu] of the movements of a sampled GVO: maximal runs of steps that move one
    way without stopping (|dy| <= stop_tol is a stop)."""
    y = np.asarray(y, np.float64)
    if y.size < 2:
        return np.zeros(0)
    dy = np.diff(y)
    ady = np.abs(dy)
    s = np.where(ady > stop_tol, np.sign(dy), 0.0)
    chg = np.empty(s.size, bool)
    chg[0] = True
    chg[1:] = s[1:] != s[:-1]
    starts = np.flatnonzero(chg)
    sums = np.add.reduceat(np.where(s != 0, ady, 0.0), starts)
    return sums[s[starts] != 0]


def _runs_of(y_or_rec, stop_tol):
    if isinstance(y_or_rec, GVORecord):
        parts = y_or_rec.segments or (y_or_rec,)
        return np.concatenate([movement_runs(p.y, stop_tol) for p in parts])
    return movement_runs(y_or_rec, stop_tol)


def movements(y, threshold: float = 0.0, stop_tol: float = STOP_TOL) -> tuple[int, float]:
    """(amount, distance [pu]) with movements shorter than ``threshold`` left out of both
    (as :func:`govjax.sim.indicators.movements_numpy`). ``y``: an array or a GVORecord (summed over
    its segments)."""
    runs = _runs_of(y, stop_tol)
    keep = runs >= threshold
    return int(keep.sum()), float(runs[keep].sum())


def threshold_sweep(y, thresholds: Sequence[float] = DEFAULT_THRESHOLDS,
                    stop_tol: float = STOP_TOL) -> dict:
    """Movement amount and distance for each threshold (paper Figure 5)."""
    runs = np.sort(_runs_of(y, stop_tol))
    csum = np.concatenate([[0.0], np.cumsum(runs)])
    th = np.asarray(sorted(float(t) for t in thresholds), np.float64)
    if th.size == 0 or th[0] < 0:
        raise DataError("thresholds must be a non-empty list of values >= 0 pu")
    first = np.searchsorted(runs, th, side="left")      # runs >= threshold start here
    amount = runs.size - first
    distance = csum[-1] - csum[first]
    return dict(threshold_pu=th.tolist(), amount=amount.astype(int).tolist(),
                distance_pu=distance.tolist(), movements_without_threshold=int(runs.size),
                raw_distance_pu=float(csum[-1]))


def gvo_summary(rec: GVORecord, thresholds=DEFAULT_THRESHOLDS) -> dict:
    sw = threshold_sweep(rec, thresholds)
    a, d = movements(rec, PAPER_THRESHOLD)
    parts = rec.segments or (rec,)
    return jsonable(dict(
        source=rec.source, start=None if rec.start is None else str(rec.start),
        sampling_s=rec.interval_s, samples=rec.n, duration_s=rec.duration_s,
        segments=len(parts), mean_opening_pu=float(rec.y.mean()),
        std_opening_pu=float(rec.y.std()),
        at_paper_threshold=dict(threshold_pu=PAPER_THRESHOLD, amount=a, distance_pu=d),
        sweep=sw, counted_at=f"the measured sampling step, {rec.interval_s:g} s",
        unit=rec.report.get("unit"), report=rec.report))


# ============================================================================ comparison
def compare(gvo: GVORecord, freq, params=None, *, numerics=None, interp: str = "auto",
            warmup_s: float = 600.0, threshold: float = PAPER_THRESHOLD, plant=None) -> dict:
    """Simulated against measured GVO over the measured GVO's interval (paper Figure 4).

    ``freq``: the measured frequency (a FrequencyRecord or SegmentedRecord) covering that
    interval (and, when it can, ``warmup_s`` before it, simulated and discarded so the start
    from steady state has died out). Both need timestamps, or both relative times from the
    same origin. The simulated open-loop GVO (``params``, default Table 1) is sampled at
    the measured GVO's times (linear interpolation from the output step). Returns the traces
    (as deviations from their own mean) and: RMS difference, correlation, std of each, and
    movement amount and distance of each at ``threshold``, counted at the measured step.
    ``plant`` (a ``model.plant.Plant``; default Tables 1-2): the actuator's constants."""
    from dataclasses import replace

    from ..model.governor import GovernorParams
    from ..data.segments import segments_of
    from ..model.numerics import Numerics
    from ..model.plant import DEFAULT_PLANT, simulation_kwargs
    from ..sim.drivers import trace

    params = GovernorParams() if params is None else params
    numerics = Numerics() if numerics is None else numerics
    parts = gvo.segments or (gvo,)
    g = max(parts, key=lambda p: p.n)          # the longest uninterrupted GVO part
    segs = segments_of(freq)
    if (g.start is None) != (segs[0].start is None):
        raise DataError("the GVO and the frequency record must both have timestamps (or both "
                        "relative times): their intervals cannot be matched otherwise")
    t_lo, t_hi = 0.0, (g.n - 1) * g.interval_s
    seg, off = None, 0.0
    for s in segs:
        so = 0.0 if s.start is None else (s.start - g.start).total_seconds()
        if so <= t_lo + 1e-9 and so + (s.n - 1) * s.interval_s >= t_hi - 1e-9:
            seg, off = s, so
            break
    if seg is None:
        raise DataError(f"no uninterrupted part of the frequency record covers the GVO's "
                        f"interval ({g.start}, {t_hi:g} s): give frequency data over the same "
                        "interval (or read the GVO with start=/end= inside the frequency's)")
    a_s = max(0.0, -off - warmup_s)           # window in the segment's own seconds
    i0 = int(math.floor(a_s / seg.interval_s))
    i1 = int(math.ceil((t_hi - off) / seg.interval_s)) + 2
    sub = FrequencyRecord(seg.hz[i0:min(i1, seg.n)], seg.interval_s,
                          None if seg.start is None else seg.start + pd.Timedelta(
                              seconds=i0 * seg.interval_s), seg.source, seg.report)
    df, scan_interp, used = input_for_scan(sub, interp)
    nu = replace(numerics, input_interp=scan_interp)
    iv = sub.interval_s
    w0 = -off - i0 * iv                       # GVO start in sub's seconds (the warm-up)
    k0 = int(math.floor(w0 / iv + 1e-9))
    n_need = int(math.ceil((w0 + t_hi) / iv - 1e-9)) - k0 + 1
    n_win = min(n_need, sub.n - 1 - k0)       # trace needs k0 + n_win < sub.n
    if n_win < 1:
        raise DataError("the frequency record ends before the GVO interval does")
    tr = trace(df, params, start_s=k0 * iv, duration_s=n_win * iv, interval_s=iv,
               numerics=nu, **simulation_kwargs(DEFAULT_PLANT if plant is None else plant))
    t_g = w0 + g.time_s()
    keep = t_g <= tr["t_s"][-1] + 1e-9
    t_g = t_g[keep]
    y_sim = np.interp(t_g, tr["t_s"], tr["y_open"])
    f_sim = np.interp(t_g, tr["t_s"], tr["f_meas_hz"])
    y_meas = g.y[keep]
    dm, ds = y_meas - y_meas.mean(), y_sim - y_sim.mean()
    corr = float(np.corrcoef(dm, ds)[0, 1]) if dm.std() > 0 and ds.std() > 0 else math.nan
    am, dmv = movements(y_meas, threshold)
    as_, dsv = movements(y_sim, threshold)
    from ..paper.reproduce import settings_dict

    return jsonable(dict(
        start=None if g.start is None else str(g.start), duration_s=float(t_g[-1] - t_g[0]),
        sampling_s=g.interval_s, settings=settings_dict(params), numerics=nu.as_dict(),
        input_interp_used=used, warmup_s=float(w0),
        rms_difference_pu=float(np.sqrt(np.mean((dm - ds) ** 2))), correlation=corr,
        std_measured_pu=float(dm.std()), std_simulated_pu=float(ds.std()),
        measured=dict(amount=am, distance_pu=dmv), simulated=dict(amount=as_, distance_pu=dsv),
        threshold_pu=threshold,
        note=("both as deviations from their own mean over the interval; indicators counted at "
              f"the measured step {g.interval_s:g} s (the simulated GVO sampled there)"),
        traces=dict(t_s=t_g - w0, f_hz=f_sim, y_measured=dm, y_simulated=ds)))
