"""The linear side of the FCR check: describing functions of the dead zones, the analytic unit
response F(jw), the frequency grid, and the Req. 8 / Req. 9 curves and margins.

F(jw) is the normalised unit response of the package's docstring: 1 at w -> 0, the governor
(``model.governor``'s chain without the backlash) times the turbine (``model.turbine``).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from ...model import filters
from ...model.governor import GovernorParams, Mechanics
from ...model.turbine import HydroTurbine
from .products import (D_TIME_CONSTANT, F0, MARGIN_FACTOR, PERIODS, SINE_AMPLITUDE_HZ,
                       STABILITY_RADIUS, product)


# ----------------------------------------------------------------------------- describing functions
def describing_dead_zone(half_width, amplitude, centre=0.0, n: int = 4096):
    """First-harmonic gain of the dead zone for the input centre + amplitude sin(theta) (real).

    Closed form for centre 0: 1 - (2/pi)(asin(r) + r sqrt(1 - r^2)), r = E_dz/A (0 for r >= 1).
    Otherwise a midpoint sum over one period (n points); 1 when the dead zone is never entered.
    Differentiable in the half width (jnp).
    """
    d = jnp.asarray(half_width, jnp.float64)
    if centre == 0.0:
        r = jnp.clip(d / amplitude, 0.0, 1.0)
        return 1.0 - (2.0 / math.pi) * (jnp.arcsin(r) + r * jnp.sqrt(1.0 - r * r))
    th = (np.arange(n) + 0.5) * (2.0 * math.pi / n)
    x = centre + amplitude * np.sin(th)
    out = filters.dead_zone(jnp.asarray(x), d)
    return (2.0 / n) * jnp.sum(out * np.sin(th)) / amplitude


def describing_play(width, amplitude):
    """Describing function (complex) of the play operator of total band width ``width``.

    u = (width/2)/A: Re = 1/2 + (asin(1 - 2u) + 2 (1 - 2u) sqrt(u (1 - u))) / pi,
    Im = -(4 u / pi)(1 - u); 0 for u >= 1 (the output never moves). Equal to the paper's eq. (14)
    (``formulas.describing_floating_dead_zone``); independent of the input's centre.
    Written so that d/dwidth is finite at width 0 (where it is 0 for Re and -2/(pi A) for Im).
    """
    u = jnp.asarray(width, jnp.float64) * 0.5 / amplitude
    inside = (u > 0.0) & (u < 1.0)
    us = jnp.where(inside, u, 0.5)
    q = 1.0 - 2.0 * us
    re = 0.5 + (jnp.arcsin(q) + 2.0 * q * jnp.sqrt(us * (1.0 - us))) / math.pi
    re = jnp.where(inside, re, jnp.where(u <= 0.0, 1.0, 0.0))
    uc = jnp.clip(u, 0.0, 1.0)
    im = -(4.0 * uc / math.pi) * (1.0 - uc)
    return re + 1j * im


# ----------------------------------------------------------------------------- analytic F(jw)
FILTER_MODES = ("describing", "ignore")


def unit_response(params: GovernorParams, w, *, mech: Mechanics = Mechanics(),
                  turbine=HydroTurbine(), prod="fcr-n", filters_mode: str = "describing"):
    """Linear normalised unit response F(jw) (complex, jnp) of the settings, backlash left out.

    F = bp * Ff C L e^(-jw Td) / (1 + bp C L e^(-jw Td)) * turbine(jw), with C = Kp + Ki/s,
    L = 1/(Ty s + 1), Ff = 1/(Tf s + 1) * N_dz * N_fdz, where N_dz, N_fdz are the describing
    functions of the dead zone and floating dead zone at the sine test's amplitude (0.1 Hz) and
    centre (``filters_mode="describing"``) or 1 (``"ignore"``). With both filters on, the product
    of their describing functions is an approximation (exact with one of them, as in the paper).
    """
    if filters_mode not in FILTER_MODES:
        raise ValueError(f"filters_mode must be one of {FILTER_MODES}, got {filters_mode!r}")
    pr = product(prod)
    p = GovernorParams(*[jnp.asarray(v, jnp.float64) for v in params])
    s = 1j * jnp.asarray(w, jnp.float64)
    c = p.kp + p.ki / s
    lag = 1.0 / (mech.ty * s + 1.0)
    delay = jnp.exp(-mech.td * s)
    ff = 1.0 / (p.tf * s + 1.0)
    if filters_mode == "describing":
        amp = SINE_AMPLITUDE_HZ / F0
        ff = ff * describing_dead_zone(p.dead_zone, amp, pr.centre_error_pu) \
            * describing_play(p.floating_dead_zone, amp)
    loop = c * lag * delay
    return p.bp * ff * loop / (1.0 + p.bp * loop) * turbine.tf(s) / turbine.steady_gain


def frequency_grid(n: int = 400, periods=(PERIODS[0], PERIODS[-1])):
    """Angular frequencies [rad/s], log-spaced over the tested periods (10 ... 300 s).

    Reading: the requirements are checked over the tested range only (as the TSOs' evaluation
    of F from sine tests at these periods implies); nothing outside it is assessed.
    """
    return np.geomspace(2.0 * math.pi / periods[1], 2.0 * math.pi / periods[0], n)


# ----------------------------------------------------------------------------- requirements 8 and 9
def disturbance_response(w):
    """D(jw) = 1 / (70 jw + 1) (Req. 9)."""
    return 1.0 / (D_TIME_CONSTANT * 1j * jnp.asarray(w, jnp.float64) + 1.0)


def stability_curve(f, w, prod="fcr-n"):
    """|1 + F G_stab| over w (Req. 8)."""
    return jnp.abs(1.0 + f * product(prod).stability_grid.response(w))


def performance_curve(f, w, prod="fcr-n"):
    """0.95 |G_perf / (1 + F G_perf)| |D| over w (Req. 9: must stay below 1)."""
    g = product(prod).performance_grid.response(w)
    return MARGIN_FACTOR * jnp.abs(g / (1.0 + f * g) * disturbance_response(w))


def _soft_min(x, temperature):
    if temperature is None:
        # not jnp.min: its derivative picks the elements equal to the minimum, and under jit XLA
        # may recompute x a rounding apart, leaving none (a zero gradient, seen with jacfwd)
        return x[jnp.argmin(x)]
    # -T logsumexp(-x/T) <= min(x): conservative for a constraint margin >= 0
    return -temperature * jax.nn.logsumexp(-x / temperature)


class FcrMargins(NamedTuple):
    """Linear margins (>= 0 passes; jnp scalars)."""

    stability: Any
    """Req. 8: min_w |1 + F G_stab| - 0.43 * 0.95 (in the Nyquist plane's units)."""
    performance: Any
    """Req. 9: 1 - max_w 0.95 |D G_perf / (1 + F G_perf)| (fraction of the allowed deviation);
    None for FCR-D (its performance is Req. 2 and 3)."""


def margins_from_response(f, w, prod="fcr-n", temperature=None) -> FcrMargins:
    """Req. 8 and 9 margins of a given F on the grid w (hard min, or a smooth one)."""
    pr = product(prod)
    stab = _soft_min(stability_curve(f, w, pr), temperature) - STABILITY_RADIUS * MARGIN_FACTOR
    perf = None
    if pr.performance_grid is not None:
        perf = _soft_min(1.0 - performance_curve(f, w, pr), temperature)
    return FcrMargins(stab, perf)


def fcr_margins(params: GovernorParams, prod="fcr-n", *, mech: Mechanics = Mechanics(),
                turbine=HydroTurbine(), filters_mode: str = "describing", n_grid: int = 400,
                temperature: Optional[float] = None) -> FcrMargins:
    """Differentiable (jax) Req. 8 stability and Req. 9 performance margins of ``params``.

    The linear F(jw) (``unit_response``, no backlash) on a fixed log grid of ``n_grid`` points over
    the tested periods 10 ... 300 s; the minimum over the grid is hard (``temperature=None``;
    its gradient is that of the worst grid point) or the smooth lower bound
    -T logsumexp(-x/T) (``temperature`` in the margin's units, e.g. 0.01). Jit/grad/vmap over
    ``params``; the other arguments are static.

    >>> import jax, govjax
    >>> g = jax.grad(lambda kp: fcr_margins(govjax.GovernorParams(kp=kp)).performance)(1.0)
    >>> bool(g > 0)   # a stronger proportional gain helps FCR-N performance
    True
    """
    w = jnp.asarray(frequency_grid(n_grid))
    f = unit_response(params, w, mech=mech, turbine=turbine, prod=prod, filters_mode=filters_mode)
    return margins_from_response(f, w, prod, temperature)
