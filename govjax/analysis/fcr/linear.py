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
from ...model.governor import GovernorParams, Mechanics, as_jnp
from ...model.turbine import HydroTurbine
from .products import (D_TIME_CONSTANT, F0, MARGIN_FACTOR, PERIODS,
                       SINE_AMPLITUDE_HZ, STABILITY_RADIUS, T_FME_S, product)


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
    p = as_jnp(params)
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
def measurement_response(w, t_fme=T_FME_S):
    """F_FME(jw) = 1 / (1 + jw T_FME) (§4.4, Eq. 33): the frequency measurement of an internally
    injected test signal; 1 for T_FME = 0 (an external signal, or equipment already in F)."""
    return 1.0 / (1.0 + 1j * jnp.asarray(w, jnp.float64) * t_fme)


def disturbance_response(w):
    """D(jw) = 1 / (70 jw + 1) (Req. 9)."""
    return 1.0 / (D_TIME_CONSTANT * 1j * jnp.asarray(w, jnp.float64) + 1.0)


def stability_curve(f, w, prod="fcr-n", t_fme=0.0):
    """|1 + F F_FME G_stab| over w (Req. 8, Eq. 10); ``f`` without the measurement lag."""
    return jnp.abs(1.0 + f * measurement_response(w, t_fme) * product(prod).stability_grid.response(w))


def performance_curve(f, w, prod="fcr-n", t_fme=0.0, k_dyn=1.0):
    """0.95 |G_perf / (1 + (F F_FME / K_dyn) G_perf)| |D| over w (Req. 9: must stay below 1)."""
    g = product(prod).performance_grid.response(w)
    fm = f * measurement_response(w, t_fme) / k_dyn
    return MARGIN_FACTOR * jnp.abs(g / (1.0 + fm * g) * disturbance_response(w))


def axis_crossings(f, w, prod="fcr-n", t_fme=0.0) -> np.ndarray:
    """Re of every crossing of the negative real axis by F F_FME G_stab on the grid w (numpy;
    linear interpolation between grid points; the Req. 8 pass test wants each > -0.5915)."""
    lo = np.asarray(f) * np.asarray(measurement_response(w, t_fme)) \
        * np.asarray(product(prod).stability_grid.response(w))
    im, re = lo.imag, lo.real
    k = np.nonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)[0]
    x = re[k] + (re[k + 1] - re[k]) * im[k] / (im[k] - im[k + 1])
    return x[x < 0.0]


WIDE_GRID = np.geomspace(1e-5, 1e3, 200_001)
"""Angular frequencies [rad/s] of the winding-number count (far beyond the tested periods)."""


def encirclements(params: GovernorParams, prod="fcr-n", *, mech: Mechanics = Mechanics(),
                  turbine=HydroTurbine(), t_fme=T_FME_S, filters_mode="describing") -> int:
    """Clockwise encirclements of -1 by the whole Nyquist curve of F F_FME G_stab, w from -inf to
    inf: with F and G stable, the number of unstable poles of the closed loop (Nyquist).

    Counted as -2 x the unwrapped change of arg(1 + F G) from w = 1e-5 to 1e3 rad/s over 2 pi:
    at both ends 1 + F G is real and positive (F(0) G(0) > 0; F G -> 0 at high w).
    The unit's own loop (F stable) is checked separately (``model.linear.stability``).
    """
    w = WIDE_GRID
    f = np.asarray(unit_response(params, w, mech=mech, turbine=turbine, prod=prod,
                                 filters_mode=filters_mode))
    lo = 1.0 + f * np.asarray(measurement_response(w, t_fme)) \
        * np.asarray(product(prod).stability_grid.response(w))
    ph = np.unwrap(np.angle(lo))
    return int(round(-(ph[-1] - ph[0]) / math.pi))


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
    """Req. 9: 1 - max_w 0.95 |D G_perf / (1 + F G_perf)| (fraction of the allowed deviation)."""


def margins_from_response(f, w, prod="fcr-n", temperature=None, t_fme=0.0) -> FcrMargins:
    """Req. 8 (distance) and 9 margins of a given F on the grid w (hard min, or a smooth one);
    F F_FME with the measurement lag ``t_fme`` [s] (0: ``f`` is used as it is)."""
    pr = product(prod)
    stab = _soft_min(stability_curve(f, w, pr, t_fme), temperature) \
        - STABILITY_RADIUS * MARGIN_FACTOR
    perf = _soft_min(1.0 - performance_curve(f, w, pr, t_fme), temperature)
    return FcrMargins(stab, perf)


def fcr_margins(params: GovernorParams, prod="fcr-n", *, mech: Mechanics = Mechanics(),
                turbine=HydroTurbine(), filters_mode: str = "describing", n_grid: int = 400,
                temperature: Optional[float] = None, t_fme: float = T_FME_S,
                mode_shifting: bool = False) -> FcrMargins:
    """Differentiable (jax) Req. 8 stability and Req. 9 performance margins of ``params``.

    The linear F(jw) (``unit_response``, no backlash) on a fixed log grid of ``n_grid`` points over
    the tested periods 10 ... 300 s; the minimum over the grid is hard (``temperature=None``;
    its gradient is that of the worst grid point) or the smooth lower bound
    -T logsumexp(-x/T) (``temperature`` in the margin's units, e.g. 0.01). Jit/grad/vmap over
    ``params``; the other arguments are static. ``t_fme``: the measurement lag F_FME [s] (the
    document's default 1 s; 0 leaves it out). FCR-D over 10 ... 70 s (``mode_shifting``: 300 s).
    The distance to -1 only: the encirclement test is ``encirclements``.

    >>> import jax, govjax
    >>> g = jax.grad(lambda kp: fcr_margins(govjax.GovernorParams(kp=kp)).performance)(1.0)
    >>> bool(g > 0)   # a stronger proportional gain helps FCR-N performance
    True
    """
    pr = product(prod)
    per = pr.periods(mode_shifting)
    w = jnp.asarray(frequency_grid(n_grid, (min(per), max(per))))
    f = unit_response(params, w, mech=mech, turbine=turbine, prod=pr, filters_mode=filters_mode)
    return margins_from_response(f, w, pr, temperature, t_fme)
