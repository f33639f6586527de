"""A measured guide-vane opening (GVO) and the measured frequency on one clock.

:func:`align` puts the two records on the simulation's clock: their overlap (refused when
they do not overlap); the simulation starts ``settle_s`` before the GVO when the frequency
covers it, and the first ``settle_s`` of the simulation are left out (the governor settles
there from its state at rest); the GVO linearly interpolated onto the simulation's output step.
Absolute level: a setpoint jump (a step larger than ``jump_pu`` in one output step) starts a new
segment, ``jump_guard_s`` around it left out; one offset per segment is fitted in closed form
(:func:`centred_residual`: the residual's mean per segment removed). The frequency is read as
its ``Study`` reads the whole record.

:func:`gvo_residual` is the measured against the simulated open-loop GVO on an alignment: what
calibration minimises and what ``govjax gvo --data`` reports (one alignment, one residual).
"""

from __future__ import annotations

import math
from typing import NamedTuple, Optional, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd

from ..data.gvo import GVORecord
from ..data.records import DataError, FrequencyRecord
from ..data.segments import segments_of
from ..defaults import ACTUATOR_NAMES, FIT_JUMP_PU, FIT_SETTLE_S, OUTPUT_STEP_S, SETTING_NAMES

ACTUATOR = ACTUATOR_NAMES
SETTINGS = SETTING_NAMES
MIN_FIT_S = 600.0
"""Shortest fitted window [s] (after the settling time) that an alignment accepts."""
FLAT_PU = 2e-4
"""A GVO whose 1st-99th percentile range is below this [pu of stroke] does not move."""


class Alignment(NamedTuple):
    """A measured GVO and the frequency on one clock: the inputs of a calibration and of a
    comparison of simulated against measured GVO (``align``)."""

    df: np.ndarray
    """Measured frequency deviation [pu], one sample every ``interval_s`` from ``start``."""
    interval_s: float
    """Frequency sampling interval [s]."""
    scan_interp: str
    """Input interpolation of the scan (``linear`` or ``hold``)."""
    interp_used: str
    """What was done to the input and why."""
    y: np.ndarray
    """Measured GVO [pu] at the simulation's output times (0 where not used)."""
    weight: np.ndarray
    """1 where a sample enters the residual, 0 in the settling time, jumps and outside."""
    segment: np.ndarray
    """Offset segment of each sample (int; setpoint jumps start a new one)."""
    n_segments: int
    """Number of offset segments."""
    start: Optional[pd.Timestamp]
    """Time of the simulation's first sample (UTC, or None for relative times)."""
    report: dict
    """Spans, settling, jumps, resampling: what alignment did."""
    output_step_s: float = OUTPUT_STEP_S
    """The simulation's output step the GVO was interpolated onto [s]."""


# ============================================================================ alignment
def _span(start, n, iv):
    return (0.0 if start is None else start.value / 1e9), (n - 1) * iv


def _longest_overlap(gparts, fsegs):
    best = None
    for g in gparts:
        g0, gl = _span(g.start, g.n, g.interval_s)
        for f in fsegs:
            f0, fl = _span(f.start, f.n, f.interval_s)
            ov = min(g0 + gl, f0 + fl) - max(g0, f0)
            if best is None or ov > best[0]:
                best = (ov, g, f, g0, f0)
    return best


def _span_text(start, dur):
    if start is None:
        return f"0-{dur:g} s"
    return f"{start} to {start + pd.Timedelta(seconds=dur)}"


def _looks_like_frequency(g: GVORecord, f_hz: np.ndarray) -> Optional[str]:
    unit = (g.report.get("unit") or {}).get("unit")
    raw = g.y * 100.0 if unit == "percent" else g.y
    if not (np.min(raw) >= 45.0 and np.max(raw) <= 55.0 and np.ptp(raw) < 2.0):
        return None
    col = str((g.report.get("columns") or {}).get("frequency", ""))
    named = any(k in col.lower() for k in ("freq", "hz"))
    n = min(raw.size, f_hz.size)
    c = (np.corrcoef(raw[:n], f_hz[:n])[0, 1] if n > 2 and raw[:n].std() > 0
         and f_hz[:n].std() > 0 else 0.0)
    if named or c > 0.5:
        return (f"{g.source} looks like a frequency record, not a guide-vane opening (values "
                f"{np.min(raw):.3f}..{np.max(raw):.3f}, in Hz"
                + (f", column {col!r}" if named else "") + "): give the GVO log as GVO_FILE "
                "and the frequency as --data")
    return None


def _segments_of_jumps(y, keep, step_s, jump_pu, guard_s):
    dy = np.abs(np.diff(y))
    jumps = np.flatnonzero((dy > jump_pu) & keep[1:] & keep[:-1]) + 1
    seg = np.zeros(y.size, np.int64)
    w = keep.astype(np.float64)
    g = int(math.ceil(guard_s / step_s))
    for j in jumps:
        seg[j:] += 1
        w[max(0, j - g): j + g] = 0.0
    _, seg = np.unique(seg, return_inverse=True)
    return seg, w, jumps


def align(gvo: GVORecord, study, *, settle_s: float = FIT_SETTLE_S,
          jump_pu: float = FIT_JUMP_PU, jump_guard_s: float = 10.0,
          min_fit_s: float = MIN_FIT_S) -> Alignment:
    """The frequency of ``study`` (a Study: its record, its reading, its output step) and the
    GVO on the simulation's clock (see the module docstring). Raises DataError for clocks that
    do not overlap, records too short, a flat GVO or a GVO that is really a frequency
    record.

    ``gvo``: the measured GVO (a ``GVORecord``; of a split one, the part that overlaps the
    frequency longest is used); ``settle_s``: settling time left out at the simulation's start
    [s] (default 300 s); ``jump_pu``: a GVO step larger than this between output samples
    [pu of stroke] is a setpoint jump (default 0.005); ``jump_guard_s``: left out on either
    side of a jump [s] (default 10 s); ``min_fit_s``: the shortest fitted window after the
    settling time [s] (default 600 s)."""
    output_step = study.numerics.output_step
    freq = study.record
    gparts, fsegs = gvo.segments or (gvo,), segments_of(freq)
    if (gparts[0].start is None) != (fsegs[0].start is None):
        raise DataError("the GVO and the frequency record must both have timestamps (or both "
                        "relative times): their clocks cannot be aligned otherwise")
    ov, g, f, g0, f0 = _longest_overlap(gparts, fsegs)
    fake = _looks_like_frequency(g, f.hz)
    if fake:
        raise DataError(fake)
    gspan = _span_text(g.start, (g.n - 1) * g.interval_s)
    fspan = _span_text(f.start, (f.n - 1) * f.interval_s)
    if ov <= 0:
        raise DataError(f"the GVO ({gspan}) and the frequency ({fspan}) do not overlap: give "
                        "both records over the same period")
    iv = f.interval_s
    i0 = max(0, int(math.floor((g0 - settle_s - f0) / iv + 1e-9)))
    t_sim0 = f0 + i0 * iv
    t_end = min(g0 + (g.n - 1) * g.interval_s, f0 + (f.n - 1) * iv)
    i1 = int(math.floor((t_end - f0) / iv + 1e-9))
    fit_from = max(g0, t_sim0 + settle_s)
    if t_end - fit_from < min_fit_s or i1 - i0 < 2:
        raise DataError(f"the GVO ({gspan}) and the frequency ({fspan}) overlap for {ov:g} s, "
                        f"{max(t_end - fit_from, 0):g} s after the {settle_s:g} s settling time:"
                        f" calibration needs at least {min_fit_s:g} s after it (give longer "
                        "records, or a shorter --settle)")
    sub = FrequencyRecord(f.hz[i0:i1 + 1], iv, None if f.start is None else
                          f.start + pd.Timedelta(seconds=i0 * iv), f.source, f.report)
    # the study's input of that segment (read as the whole record is), cut to the window
    seg = next(s for s in study.segments if s.record is f)
    df = seg.df[i0:i1 + 1]
    n_out = int(round(iv / output_step)) * (sub.n - 1)
    t = t_sim0 + np.arange(n_out) * output_step
    tg = g0 + g.time_s()
    inside = (t >= tg[0]) & (t <= tg[-1])
    y = np.where(inside, np.interp(t, tg, g.y), 0.0)
    keep = inside & (t >= fit_from - 1e-9)
    segs, w, jumps = _segments_of_jumps(y, keep, output_step, jump_pu, jump_guard_s)
    yk = y[w > 0]
    if yk.size < 10 or _flat(yk, segs[w > 0]):
        raise DataError(f"the GVO does not move over the fitted window (1st-99th percentile "
                        f"range below {FLAT_PU * 100:g} % of stroke): there is nothing to "
                        "identify; give a period in which the unit is in frequency control")
    rep = dict(gvo_span=gspan, frequency_span=fspan, overlap_s=float(ov),
               simulation_start=_when(sub.start, t_sim0), settle_s=float(settle_s),
               fitted_from=_when(None if g.start is None else pd.Timestamp(
                   round(fit_from * 1e9), tz="UTC"), fit_from),
               fitted_s=float(t_end - fit_from), samples=int((w > 0).sum()),
               gvo_resampling=f"linear interpolation from {g.interval_s:g} s onto the "
                              f"{output_step:g} s output step",
               setpoint_jumps=int(jumps.size), jump_pu=jump_pu, jump_guard_s=jump_guard_s,
               offsets=f"one offset per segment between setpoint jumps ({len(np.unique(segs))} "
                       "segment(s)), fitted in closed form (the residual's mean removed)")
    return Alignment(df, iv, study.reading.scan, study.reading.why, y, w,
                     segs.astype(np.int32), int(segs.max()) + 1, sub.start, rep, output_step)


def _when(ts, secs):
    return float(secs) if ts is None else str(ts)


def _flat(y, seg):
    parts = [y[seg == s] for s in np.unique(seg)]
    return all(np.ptp(np.percentile(p, [1, 99])) < FLAT_PU for p in parts if p.size)


# ============================================================================ residual
def centred_residual(r, weight, segment, n_segments):
    """``weight * (r - offset[segment])`` with the least-squares offset per segment (the
    weighted mean of ``r`` over it): the residual with the offsets profiled out.

    ``r``: the raw residual [pu]; ``weight``: 1 where a sample enters, 0 elsewhere;
    ``segment``: the offset segment of each sample (ints below ``n_segments``, the number of
    segments). Traceable (jit, grad)."""
    sw = jax.ops.segment_sum(weight, segment, n_segments)
    sr = jax.ops.segment_sum(weight * r, segment, n_segments)
    off = sr / jnp.maximum(sw, 1.0)
    return weight * (r - off[segment])


def gvo_residual(data: Alignment, names: Sequence[str], params, mech, numerics):
    """``residual(theta, mode, temperature)``: the centred residual [pu] of the measured GVO
    against the open-loop governor's (``simulate_gvo``) with the constants ``names`` set to
    ``theta`` (the rest from ``params``, a GovernorParams, and ``mech``, a Mechanics).

    ``data``: the ``Alignment`` (its frequency, measured GVO, weights and segments);
    ``names``: the constants of ``theta``, settings and actuator fields; ``numerics``: the
    integration and output steps (its ``input_interp`` is replaced by the alignment's); its
    output step must be the one the alignment was made at."""
    from dataclasses import replace

    from ..sim import drivers

    if abs(numerics.output_step - data.output_step_s) > 1e-12:
        raise ValueError(f"the alignment is on the {data.output_step_s:g} s output step, the "
                         f"numerics' output step is {numerics.output_step:g} s: align again "
                         "with the study whose numerics simulate it")
    nu = replace(numerics, input_interp=data.scan_interp)
    y, w = jnp.asarray(data.y), jnp.asarray(data.weight)
    seg = jnp.asarray(data.segment)

    def residual(theta, mode="smooth", temperature=0.0):
        vals = dict(zip(names, theta))
        p = params._replace(**{k: v for k, v in vals.items() if k in SETTINGS})
        m = mech._replace(**{k: v for k, v in vals.items() if k in ACTUATOR})
        ys = drivers.simulate_gvo(data.df, p, interval_s=data.interval_s, numerics=nu, mech=m,
                                  mode=mode, temperature=temperature)
        ys = jnp.asarray(ys)[: y.size]
        return centred_residual(y - ys, w, seg, data.n_segments)

    return residual


