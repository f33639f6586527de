"""Measured guide-vane opening (GVO): movement indicators and comparison with a simulation.

- The record and its reader, :class:`GVORecord` and :func:`read_gvo`, are
  :mod:`govjax.data.gvo` (re-imported here).
- :func:`movement_runs`, :func:`movements`, :func:`threshold_sweep`: the movement distance and
  amount of docs/model.md (a movement is a run of samples moving one way without stopping; one
  shorter than the threshold is noise, left out of both), vectorised, equal to
  :func:`govjax.sim.indicators.movements_numpy`; the sweep over thresholds is paper Figure 5.
  The indicators depend on the sampling step: every result says which.
- :func:`compare` simulates the governor driven by the measured frequency over the interval
  of a measured GVO and puts them side by side (paper Figure 4), on calibration's alignment
  (:mod:`govjax.analysis.alignment`): the same window, settling, setpoint jumps and offsets,
  so its RMS difference is calibration's residual before the fit.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .._json import jsonable
from ..data.gvo import GVORecord
from ..data.records import DataError
from ..defaults import FIT_JUMP_PU, FIT_SETTLE_S
from ..defaults import PAPER_THRESHOLD_PU as PAPER_THRESHOLD
from ..sim.indicators import STOP_TOL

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
    its segments). ``threshold`` [pu]; ``stop_tol``: a step with |dy| <= this [pu] is a stop
    (default 1e-12)."""
    runs = _runs_of(y, stop_tol)
    keep = runs >= threshold
    return int(keep.sum()), float(runs[keep].sum())


def threshold_sweep(y, thresholds: Sequence[float] = DEFAULT_THRESHOLDS,
                    stop_tol: float = STOP_TOL) -> dict:
    """Movement amount and distance for each threshold (paper Figure 5).

    ``y``: an array or a GVORecord (summed over its segments) [pu of stroke];
    ``thresholds``: non-empty, >= 0 [pu] (default 0 and 25 values from 1e-6 to 1e-2, sorted
    on use); ``stop_tol``: a step with |dy| <= this [pu] is a stop. Also returns the amount
    without a threshold and the raw distance (sum of |dy| of the movements)."""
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
    """The summary of a measured GVO that ``govjax gvo`` prints: source, start, sampling,
    duration, segments, mean and std of the opening, the movement amount and distance at the
    paper's threshold (1e-4 pu) and the sweep over ``thresholds`` [pu] (``threshold_sweep``),
    counted at the measured sampling step. ``rec``: the ``GVORecord``."""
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
def compare(gvo: GVORecord, study, settings=None, *, settle_s: float = FIT_SETTLE_S,
            jump_pu: float = FIT_JUMP_PU, threshold: float = PAPER_THRESHOLD) -> dict:
    """Simulated against measured GVO over their overlap (paper Figure 4), on the alignment
    and with the residual that calibration uses (``alignment.align``, ``gvo_residual``): the
    same RMS difference as ``calibrate``'s ``rms_before_pu`` at the same settings and plant.

    ``study``: the Study of the measured frequency (its record, reading, numerics and plant:
    the plant's actuator, and its settings in service unless ``settings`` are given). The
    simulated open-loop GVO starts ``settle_s`` before the measured one where the frequency
    covers it, from its steady state; the first ``settle_s`` and the setpoint jumps are left
    out, and one offset per segment between jumps is removed. Returns the traces and: RMS
    difference, correlation, std of each, and the movement amount and distance of each at
    ``threshold``, counted at the output step.

    ``gvo``: the measured GVO (``GVORecord``); ``settings``: a GovernorParams; ``settle_s``:
    the settling time [s] (default 300 s); ``jump_pu``: a GVO step larger than this between
    output samples [pu of stroke] is a setpoint jump (default 0.005); ``threshold``: the
    movement threshold [pu] (default the paper's 1e-4)."""
    from ..model.governor import GovernorParams
    from .alignment import align, gvo_residual

    p = study.settings() if settings is None else settings
    if not isinstance(p, GovernorParams):
        raise TypeError(f"settings must be a GovernorParams, got {type(p).__name__}")
    al = align(gvo, study, settle_s=settle_s, jump_pu=jump_pu)
    names = ("kp",)
    r = np.asarray(gvo_residual(al, names, p, study.plant.actuator, study.numerics)(
        np.array([p.kp]), "exact", 0.0))
    k = np.flatnonzero(al.weight > 0)
    step = study.numerics.output_step
    y_meas = al.y[k]
    y_sim = y_meas - r[k]              # the simulated GVO with each segment's offset applied
    dm, ds = y_meas - y_meas.mean(), y_sim - y_sim.mean()
    corr = float(np.corrcoef(dm, ds)[0, 1]) if dm.std() > 0 and ds.std() > 0 else math.nan
    # each stretch between setpoint jumps counted on its own (a jump is no movement)
    seg = al.segment[k]
    counts = [(movements(y_meas[seg == g], threshold), movements(y_sim[seg == g], threshold))
              for g in np.unique(seg)]
    am, dmv = sum(c[0][0] for c in counts), sum(c[0][1] for c in counts)
    as_, dsv = sum(c[1][0] for c in counts), sum(c[1][1] for c in counts)
    t = k * step
    f_hz = 50.0 * (1.0 + np.interp(t, np.arange(al.df.size) * al.interval_s, al.df))
    return jsonable(dict(
        start=al.report["fitted_from"], duration_s=float(t[-1] - t[0]),
        sampling_s=gvo.interval_s, compared_at_s=step,
        settings={k_: float(v) for k_, v in p._asdict().items()},
        numerics=study.numerics_info(), input_interp_used=study.reading.why,
        settle_s=float(settle_s), alignment=al.report,
        rms_difference_pu=float(np.sqrt(np.mean(r[k] ** 2))), correlation=corr,
        std_measured_pu=float(dm.std()), std_simulated_pu=float(ds.std()),
        measured=dict(amount=am, distance_pu=dmv), simulated=dict(amount=as_, distance_pu=dsv),
        threshold_pu=threshold,
        note=("the measured GVO interpolated onto the simulation's output step; one offset per "
              "segment between setpoint jumps removed (the alignment of calibrate); "
              f"indicators counted at the output step {step:g} s"),
        traces=dict(t_s=t - t[0], f_hz=f_hz, y_measured=dm, y_simulated=ds)))
