"""Guide-vane movement indicators and frequency statistics, accumulated step by step.

All accumulators live in a scan's carry: a month of samples is never stored.

Movement (docs/model.md, paper Figure 1): the GVO y is sampled at the output step. A movement is a
maximal run of consecutive output samples in which y changes in one direction without
stopping; a reversal, or a stop (|dy| <= ``stop_tol``, 1e-12 pu), ends it. A movement whose own
distance is below ``threshold`` is noise: it is left out of both the amount and the
distance, without merging its neighbours.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp

STOP_TOL = 1e-12


class MovementState(NamedTuple):
    y_prev: jnp.ndarray    # last output sample of y [pu]
    direction: jnp.ndarray  # +1, -1, or 0 when stopped (float)
    current: jnp.ndarray   # distance of the movement in progress [pu]
    count: jnp.ndarray     # movements counted (distance >= threshold)
    distance: jnp.ndarray  # sum of the counted movements' distances [pu]
    raw: jnp.ndarray       # sum |dy| over all output samples, no threshold [pu]


def movement_init() -> MovementState:
    z = jnp.zeros((), jnp.float64)
    return MovementState(z, z, z, z, z, z)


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


def smooth_movement_init() -> SmoothMovementState:
    z = jnp.zeros((), jnp.float64)
    return SmoothMovementState(z, z, z, z, z)


SIGMA_SCALE = 1e-6
"""Scale of the smooth |.| applied to changes of the smooth direction (dimensionless)."""


def smooth_movement_step(ms: SmoothMovementState, y, scale, valid=True) -> SmoothMovementState:
    """Smooth distance and amount at one output sample; ``scale`` s [pu per output step].

    - distance: sum of a smooth |dy| (``filters.smooth_abs``, exact for |dy| >= s but for a
      constant s/2);
    - amount: with sigma = clip(dy / s, -1, 1) (smooth sign) and mu = sigma^2 (smooth "is
      moving"), every start (from a stop or by a reversal) makes sigma jump, so the number of
      movements is (sum |sigma_k - sigma_{k-1}| + mu_last) / 2; exact in the limit, where
      sigma is -1, 0 or +1. Steps well below s count as stops, so s plays the role of the
      stop tolerance; exact mode's threshold has no smooth counterpart and is not applied.
    """
    from ..model.filters import smooth_abs, smooth_sign

    dy = y - ms.y_prev
    sigma = smooth_sign(dy, scale)
    turn = smooth_abs(sigma - ms.sigma, SIGMA_SCALE)
    new = SmoothMovementState(y, sigma, sigma * sigma, ms.turns + turn,
                              ms.distance + smooth_abs(dy, scale))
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


def moments_merge(a: Moments, b: Moments) -> Moments:
    return Moments(a.n + b.n, a.s1 + b.s1, a.s2 + b.s2)


def mean_std(m: Moments):
    """Mean and (population) standard deviation."""
    n = jnp.maximum(m.n, 1.0)
    mean = m.s1 / n
    var = jnp.maximum(m.s2 / n - mean * mean, 0.0)
    return mean, jnp.sqrt(var)


def _select(pred, a, b):
    import jax

    return jax.tree_util.tree_map(lambda u, v: jnp.where(pred, u, v), a, b)


def movements_numpy(y, threshold=0.0, stop_tol=STOP_TOL):
    """Reference implementation on a stored array of output samples (tests, measured GVO).

    Returns (amount, distance) with the same definitions as the scan. y[0] is compared
    against the steady state 0 only if ``y`` starts with it; pass the series as measured.
    """
    import numpy as np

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
