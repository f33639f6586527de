"""Guide-vane movement indicators and frequency statistics, accumulated step by step.

All accumulators live in a scan's carry: a month of samples is never stored.

Movement (docs/model.md, paper Figure 1): the GVO y is sampled at the output step. A movement is a
maximal run of consecutive output samples in which y changes in one direction without
stopping; a reversal, or a stop (|dy| <= ``stop_tol``, 1e-12 pu), ends it. A movement whose own
distance is below ``threshold`` is noise: it is left out of both the amount and the
distance, without merging its neighbours.

The movement indicators differ by mode: exact mode counts true movements (``ExactMovement``),
smooth mode a differentiable relaxation of them (``SmoothMovement``). ``indicators_for(mode)``
picks one once; every driver then uses its methods:

- ``init(y0)``: the state at the record's start, the GVO at rest at y0;
- ``step(state, y, valid, temperature)``: feed one output sample of the GVO y [pu];
- ``finish(state)``: close the record (the movement in progress);
- ``reset(state)``: zero what was accumulated, keep the movement in progress (after a warm-up);
- ``merge(states)``: one finished state from consecutive chunks' states (chunk axis first);
- ``summary(state)``: (distance [pu], amount, raw distance [pu]).

The frequency statistics (``Moments``: count, sum, sum of squares) are the same in every mode.
Chunks of one run add their ``Moments`` (``moments_total``); separately simulated records, whose
sums are gone, merge their count, mean and std (``merge_mean_std``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Union

import jax
import jax.numpy as jnp
import numpy as np

from ..model.filters import smooth_abs, smooth_sign
from ..model.numerics import STOP_TOL

DISTANCE_SCALE = 0.01
"""Smooth mode: the smooth |dy| of the distance and the smooth sign of the amount use
temperature x DISTANCE_SCALE [pu per output step]: the GVO's steps are much smaller than the
filters' widths (docs/model.md: at a scale of 1e-6 the distance came out 4 % low; 1e-8 was right)."""


class MovementState(NamedTuple):
    y_prev: jnp.ndarray    # last output sample of y [pu]
    direction: jnp.ndarray  # +1, -1, or 0 when stopped (float)
    current: jnp.ndarray   # distance of the movement in progress [pu]
    count: jnp.ndarray     # movements counted (distance >= threshold)
    distance: jnp.ndarray  # sum of the counted movements' distances [pu]
    raw: jnp.ndarray       # sum |dy| over all output samples, no threshold [pu]


def movement_init(y0=0.0) -> MovementState:
    """Nothing counted yet, the GVO at rest at y0 [pu] (the run's steady state)."""
    z = jnp.zeros((), jnp.float64)
    return MovementState(jnp.asarray(y0, jnp.float64), z, z, z, z, z)


def _close(ms: MovementState, closes, threshold):
    counted = closes & (ms.direction != 0.0) & (ms.current >= threshold)
    return (ms.count + jnp.where(counted, 1.0, 0.0),
            ms.distance + jnp.where(counted, ms.current, 0.0))


def movement_step(ms: MovementState, y, threshold, stop_tol: float = STOP_TOL,
                  valid=True) -> MovementState:
    """Feed one output sample y. ``valid=False`` leaves the state unchanged (padding)."""
    dy = y - ms.y_prev
    ady = jnp.abs(dy)
    moving = ady > stop_tol
    s = jnp.where(moving, jnp.sign(dy), 0.0)
    continues = moving & (s == ms.direction)
    count, distance = _close(ms, ~continues, threshold)
    current = jnp.where(continues, ms.current + ady, jnp.where(moving, ady, 0.0))
    new = MovementState(y, s, current, count, distance, ms.raw + ady)
    if valid is True:
        return new
    return _select(valid, new, ms)


class SmoothMovementState(NamedTuple):
    """Smooth-mode movement accumulators (differentiable; see ``smooth_movement_step``)."""

    y_prev: jnp.ndarray
    sigma: jnp.ndarray     # smooth direction of the last step, in (-1, 1)
    mu: jnp.ndarray        # smooth "moving" indicator of the last step, in [0, 1)
    turns: jnp.ndarray     # sum of |sigma_k - sigma_{k-1}| (smooth)
    distance: jnp.ndarray  # sum of smooth |dy| [pu]
    dirn: jnp.ndarray    # smooth direction of the last moving step, in [-1, 1]
    run: jnp.ndarray     # length of the monotone run in progress [pu] (damage proxy)
    damage: jnp.ndarray  # sum of 0.5 run^M over the runs ended (damage proxy)


def smooth_movement_init(y0=0.0) -> SmoothMovementState:
    """Nothing counted yet, the GVO at rest at y0 [pu]."""
    z = jnp.zeros((), jnp.float64)
    return SmoothMovementState(jnp.asarray(y0, jnp.float64), z, z, z, z, z, z, z)


def damage_proxy_step(ms: SmoothMovementState, sigma, ady, exponent) -> tuple:
    """(dirn, run, damage) after one output sample: the differentiable proxy of the rainflow
    damage sum D_M = sum n_i r_i^M. The direction of the last moving step persists through
    stops (dirn = sigma + (1 - |sigma|) dirn_prev); a reversal, rev = (1 - dirn dirn_prev) / 2
    in [0, 1], ends the run in progress and adds 0.5 run^M (each monotone leg a half cycle).
    In the exact limit M = 1 gives half the travel, as rainflow's D_1 does; for M > 1 a
    swing interrupted by a small reversal counts as two legs, where rainflow pairs the small
    reversal off and keeps the swing whole (docs/wear.md: rank correlation over settings)."""
    dirn = sigma + (1.0 - smooth_abs(sigma, SIGMA_SCALE)) * ms.dirn
    rev = 0.5 * (1.0 - dirn * ms.dirn)
    damage = ms.damage + rev * 0.5 * ms.run ** exponent
    return dirn, (1.0 - rev) * ms.run + ady, damage


def smooth_damage_total(ms: SmoothMovementState, exponent):
    """The damage proxy of a finished record: the runs ended plus the one in progress."""
    return ms.damage + 0.5 * ms.run ** exponent


SIGMA_SCALE = 1e-6
"""Scale of the smooth |.| applied to changes of the smooth direction (dimensionless)."""


def smooth_movement_step(ms: SmoothMovementState, y, scale, valid=True,
                         damage_exponent: float = 0.0) -> SmoothMovementState:
    """Smooth distance and amount at one output sample; ``scale`` s [pu per output step].

    - distance: sum of a smooth |dy| (``filters.smooth_abs``, exact for |dy| >= s but for a
      constant s/2);
    - amount: with sigma = clip(dy / s, -1, 1) (smooth sign) and mu = sigma^2 (smooth "is
      moving"), every start (from a stop or by a reversal) makes sigma jump, so the number of
      movements is (sum |sigma_k - sigma_{k-1}| + mu_last) / 2; exact in the limit, where
      sigma is -1, 0 or +1. Steps well below s count as stops, so s plays the role of the
      stop tolerance; exact mode's threshold has no smooth counterpart and is not applied.
    """
    dy = y - ms.y_prev
    sigma = smooth_sign(dy, scale)
    turn = smooth_abs(sigma - ms.sigma, SIGMA_SCALE)
    ady = smooth_abs(dy, scale)
    extra = (damage_proxy_step(ms, sigma, ady, damage_exponent) if damage_exponent
             else (ms.dirn, ms.run, ms.damage))
    new = SmoothMovementState(y, sigma, sigma * sigma, ms.turns + turn, ms.distance + ady,
                              *extra)
    if valid is True:
        return new
    return _select(valid, new, ms)


def smooth_movement_amount(ms: SmoothMovementState):
    return 0.5 * (ms.turns + ms.mu)


def movement_finalize(ms: MovementState, threshold) -> MovementState:
    """Close the movement in progress at the end of the record."""
    count, distance = _close(ms, jnp.bool_(True), threshold)
    z = jnp.zeros_like(ms.current)
    return MovementState(ms.y_prev, z, z, count, distance, ms.raw)


@dataclass(frozen=True)
class ExactMovement:
    """Exact mode's movement indicators (docs/model.md section 6). Static: hashable."""

    threshold: float = 0.0
    """Movements shorter than this [pu of stroke] are left out of amount and distance."""
    stop_tol: float = STOP_TOL
    """A GVO step of at most this [pu] is a stop."""

    def init(self, y0=0.0) -> MovementState:
        return movement_init(y0)

    def step(self, ms: MovementState, y, valid, temperature) -> MovementState:
        return movement_step(ms, y, self.threshold, self.stop_tol, valid)

    def finish(self, ms: MovementState) -> MovementState:
        return movement_finalize(ms, self.threshold)

    def reset(self, ms: MovementState) -> MovementState:
        z = jnp.zeros_like(ms.distance)
        return ms._replace(count=z, distance=z, raw=z)

    def merge(self, ms: MovementState) -> MovementState:
        """Each chunk counted the movements that ended inside it; the last chunk's movement in
        progress is closed here."""
        closed = self.finish(jax.tree_util.tree_map(lambda a: jnp.asarray(a[-1]), ms))
        return closed._replace(count=np.sum(ms.count[:-1]) + float(closed.count),
                               distance=np.sum(ms.distance[:-1]) + float(closed.distance),
                               raw=np.sum(ms.raw))

    def summary(self, ms: MovementState):
        return ms.distance, ms.count, ms.raw

    def damage(self, ms: MovementState):
        """Exact mode has no damage proxy (the rainflow counts are ``govjax.sim.wear``'s)."""
        return jnp.nan


@dataclass(frozen=True)
class SmoothMovement:
    """Smooth mode's movement indicators (docs/model.md section 7): differentiable. Static."""

    distance_scale: float = DISTANCE_SCALE
    """The smooth |dy| and sign use temperature x this [pu per output step]."""
    damage_exponent: float = 0.0
    """M of the damage proxy (``damage_proxy_step``); 0: not accumulated."""

    def init(self, y0=0.0) -> SmoothMovementState:
        return smooth_movement_init(y0)

    def step(self, ms: SmoothMovementState, y, valid, temperature) -> SmoothMovementState:
        return smooth_movement_step(ms, y, temperature * self.distance_scale, valid,
                                    self.damage_exponent)

    def damage(self, ms: SmoothMovementState):
        """The damage proxy sum 0.5 run^M [pu^M] (NaN when not accumulated)."""
        if not self.damage_exponent:
            return jnp.nan
        return smooth_damage_total(ms, self.damage_exponent)

    def finish(self, ms: SmoothMovementState) -> SmoothMovementState:
        return ms

    def reset(self, ms: SmoothMovementState) -> SmoothMovementState:
        z = jnp.zeros_like(ms.distance)
        return ms._replace(turns=z, distance=z, damage=z)

    def merge(self, ms: SmoothMovementState) -> SmoothMovementState:
        last = jax.tree_util.tree_map(lambda a: a[-1], ms)
        return last._replace(turns=np.sum(ms.turns), distance=np.sum(ms.distance),
                             damage=np.sum(ms.damage))

    def summary(self, ms: SmoothMovementState):
        return ms.distance, smooth_movement_amount(ms), ms.distance


Indicators = Union[ExactMovement, SmoothMovement]


def indicators_for(mode: str, threshold: float = 0.0, stop_tol: float = STOP_TOL,
                   damage_exponent: float = 0.0) -> Indicators:
    """The movement indicators of ``mode`` ("exact" or one of the smooth modes); smooth mode
    with ``damage_exponent`` M > 0 also accumulates the damage proxy."""
    if mode == "exact":
        return ExactMovement(float(threshold), float(stop_tol))
    return SmoothMovement(damage_exponent=float(damage_exponent))


class Moments(NamedTuple):
    """Running count, sum and sum of squares (float64) of a signal."""

    n: jnp.ndarray
    s1: jnp.ndarray
    s2: jnp.ndarray


def moments_init() -> Moments:
    z = jnp.zeros((), jnp.float64)
    return Moments(z, z, z)


def moments_step(m: Moments, x, valid=True) -> Moments:
    w = jnp.where(valid, 1.0, 0.0) if valid is not True else 1.0
    return Moments(m.n + w, m.s1 + w * x, m.s2 + w * x * x)


BAND_HZ = 0.1
"""Half width of the Nordic frequency-quality band [Hz]: the TSOs count the minutes outside
49.9-50.1 Hz."""


BAND_EDGE_TOL_HZ = 1e-9
"""A reading on the band's edge (49.9 or 50.1 Hz, up to this rounding [Hz] of the conversion to
pu and back) is inside."""


class BandCount(NamedTuple):
    """Input samples at which the frequency was outside 50 +- ``BAND_HZ`` (strictly, beyond
    ``BAND_EDGE_TOL_HZ``)."""

    sim: jnp.ndarray
    """Of the closed loop's simulated frequency (0 without a closed loop)."""
    meas: jnp.ndarray
    """Of the measured frequency, at the same readings."""


def band_init() -> BandCount:
    z = jnp.zeros((), jnp.float64)
    return BandCount(z, z)


def band_step(b: BandCount, dev_sim_hz, dev_meas_hz, valid=True) -> BandCount:
    """Count one reading of the deviations from 50 Hz [Hz] (``dev_sim_hz`` None: no closed
    loop)."""
    w = jnp.where(valid, 1.0, 0.0) if valid is not True else 1.0
    out = lambda d: w * jnp.where(jnp.abs(d) > BAND_HZ + BAND_EDGE_TOL_HZ, 1.0, 0.0)  # noqa: E731
    return BandCount(b.sim + (0.0 if dev_sim_hz is None else out(dev_sim_hz)),
                     b.meas + out(dev_meas_hz))


def moments_total(m: Moments) -> Moments:
    """The moments of consecutive chunks together, from their ``Moments`` stacked along a
    first axis (NumPy): the counts, sums and sums of squares add."""
    return Moments(*[np.sum(v) for v in m])


def merge_mean_std(parts) -> tuple:
    """(count, mean, std) of the union of samples from [(count, mean, std), ...], for results
    whose sums are gone (population std)."""
    n = float(sum(p[0] for p in parts))
    if n <= 0:
        return 0.0, math.nan, math.nan
    mean = sum(p[0] * p[1] for p in parts) / n
    m2 = sum(p[0] * (p[2] ** 2 + (p[1] - mean) ** 2) for p in parts) / n
    return n, float(mean), float(math.sqrt(max(m2, 0.0)))


def mean_std(m: Moments):
    """Mean and (population) standard deviation."""
    n = jnp.maximum(m.n, 1.0)
    mean = m.s1 / n
    var = jnp.maximum(m.s2 / n - mean * mean, 0.0)
    return mean, jnp.sqrt(var)


def _select(pred, a, b):
    return jax.tree_util.tree_map(lambda u, v: jnp.where(pred, u, v), a, b)


def movements_numpy(y, threshold=0.0, stop_tol=STOP_TOL):
    """Reference implementation on a stored array of output samples (tests, measured GVO).

    Returns (amount, distance) with the same definitions as the scan. y[0] is compared
    against the steady state 0 only if ``y`` starts with it; pass the series as measured.
    """
    y = np.asarray(y, dtype=np.float64)
    dy = np.diff(y)
    amount, distance = 0, 0.0
    direction, current = 0, 0.0
    for d in dy:
        a = abs(d)
        s = (1 if d > 0 else -1) if a > stop_tol else 0
        if s != 0 and s == direction:
            current += a
            continue
        if direction != 0 and current >= threshold:
            amount += 1
            distance += current
        direction, current = s, (a if s != 0 else 0.0)
    if direction != 0 and current >= threshold:
        amount += 1
        distance += current
    return amount, distance
