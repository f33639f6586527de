"""Pure step functions for the non-linear and linear filter blocks.

Each non-linear block has two modes, chosen by the *static* argument ``mode``:

- ``"exact"``: the true, non-smooth block (what reproduces the paper);
- ``"smooth"``: a piecewise-quadratic relaxation with a ``temperature`` T (pu: each corner
  is rounded over [-T, T] and exact outside it) that tends to the exact block as T falls,
  and through which gradients flow, widths included (docs/model.md section 7).

The relaxations are built from one smooth ramp ``relu_T`` (see ``smooth_relu``).
They are exact at zero width: a dead zone or play operator of width 0 is the identity in
both modes, so switching a filter off never leaves a smoothing error behind.

Examples
--------
>>> import govjax  # enables float64
>>> from govjax.model.filters import dead_zone, play
>>> round(float(dead_zone(0.0003, 0.0001)), 12)
0.0002
>>> float(play(0.0, 0.001, 0.0002))       # previous output 0, input 0.001, band 0.0002
0.0009
"""

from __future__ import annotations

import jax.numpy as jnp

MODES = ("exact", "smooth", "smooth-sqrt", "smooth-softplus")
"""``smooth`` is the default relaxation (piecewise quadratic); the other two are kept so that
their cost and accuracy can be measured against it (benchmarks/smooth_mode.py)."""


def check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    return mode


def smooth_relu(x, temperature, mode: str = "smooth"):
    """A smooth ramp max(x, 0) with corner width ``temperature`` T (exact as T -> 0).

    - ``smooth`` (default): 0 for x <= -T, (x + T)^2 / (4 T) for |x| < T, x for x >= T.
      C1, exact outside [-T, T]: a play operator built from it is exact deep inside its band,
      so it does not creep step after step (a relaxation that is never exactly flat, such as
      the square-root one, leaks: inside a band of half width b it pulls the output towards
      the band's centre by ~T^2 / (4 b) every step, which over 100 steps a second undoes a
      backlash within seconds at T = 1e-5 pu). No exp, log or sqrt: cheapest in a tight loop.
    - ``smooth-sqrt``: (x + sqrt(x^2 + T^2)) / 2.
    - ``smooth-softplus``: T log(1 + exp(x / T)).
    Each satisfies r(x) - r(-x) = x, which makes a dead zone or play operator of width 0
    exactly the identity.
    """
    if mode == "smooth-sqrt":
        return 0.5 * (x + jnp.sqrt(x * x + temperature * temperature))
    if mode == "smooth-softplus":
        return temperature * jnp.logaddexp(0.0, x / temperature)
    inner = (x + temperature) ** 2 / (4.0 * temperature)
    return jnp.where(x >= temperature, x, jnp.where(x <= -temperature, 0.0, inner))


def relu(x, mode: str = "exact", temperature=0.0):
    if mode == "exact":
        # a compare and select, not jnp.maximum: XLA's max propagates NaN, which on CPU is a
        # multi-instruction sequence; with finite inputs (validated) both give the same bits
        return jnp.where(x > 0.0, x, 0.0)
    return smooth_relu(x, temperature, mode)


def smooth_abs(x, scale):
    """Huber-type smooth |x|: x^2 / (2 s) for |x| < s, |x| - s/2 beyond (zero at zero, C1)."""
    ax = jnp.abs(x)
    return jnp.where(ax < scale, x * x / (2.0 * scale), ax - 0.5 * scale)


def smooth_sign(x, scale):
    """Smooth sign: x / s clipped to [-1, 1] (continuous; exact for |x| >= s)."""
    return jnp.clip(x / scale, -1.0, 1.0)


def absolute(x, mode: str = "exact", temperature=0.0):
    if mode == "exact":
        return jnp.abs(x)
    return smooth_abs(x, temperature)


def clip(v, lo, hi, mode: str = "exact", temperature=0.0):
    """clip(v, lo, hi) = v - relu(v - hi) + relu(lo - v) (needs lo <= hi).

    In smooth mode with lo == hi the two ramps cancel exactly and the result is lo.
    """
    if mode == "exact":
        # compare-and-select (see ``relu``): same result as jnp.clip for finite inputs
        v = jnp.where(v < lo, lo, v)
        return jnp.where(v > hi, hi, v)
    return v - smooth_relu(v - hi, temperature, mode) + smooth_relu(lo - v, temperature, mode)


def dead_zone(e, half_width, mode: str = "exact", temperature=0.0):
    """Dead zone of half width E_dz (pu), docs/model.md: e - E if e > E, e + E if e < -E, else 0.

    Written as relu(e - E) - relu(-e - E), which in smooth mode keeps E inside the formula
    (so d/dE is nonzero and right) and is exactly e at E = 0.
    """
    return relu(e - half_width, mode, temperature) - relu(-e - half_width, mode, temperature)


def play(previous, x, width, mode: str = "exact", temperature=0.0):
    """Play operator (backlash) of total band width ``width`` (pu), docs/model.md:

    out[k] = clip(out[k-1], x[k] - width/2, x[k] + width/2).

    Used for the floating dead zone E_fdz on the error and for the mechanical backlash By
    on the servo output. Width 0 gives out = x in both modes.
    """
    half = 0.5 * width
    return clip(previous, x - half, x + half, mode, temperature)


def lag_coefficient(dt, time_constant):
    """a = exp(-dt / T) of a first-order lag 1/(T s + 1) discretised exactly for a held input.

    T = 0 gives a = 0 (the block becomes a pass-through). Safe to differentiate at T = 0.
    """
    tc = jnp.asarray(time_constant, dtype=jnp.float64)
    positive = tc > 0.0
    safe = jnp.where(positive, tc, 1.0)
    return jnp.where(positive, jnp.exp(-dt / safe), 0.0)


def first_order(previous, x, a):
    """One step of the linear filter F_f(s) = 1 / (T_f s + 1) (paper eq. (1)).

    out[k] = a out[k-1] + (1 - a) x[k], a = exp(-dt/T_f): exact for an input held over the
    step that ends at sample k, and a pure pass-through when T_f = 0 (a = 0), so an off
    filter adds no delay.
    """
    return a * previous + (1.0 - a) * x
