"""Rainflow cycle counting (ASTM E1049-85, section 5.4.4) of a signal fed chunk by chunk.

Fatigue of the guide-vane linkages and the servomotor (from the GVO) and of the runner (from
the unit's power) is judged by counting the signal's load cycles by rainflow and summing
Miner's damage sum D_m = sum_i n_i r_i^m over the cycles (range r_i, count n_i: 1 for a full
cycle, 0.5 for a half cycle) for an S-N exponent m.

The counter is a pure function on a small immutable state (``RainflowState``): feed it the
samples of one chunk after another (``rainflow_feed``) and close the record (``rainflow_finish``);
only the reversals not yet closed into cycles (the residue, a short stack) and the running sums
are carried, never the record. Counting in chunks gives the same figures as counting at once.

- Reversals (turning points): the record's first value is the starting point; a peak or valley
  is a reversal once the signal has come back from it by more than ``threshold`` (a hysteresis
  filter: smaller reversals are ignored; threshold 0 keeps every strict reversal; plateaus are
  not reversals). The record's last extremum is the end point.
- Cycles: ASTM E1049-85's rainflow counting (5.4.4): X is the range of the newest pair of
  reversals, Y the one before; while X >= Y, Y is a full cycle (both its points leave the
  stack), or a half cycle when it contains the starting point (which leaves); at the end each
  remaining range is a half cycle.
- With m = 1 the damage sum is half the signal's total variation between reversals (each
  counted range is taken off the total travel twice per full cycle, once per half cycle).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

WEAR_EXPONENTS = (1.0, 3.0, 5.0)
"""m, the S-N (Woehler) exponents of the damage sums by default: 1 (half the travel), 3 (welded
steel, the linkages), 5 (machined parts, shafts)."""

EDGES_PU = (0.0,) + tuple(float(f"{v:.6g}") for v in 10.0 ** np.arange(-6.0, 0.01, 0.5))
"""Edges of the range histogram [pu]: 0, then 1e-6 to 1 pu in half decades; a range above
the last edge is counted in the last bin."""


class WearSpec(NamedTuple):
    """What a rainflow count keeps."""

    threshold: float = 0.0
    """Reversals smaller than this [pu] are ignored (hysteresis); 0: every strict reversal."""
    exponents: tuple = WEAR_EXPONENTS
    """m, the S-N exponents of the damage sums D_m = sum n_i r_i^m [dimensionless]."""
    edges_pu: tuple = EDGES_PU
    """Edges of the range histogram [pu], increasing from 0."""


class RainflowState(NamedTuple):
    """The running count of one signal (immutable; NumPy / Python values)."""

    started: bool
    """Whether the starting point was seen."""
    last: float
    """The last reversal passed to the stack [signal unit]."""
    cand: float
    """The running extremum since ``last``: the next reversal once the signal comes back."""
    direction: int
    """+1 rising, -1 falling from ``last``, 0 not yet moved by more than the threshold."""
    stack: tuple
    """The residue: reversals not yet closed into cycles, oldest first."""
    cycles: float
    """Cycles counted (a half cycle counts 0.5)."""
    damage: tuple
    """sum n_i r_i^m for each exponent of the spec."""
    counts: tuple
    """Cycles per histogram bin (a half cycle counts 0.5)."""


def rainflow_init(spec: WearSpec = WearSpec(), start=None) -> RainflowState:
    """The state before the record; ``start``: the signal's value before its first sample
    (e.g. the steady state a simulation starts from), or None to start at the first sample."""
    z = (0.0,) * len(spec.exponents)
    st = RainflowState(False, 0.0, 0.0, 0, (), 0.0, z, (0.0,) * (len(spec.edges_pu) - 1))
    return st if start is None else _start(st, float(start))


def _start(st: RainflowState, x: float) -> RainflowState:
    return st._replace(started=True, last=x, cand=x, direction=0, stack=(x,))


def _extrema(prev: float, x: np.ndarray) -> np.ndarray:
    """The local extrema of [prev, x...] after prev, plus the last value: the only points at
    which a hysteresis filter can change its state (vectorised)."""
    seq = np.concatenate([[prev], x])
    seq = seq[np.concatenate([[True], np.diff(seq) != 0])]
    if seq.size < 2:
        return seq[1:]
    d = np.sign(np.diff(seq))
    turn = np.flatnonzero(d[1:] != d[:-1]) + 1
    return np.concatenate([seq[turn], seq[-1:]])


def _count(stack: list, cyc: list) -> list:
    """ASTM E1049-85 5.4.4 on the newest reversal of ``stack``; appends (range, count) to
    ``cyc``."""
    while len(stack) >= 3:
        x = abs(stack[-1] - stack[-2])
        y = abs(stack[-2] - stack[-3])
        if x < y:
            break
        if len(stack) == 3:
            cyc.append((y, 0.5))
            stack.pop(0)
        else:
            cyc.append((y, 1.0))
            del stack[-3:-1]
    return stack


def _accumulate(st: RainflowState, cyc: list, spec: WearSpec) -> RainflowState:
    if not cyc:
        return st
    r = np.array([c[0] for c in cyc])
    n = np.array([c[1] for c in cyc])
    dmg = tuple(d + float(np.sum(n * r ** m)) for d, m in zip(st.damage, spec.exponents))
    edges = np.asarray(spec.edges_pu)
    b = np.clip(np.searchsorted(edges, r, side="right") - 1, 0, edges.size - 2)
    counts = np.asarray(st.counts) + np.bincount(b, weights=n, minlength=edges.size - 1)
    return st._replace(cycles=st.cycles + float(np.sum(n)), damage=dmg,
                       counts=tuple(float(c) for c in counts))


def rainflow_feed(st: RainflowState, x, spec: WearSpec = WearSpec()) -> RainflowState:
    """Count the samples ``x`` (1-D, in order) that follow those already fed."""
    x = np.asarray(x, np.float64).reshape(-1)
    if x.size == 0:
        return st
    if not st.started:
        st = _start(st, float(x[0]))
        x = x[1:]
    thr = float(spec.threshold)
    last, cand, direction = st.last, st.cand, st.direction
    stack, cyc = list(st.stack), []
    for v in _extrema(cand, x).tolist():
        if direction == 0:
            if v - last > thr:
                direction, cand = 1, v
            elif last - v > thr:
                direction, cand = -1, v
        elif direction * (v - cand) > 0:
            cand = v
        elif direction * (cand - v) > thr:
            stack.append(cand)
            _count(stack, cyc)
            last, cand, direction = cand, v, -direction
    st = st._replace(last=last, cand=cand, direction=direction, stack=tuple(stack))
    return _accumulate(st, cyc, spec)


def rainflow_finish(st: RainflowState, spec: WearSpec = WearSpec()) -> RainflowState:
    """Close the record: the last extremum is the end point, the residue's ranges half cycles."""
    stack, cyc = list(st.stack), []
    if st.direction != 0:
        stack.append(st.cand)
        _count(stack, cyc)
    cyc += [(abs(b - a), 0.5) for a, b in zip(stack[:-1], stack[1:])]
    st = st._replace(stack=tuple(stack[-1:]), direction=0, last=stack[-1] if stack else st.last)
    return _accumulate(st, cyc, spec)


def rainflow_count(x, spec: WearSpec = WearSpec(), start=None) -> RainflowState:
    """The finished count of a whole record ``x`` at once."""
    return rainflow_finish(rainflow_feed(rainflow_init(spec, start), x, spec), spec)


def _key(m: float) -> str:
    return f"{m:g}"


def wear_dict(st: RainflowState, spec: WearSpec, signal: str) -> dict:
    """The JSON block of a finished count: cycles, damage_sum {m: D_m}, range_histogram, signal."""
    return dict(cycles=st.cycles,
                damage_sum={_key(m): d for m, d in zip(spec.exponents, st.damage)},
                range_histogram=dict(edges_pu=list(spec.edges_pu), counts=list(st.counts)),
                threshold_pu=float(spec.threshold), signal=signal,
                counting="rainflow (ASTM E1049-85 5.4.4); a half cycle counts 0.5; reversals "
                         "smaller than the threshold ignored; ranges above the last edge in "
                         "the last bin")


def parse_exponents(text: str) -> tuple:
    """'1,3,5' -> (1.0, 3.0, 5.0); raises ValueError naming the problem."""
    try:
        ms = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        ms = ()
    if not ms or any(not (np.isfinite(m) and m > 0) for m in ms):
        raise ValueError(f"wear exponents {text!r}: give positive numbers separated by commas, "
                         "e.g. 1,3,5")
    return ms
