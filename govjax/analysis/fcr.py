"""Nordic FCR-N and FCR-D prequalification checks (issue 7).

Reference: the Nordic TSOs' "Technical Requirements for Frequency Containment Reserve Provision in
the Nordic Synchronous Area" (in force from 2023-09-01, updated 2025-03-28). The requirement
numbers (Req. 1, 2, 3, 4, 8, 9) and the constants below are those quoted in govjax's issue 7;
the published document itself was not at hand when this module was written, so where it is
ambiguous the reading chosen here is written next to the code (search for "Reading:").

What is checked, for any ``GovernorParams`` (plus ``Mechanics`` and a turbine model):

- FCR-N  Req. 1: stationary activation in the step sequence 50.0 / 49.95 / 50.0 / 49.9 / 50.1 /
  50.0 Hz, within -5 % / +20 % of the theoretical activation (mirrored for 50.1 Hz).
- FCR-D  Req. 2: activated power 7.5 s after the start of a 0.24 Hz/s ramp >= 0.86 of the
  theoretical steady state; Req. 3: activated energy in those 7.5 s >= 3.2 s times it;
  Req. 4: deactivation (mirror of Req. 2 and 3 on the ramp back).
- Both   Req. 8 (stability): min over w of |1 + F(jw) G_stab(jw)| >= 0.43 * 0.95.
- FCR-N  Req. 9 (performance): 0.95 |G_perf / (1 + F G_perf)| < |1 / D(jw)|, D(s) = 1/(70 s + 1).

Two routes to the normalised unit response F(jw), side by side:

- *simulated* sine tests with govjax's exact non-linear step functions (backlash, dead zone,
  floating dead zone, linear filter, delay), i.e. what a real test would see, with gain and phase
  from a least-squares sine fit; and
- the *linear* analytic F(jw) of the same settings without the mechanical backlash: PI with droop
  feedback, servo lag, delay exp(-jw Td), the linear filter 1/(Tf s + 1) and the turbine. The dead
  zone and the floating dead zone have no linear part; they enter as their describing function at
  the test's own amplitude (0.1 Hz) and centre (``filters_mode="describing"``, default) or are
  left out (``filters_mode="ignore"``). Both filters act on the test signal itself (they are
  first in the chain), so the describing function is then the *exact* first harmonic of what
  the simulated test sees; only the backlash in the loop is approximated away. Their difference is what the
  backlash costs; the difference between "describing" and "ignore" is what the dead zones cost.

Normalisation (stated once, used everywhere)
--------------------------------------------
Governor units as in docs/model.md: error e = -(f - 50)/50 pu, GVO y in pu of stroke, static gain
dy = e / bp. The turbine's static gain is 1 (dP in pu of rated power per pu of stroke), so the
unit's FCR capacity for a product with activation df_FCR (0.1 Hz FCR-N, 0.4 Hz FCR-D) is

    dP_ss,theoretical = (df_FCR / 50) / bp    [pu of rated power]

(0.05 pu for FCR-N and 0.2 pu for FCR-D at bp = 0.04). No power or stroke limits are modelled.
F(jw) = (A_P / A_f) (df_FCR / dP_ss,theoretical) e^(j phase) is then bp * (y/e)(jw) * turbine(jw),
1 at w -> 0, independent of the product (only the dead zone's describing function depends on the
test's centre frequency).

Reading: the FCR-D input band. A unit delivers FCR-D in a band (49.9 ... 49.5 Hz upwards,
50.1 ... 50.5 Hz downwards) and is fully activated at its far edge. govjax's governor has one
droop around 50 Hz and no limiter, so every test here clips the frequency fed to the governor to
the product's band (FCR-N 49.9 ... 50.1 Hz; no FCR-N test leaves it). Only the ramp to 49.0 Hz
(51.0 Hz) is affected: with the clip its activation equals the ramp to 49.5 Hz (50.5 Hz).
Each test starts in the steady state at its initial frequency (``steady_state``), with the play
operators (floating dead zone, backlash) engaged as if the unit had come there from 50 Hz.

Readings (where the quoted requirements leave room; each is also at its code)
-----------------------------------------------------------------------------
- The 0.95 factors of Req. 8 and 9 are leniencies: min |1 + F G| >= 0.95 x 0.43 and
  0.95 |G/(1 + F G)| < |1/D|. Margins: Req. 8 min |1 + F G| - 0.4085;
  Req. 9 1 - max 0.95 |D G/(1 + F G)|.
- Req. 8 and 9 are assessed over the tested periods 10 ... 300 s (400 log-spaced points); the
  simulated F is interpolated between the ten tested periods (log gain and phase linear in log w).
- Sine tests: 1200 s per period, the last 5/5/.../3/2 periods fitted (sine + constant + linear
  drift); the >= 600 s before them let the start transient (droop-loop time constant ~60-70 s for
  Table 3's settings) die out. Phase: of dP against the control error -df, unwrapped from 300 s.
- Req. 1: each level is the mean of the last 60 s of its 5 min hold, relative to the 50.0 Hz level
  after the 49.95 Hz pre-step; 49.9 Hz must give 0.95 ... 1.20 of the capacity, 50.1 Hz -1.20 ...
  -0.95. Req. 1 is checked on the simulated test only.
- Req. 2, 3: 7.5 s counted from the start of the ramp, energy = integral of the activated power
  from the ramp's start (the hydro turbine's initial inverse response counts against it); both
  ramps (to 49.5 and 49.0 Hz) are run and the worse counts.
- Req. 4 (deactivation): Req. 2 and 3 mirrored on the ramp back to 49.9 Hz after 600 s at
  49.5 Hz: power given back within 7.5 s >= 0.86 capacity, its energy >= 3.2 s capacity.
- Req. 9 is FCR-N only; FCR-D's performance is Req. 2-4. FCR-D's Req. 8 uses G_stab with
  dP 1450 MW, df 0.4 Hz.

Example
-------
>>> import govjax
>>> from govjax import fcr
>>> m = fcr.fcr_margins(govjax.GovernorParams(kp=5.0, ki=10 / 12))   # Table 3, row 4
>>> round(float(m.stability), 3), round(float(m.performance), 3)     # both pass (>= 0)
(0.088, 0.373)
>>> m = fcr.fcr_margins(govjax.GovernorParams())                     # Table 1: both fail
>>> round(float(m.stability), 3), round(float(m.performance), 3)
(-0.047, -0.377)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from ..model import filters
from ..model import governor as gv
from ..model.governor import GovernorParams, Mechanics

F0 = 50.0
"""Nominal frequency f0 [Hz]."""
KF = 0.01
"""K_f, load frequency dependence of the grid model [pu/Hz]."""
PERIODS = (10.0, 15.0, 25.0, 40.0, 50.0, 60.0, 70.0, 90.0, 150.0, 300.0)
"""Sine-test periods [s]."""
STATIONARY_PERIODS = (5, 5, 5, 5, 5, 5, 5, 5, 3, 2)
"""Stationary periods recorded (and fitted) at each test period."""
SINE_AMPLITUDE_HZ = 0.1
"""Sine-test amplitude [Hz] (+-100 mHz)."""
STABILITY_RADIUS = 0.43
"""Req. 8: radius of the circle around -1 that the Nyquist curve of F G_stab must stay out of."""
MARGIN_FACTOR = 0.95
"""Req. 8 and 9: 0.95 of the requirement is accepted (as quoted in issue 7)."""
D_TIME_CONSTANT = 70.0
"""Req. 9: D(s) = 1 / (70 s + 1) [s]."""
RAMP_RATE_HZ_S = 0.24
"""FCR-D ramp tests: 0.24 Hz/s."""
REQ2_FRACTION = 0.86
REQ2_TIME_S = 7.5
REQ3_ENERGY_S = 3.2
REQ1_BAND = (0.95, 1.20)
"""Req. 1: stationary FCR-N activation within -5 % / +20 % of the theoretical."""


# ----------------------------------------------------------------------------- grid and products
@dataclass(frozen=True)
class GridModel:
    """G(jw) = (dP_FCR / df_FCR) (f0 / S_n) / (2 H jw + K_f f0): the Nordic grid seen by FCR.

    Input: FCR power in units of dP_FCR; output: frequency in units of df_FCR (both normalised).
    """

    dp_mw: float
    df_hz: float
    sn_mw: float
    h_s: float

    def response(self, w):
        w = jnp.asarray(w, jnp.float64)
        return (self.dp_mw / self.df_hz) * (F0 / self.sn_mw) / (2.0 * self.h_s * 1j * w + KF * F0)

    def as_dict(self) -> dict:
        return dict(dp_mw=self.dp_mw, df_hz=self.df_hz, sn_mw=self.sn_mw, h_s=self.h_s,
                    f0_hz=F0, kf_pu_per_hz=KF)


FCR_N_PERFORMANCE = GridModel(600.0, 0.1, 42_000.0, 190_000.0 / 42_000.0)
FCR_N_STABILITY = GridModel(600.0, 0.1, 23_000.0, 120_000.0 / 23_000.0)
FCR_D_PERFORMANCE = GridModel(1450.0, 0.4, 42_000.0, 190_000.0 / 42_000.0)
FCR_D_STABILITY = GridModel(1450.0, 0.4, 23_000.0, 120_000.0 / 23_000.0)


@dataclass(frozen=True)
class Product:
    """One FCR product and the parameters of its tests."""

    name: str
    df_fcr_hz: float
    """Frequency deviation of full activation, df_FCR [Hz]."""
    centre_hz: float
    """Centre of the sine tests [Hz]."""
    direction: int
    """+1: activates upwards (for a falling frequency), -1 downwards, 0 both (FCR-N)."""
    band_hz: tuple
    """Frequencies fed to the governor are clipped to this band (see the module's Reading)."""
    stability_grid: GridModel
    performance_grid: Optional[GridModel]
    """Req. 9 grid; None where the product's performance is the ramp tests (FCR-D)."""

    def capacity_pu(self, bp):
        """dP_ss,theoretical = (df_FCR / 50) / bp [pu of rated power] (static turbine gain 1)."""
        return (self.df_fcr_hz / F0) / bp

    @property
    def centre_error_pu(self) -> float:
        return -(self.centre_hz - F0) / F0


PRODUCTS = {
    "fcr-n": Product("fcr-n", 0.1, 50.0, 0, (49.9, 50.1), FCR_N_STABILITY, FCR_N_PERFORMANCE),
    "fcr-d-up": Product("fcr-d-up", 0.4, 49.7, 1, (49.5, 49.9), FCR_D_STABILITY, None),
    "fcr-d-down": Product("fcr-d-down", 0.4, 50.3, -1, (50.1, 50.5), FCR_D_STABILITY, None),
}


def product(name) -> Product:
    if isinstance(name, Product):
        return name
    try:
        return PRODUCTS[name]
    except KeyError:
        raise ValueError(f"unknown FCR product {name!r}; choose one of {sorted(PRODUCTS)}") from None


def disturbance_response(w):
    """D(jw) = 1 / (70 jw + 1) (Req. 9)."""
    return 1.0 / (D_TIME_CONSTANT * 1j * jnp.asarray(w, jnp.float64) + 1.0)


# ----------------------------------------------------------------------------- turbine
@dataclass(frozen=True)
class HydroTurbine:
    """dP = (1 - Tw s) / (1 + 0.5 Tw s) dY, dP in pu of rated power (the paper's plant with K = 1).

    ``step`` is exact for a GVO that is linear between samples (first-order hold):
    dP = 3 q - 2 y with q = y / (1 + 0.5 Tw s). Reading: not ``grid.plant_step``, whose lag sees
    the GVO held over the step *ending* at the sample while its direct term -2 y does not; that
    half-step misalignment costs 0.46 % of |F| at T = 10 s with dt = 0.01 s (0.004 % here).

    A turbine model is any hashable object with ``tf(s)`` (jnp, complex), ``init(y0)``,
    ``step(state, y, dt) -> (state, dP)``, ``steady_gain`` (the normalisation assumes 1) and
    ``as_dict()``; pass another one to use another turbine.
    """

    tw: float = 1.5
    """T_w, water time constant [s]; 0 = an ideal turbine dP = dY."""

    steady_gain = 1.0

    def tf(self, s):
        return (1.0 - self.tw * s) / (1.0 + 0.5 * self.tw * s)

    def init(self, y0):
        y0 = jnp.asarray(y0, jnp.float64)
        return (y0, y0)  # (lag state q, previous GVO) in steady state

    def step(self, state, y, dt):
        if self.tw == 0:
            return state, y
        q, y_prev = state
        tau = 0.5 * self.tw
        a = math.exp(-dt / tau)
        b = 1.0 - tau * (1.0 - a) / dt
        q = a * q + (1.0 - a) * y_prev + b * (y - y_prev)
        return (q, y), 3.0 * q - 2.0 * y

    def as_dict(self) -> dict:
        return dict(model="(1 - Tw s) / (1 + 0.5 Tw s)", tw_s=self.tw)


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


# ----------------------------------------------------------------------------- time-domain tests
def steady_state(p: GovernorParams, cfg: gv.StepConfig, e0) -> gv.GovState:
    """Governor state held at the constant error e0 [pu] (all-zero at e0 = 0).

    The play operators sit where a monotone approach from 0 leaves them: the floating dead zone's
    output trails its input by half its band, the servo output x leads the backlash output by By/2.
    """
    e0 = jnp.asarray(e0, jnp.float64)
    e1 = filters.dead_zone(e0, p.dead_zone)
    fdz = filters.play(jnp.zeros(()), e1, p.floating_dead_zone)
    y = fdz / p.bp
    x = y + jnp.sign(y) * 0.5 * cfg.by
    return gv.GovState(fdz, fdz, x / p.ki, x, y, jnp.full((cfg.buffer_len,), 1.0) * y)


@partial(jax.jit, static_argnames=("cfg", "turbine"))
def _run(p: GovernorParams, e, e0, cfg: gv.StepConfig, turbine):
    """dP [pu] of the unit driven by the error rows e [batch, n] from the steady state at e0.

    dP is relative to the initial steady state; row k's sample j is at t = j dt.
    """
    p = GovernorParams(*[jnp.asarray(v, jnp.float64) for v in p])
    c = gv.coefficients(p, cfg)
    s0 = steady_state(p, cfg, e0)
    q0 = turbine.init(s0.z)
    _, dp0 = turbine.step(q0, s0.z, cfg.dt)

    def one(row):
        def body(carry, ek):
            s, q = carry
            s, y = gv.governor_step(p, c, s, ek, cfg)
            q, dp = turbine.step(q, y, cfg.dt)
            return (s, q), dp - dp0

        return jax.lax.scan(body, (s0, q0), row)[1]

    return jax.vmap(one)(e)


def _error_pu(f_hz, pr: Product):
    lo, hi = pr.band_hz
    return -(np.clip(f_hz, lo, hi) - F0) / F0


def simulate_response(params: GovernorParams, f_hz, prod="fcr-n", *, mech: Mechanics = Mechanics(),
                      turbine=HydroTurbine(), dt: float = 0.01) -> np.ndarray:
    """dP [pu of rated power, relative to the start] for frequency profiles f_hz [batch, n] (Hz).

    Sampled every dt from t = 0; the unit starts in steady state at f_hz[:, 0] (one value for all
    rows); the governor sees the frequency clipped to the product's band.
    """
    pr = product(prod)
    f_hz = np.atleast_2d(np.asarray(f_hz, np.float64))
    e = _error_pu(f_hz, pr)
    if not np.all(e[:, 0] == e[0, 0]):
        raise ValueError("all profiles of one batch must start at the same frequency")
    cfg = gv.StepConfig.make(dt, mech, "exact")
    return np.asarray(_run(params, jnp.asarray(e), e[0, 0], cfg, turbine))


# --- sine tests
def sine_fit(t, x, period):
    """Least-squares fit x ~ R sin(w t + phi) + a + b t (the baseline: a constant and a drift).

    Returns (R, phi [rad]).
    """
    t = np.asarray(t, np.float64)
    w = 2.0 * math.pi / period
    tc = t - t.mean()
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), tc])
    coef, *_ = np.linalg.lstsq(a, np.asarray(x, np.float64), rcond=None)
    return float(np.hypot(coef[0], coef[1])), float(math.atan2(coef[1], coef[0]))


def sine_profiles(prod="fcr-n", dt: float = 0.01, duration: float = 1200.0):
    """Sine-test frequency profiles [len(PERIODS), n] [Hz] and the fit window of each period.

    f = centre - 0.1 sin(2 pi t / T): the control error -(f - 50)/50 is a sine starting at 0.
    Every row lasts ``duration``; the last ``STATIONARY_PERIODS`` periods are the recorded ones,
    what precedes them (at least 600 s, > 8 time constants of the droop loop's slowest mode for
    Table 3's settings) lets the start transient die out. Returns (t, f, [(i0, i1), ...]).
    """
    pr = product(prod)
    n = int(round(duration / dt))
    t = np.arange(n) * dt
    rows, windows = [], []
    for period, k in zip(PERIODS, STATIONARY_PERIODS):
        rows.append(pr.centre_hz - SINE_AMPLITUDE_HZ * np.sin(2.0 * math.pi * t / period))
        m = int(round(k * period / dt))
        if duration - k * period < 600.0 - 1e-9:
            raise ValueError("the sine-test duration leaves less than 600 s to settle")
        windows.append((n - m, n))
    return t, np.array(rows), windows


def sine_tests(params: GovernorParams, prod="fcr-n", *, mech: Mechanics = Mechanics(),
               turbine=HydroTurbine(), dt: float = 0.01, keep_series: bool = False) -> dict:
    """Simulated sine tests: F at each test period from the least-squares sine fit.

    |F| = (A_P / A_f)(|df_FCR| / |dP_ss,theoretical|), phase = the fitted phase of dP against the
    control error -df (negative when power lags), unwrapped over the periods from the longest.
    Returns dict(periods, gain, phase_deg, f (complex)).
    """
    pr = product(prod)
    t, f, windows = sine_profiles(pr, dt)
    dp = simulate_response(params, f, pr, mech=mech, turbine=turbine, dt=dt)
    cap = float(pr.capacity_pu(params.bp))
    gains, phases = [], []
    for i, (period, (i0, i1)) in enumerate(zip(PERIODS, windows)):
        r, phi = sine_fit(t[i0:i1], dp[i, i0:i1], period)
        gains.append((r / SINE_AMPLITUDE_HZ) * (pr.df_fcr_hz / cap))
        phases.append(phi)
    phases = np.asarray(phases)
    order = np.argsort(PERIODS)[::-1]            # longest period (phase ~ 0) first
    ph = np.empty_like(phases)
    ph[order] = np.unwrap(phases[order])
    if ph[order[0]] > math.pi:
        ph -= 2 * math.pi
    gains = np.asarray(gains)
    out = dict(periods=np.asarray(PERIODS), gain=gains, phase_deg=np.degrees(ph),
               f=gains * np.exp(1j * ph))
    if keep_series:
        out["series"] = dict(t=t, f_hz=f, dp=dp, windows=windows)
    return out


def interpolate_response(periods, f_points, w):
    """F between the tested periods: log-gain and unwrapped phase linear in log w (clamped ends)."""
    wp = 2.0 * math.pi / np.asarray(periods, np.float64)
    o = np.argsort(wp)
    lw = np.log(wp[o])
    g = np.interp(np.log(w), lw, np.log(np.abs(f_points[o])))
    ph = np.interp(np.log(w), lw, np.unwrap(np.angle(f_points[o])))
    return np.exp(g) * np.exp(1j * ph)


# --- FCR-N step sequence (Req. 1)
STEP_SEQUENCE = ((50.0, 30.0), (49.95, 30.0), (50.0, 300.0), (49.9, 300.0), (50.1, 300.0),
                 (50.0, 300.0))
"""FCR-N step test: (frequency [Hz], hold [s]); 49.95 Hz is the pre-step that engages backlash."""
STEADY_WINDOW_S = 60.0
"""Req. 1: the stationary level is the mean over the last 60 s of a hold (a reading)."""


def step_profile(dt: float = 0.01):
    n_each = [int(round(h / dt)) for _, h in STEP_SEQUENCE]
    f = np.concatenate([np.full(n, v) for (v, _), n in zip(STEP_SEQUENCE, n_each)])
    return np.arange(f.size) * dt, f, np.cumsum(n_each)


def evaluate_step_sequence(dp, dt, capacity, ends=None) -> dict:
    """Req. 1 from dP [pu] of the step sequence: stationary activations at 49.9 and 50.1 Hz.

    Reading: each activation is the mean over the last 60 s of its 5 min hold minus the mean over
    the last 60 s of the preceding 50.0 Hz hold (which follows the 49.95 Hz pre-step, so hysteresis
    is engaged as in a real test). The 49.9 Hz ratio must lie in [0.95, 1.20]; the 50.1 Hz one,
    mirrored (sign flipped), too. Margin = distance to the nearer edge (fraction of capacity).
    """
    if ends is None:
        ends = np.cumsum([int(round(h / dt)) for _, h in STEP_SEQUENCE])
    m = int(round(STEADY_WINDOW_S / dt))
    starts = np.concatenate([[0], ends[:-1]])
    level = [float(np.mean(dp[max(e - m, s):e])) for s, e in zip(starts, ends)]
    base = level[2]
    out = {}
    for key, idx, sign in (("49.9", 3, 1.0), ("50.1", 4, -1.0)):
        ratio = sign * (level[idx] - base) / capacity
        out[key] = dict(ratio=ratio, margin=min(ratio - REQ1_BAND[0], REQ1_BAND[1] - ratio))
    return out


# --- FCR-D ramp tests (Req. 2, 3, 4)
RAMP_PRE_S = 10.0
RAMP_HOLD_S = 600.0
RAMP_AFTER_S = 300.0


def ramp_profiles(prod="fcr-d-up", dt: float = 0.01):
    """FCR-D ramps at 0.24 Hz/s from the band's inner edge (49.9 / 50.1 Hz) to 49.5 / 50.5 Hz and to
    49.0 / 51.0 Hz: 10 s before, the ramp, hold until 610 s, ramp back at 0.24 Hz/s, 300 s after.

    Returns (t, f [2, n], t_activation_start, t_deactivation_start).
    """
    pr = product(prod)
    if pr.direction == 0:
        raise ValueError("ramp tests are FCR-D tests")
    inner = pr.band_hz[1] if pr.direction > 0 else pr.band_hz[0]
    n = int(round((RAMP_PRE_S + RAMP_HOLD_S + RAMP_AFTER_S) / dt))
    t = np.arange(n) * dt
    t0, t1 = RAMP_PRE_S, RAMP_PRE_S + RAMP_HOLD_S
    rows = []
    for depth in (0.4, 1.0):
        dev = np.minimum(RAMP_RATE_HZ_S * np.clip(t - t0, 0, None), depth)
        back = np.clip(depth - RAMP_RATE_HZ_S * (t - t1), 0.0, depth)
        dev = np.where(t < t1, dev, back)
        rows.append(inner - pr.direction * dev)
    return t, np.array(rows), t0, t1


def evaluate_ramp(t, dp_act, capacity, t0, t1=None) -> dict:
    """Req. 2, 3 (and 4 when t1 is given) from the activated power dp_act [pu] (positive = in
    the product's direction) of a ramp test starting at t0 (and ramping back at t1).

    Req. 2: dp_act(t0 + 7.5 s) / capacity >= 0.86.
    Req. 3: integral of dp_act over [t0, t0 + 7.5 s] / capacity >= 3.2 s.
    Reading of Req. 4 (deactivation): the same two criteria on the ramp back, for the power given
    back since t1: dp_act(t1) - dp_act(t1 + 7.5) >= 0.86 capacity, and its energy >= 3.2 s capacity.
    Margins: value - limit (fraction of capacity; seconds for the energies).
    """
    t = np.asarray(t)
    dt = t[1] - t[0]

    def at(tt):
        return float(np.interp(tt, t, dp_act))

    def energy(ta, sign, ref):
        m = (t >= ta - 1e-9) & (t <= ta + REQ2_TIME_S + 1e-9)
        return float(np.trapezoid(sign * (dp_act[m] - ref), dx=dt))

    out = dict(
        req2=at(t0 + REQ2_TIME_S) / capacity,
        req3_s=energy(t0, 1.0, 0.0) / capacity,
    )
    if t1 is not None:
        ref = at(t1)
        out["req4_power"] = (ref - at(t1 + REQ2_TIME_S)) / capacity
        out["req4_energy_s"] = energy(t1, -1.0, ref) / capacity
        out["steady_before_deactivation"] = ref / capacity
    return out


def ramp_tests(params: GovernorParams, prod="fcr-d-up", *, mech: Mechanics = Mechanics(),
               turbine=HydroTurbine(), dt: float = 0.01, keep_series: bool = False) -> dict:
    """Simulated FCR-D ramp tests; Req. 2 and 3 on both ramps (the worse counts), Req. 4 on the
    ramp back from 49.5 / 50.5 Hz (the 49.0 Hz ramp re-enters the band only after 2.1 s)."""
    pr = product(prod)
    t, f, t0, t1 = ramp_profiles(pr, dt)
    dp = simulate_response(params, f, pr, mech=mech, turbine=turbine, dt=dt) * pr.direction
    cap = float(pr.capacity_pu(params.bp))
    shallow = evaluate_ramp(t, dp[0], cap, t0, t1)
    deep = evaluate_ramp(t, dp[1], cap, t0)
    out = dict(shallow=shallow, deep=deep,
               req2=min(shallow["req2"], deep["req2"]),
               req3_s=min(shallow["req3_s"], deep["req3_s"]))
    if keep_series:
        out["series"] = dict(t=t, f_hz=f, dp_act=dp, t0=t0, t1=t1, capacity=cap)
    return out


# ----------------------------------------------------------------------------- the whole check
@dataclass
class Requirement:
    id: str
    name: str
    basis: str
    value: float
    limit: Any
    """a float, or (low, high) for relation "in" (Req. 1)"""
    relation: str
    passed: bool
    margin: float
    unit: str = ""
    note: str = ""

    def as_dict(self) -> dict:
        return dict(id=self.id, name=self.name, basis=self.basis, value=self.value,
                    limit=self.limit, relation=self.relation, passed=self.passed,
                    margin=self.margin, unit=self.unit, note=self.note)


def _req(id_, name, basis, value, limit, relation, unit="", note="", margin=None):
    value = float(value)
    if margin is None:
        margin = value - limit if relation.startswith(">") else limit - value
    passed = margin >= 0 if relation in (">=", "<=", "in") else margin > 0
    limit = tuple(float(v) for v in limit) if relation == "in" else float(limit)
    return Requirement(id_, name, basis, value, limit, relation, bool(passed), float(margin),
                       unit, note)


@dataclass
class FcrReport:
    product: str
    params: GovernorParams
    mech: Mechanics
    turbine: Any
    dt: float
    requirements: list
    sine: Optional[dict]
    linear: dict
    steps: Optional[dict] = None
    ramps: Optional[dict] = None
    extra: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """All requirements of the simulated tests (what a prequalification would see)."""
        return all(r.passed for r in self.requirements if r.basis != "linear")

    def requirement(self, id_, basis="simulated"):
        for r in self.requirements:
            if r.id == id_ and r.basis == basis:
                return r
        raise KeyError((id_, basis))

    def as_dict(self) -> dict:
        pr = product(self.product)
        d = dict(
            product=self.product,
            settings={k: float(v) for k, v in self.params._asdict().items()},
            mechanics=self.mech._asdict(),
            turbine=self.turbine.as_dict(),
            numerics=dict(dt_s=self.dt, integration="govjax exact step functions (ZOH)",
                          sine_fit="least squares, sine + constant + linear drift",
                          sine_settle_s="1200 s per period minus the stationary periods (>= 600 s)"),
            normalisation=dict(
                capacity_pu=float(pr.capacity_pu(self.params.bp)),
                text=f"dP_ss,theoretical = (df_FCR / 50) / bp = ({pr.df_fcr_hz} / 50) / "
                     f"{float(self.params.bp):g} pu of rated power (turbine static gain 1)"),
            grids=dict(stability=pr.stability_grid.as_dict(),
                       performance=pr.performance_grid.as_dict() if pr.performance_grid else None),
            passed=self.passed,
            passed_linear=all(r.passed for r in self.requirements if r.basis == "linear"),
            requirements=[r.as_dict() for r in self.requirements],
        )
        if self.sine is not None:
            d["sine_tests"] = [
                dict(period_s=float(T), gain=float(g), phase_deg=float(ph),
                     gain_linear=float(gl), phase_linear_deg=float(pl))
                for T, g, ph, gl, pl in zip(self.sine["periods"], self.sine["gain"],
                                            self.sine["phase_deg"], self.linear["gain_at_periods"],
                                            self.linear["phase_deg_at_periods"])]
        if self.ramps is not None:
            d["ramp_tests"] = {k: v for k, v in self.ramps.items() if k != "series"}
        if self.steps is not None:
            d["step_test"] = {k: v for k, v in self.steps.items() if k != "series"}
        return d


def _frequency_requirements(f, w, pr: Product, basis: str, note: str) -> list:
    out = []
    st = np.asarray(stability_curve(f, w, pr))
    k = int(np.argmin(st))
    out.append(_req("Req. 8", "stability: min |1 + F G_stab|", basis, st[k],
                    STABILITY_RADIUS * MARGIN_FACTOR, ">=",
                    note=f"{note}; worst at T = {2 * math.pi / w[k]:.1f} s; "
                         f"limit 0.95 x 0.43"))
    if pr.performance_grid is not None:
        pc = np.asarray(performance_curve(f, w, pr))
        k = int(np.argmax(pc))
        out.append(_req("Req. 9", "performance: max 0.95 |D G_perf / (1 + F G_perf)|", basis, pc[k],
                        1.0, "<", note=f"{note}; worst at T = {2 * math.pi / w[k]:.1f} s"))
    return out


def assess(params: GovernorParams = GovernorParams(), prod="fcr-n", *,
           mech: Mechanics = Mechanics(), turbine=HydroTurbine(), dt: float = 0.01,
           simulate: bool = True, keep_series: bool = False, n_grid: int = 400) -> FcrReport:
    """Every requirement of the product for the settings: simulated tests and the linear F(jw).

    Requirements on the basis "simulated" come from the non-linear time-domain tests (what a
    prequalification test would see); "linear" from the analytic F(jw) without backlash (dead
    zones by their describing function at the test amplitude).
    """
    gv.validate_settings(params, mech)
    pr = product(prod)
    w = frequency_grid(n_grid)
    wp = 2.0 * math.pi / np.asarray(PERIODS)
    f_lin = np.asarray(unit_response(params, w, mech=mech, turbine=turbine, prod=pr))
    f_lin_p = np.asarray(unit_response(params, wp, mech=mech, turbine=turbine, prod=pr))
    f_lin_ign = np.asarray(unit_response(params, w, mech=mech, turbine=turbine, prod=pr,
                                         filters_mode="ignore"))
    order = np.argsort(wp)
    ph_p = np.empty(len(wp))
    ph_p[order] = np.unwrap(np.angle(f_lin_p[order]))
    linear = dict(w=w, f=f_lin, f_ignore_dead_zones=f_lin_ign, gain_at_periods=np.abs(f_lin_p),
                  phase_deg_at_periods=np.degrees(ph_p))
    reqs: list = []
    sine = steps = ramps = None
    capacity = float(pr.capacity_pu(params.bp))
    if simulate:
        sine = sine_tests(params, pr, mech=mech, turbine=turbine, dt=dt, keep_series=keep_series)
        f_sim = interpolate_response(sine["periods"], sine["f"], w)
        sine["w"], sine["f_interp"] = w, f_sim
        reqs += _frequency_requirements(f_sim, w, pr, "simulated",
                                        "sine tests, F interpolated between the periods")
        if pr.direction == 0:
            t, f, ends = step_profile(dt)
            dp = simulate_response(params, f[None], pr, mech=mech, turbine=turbine, dt=dt)[0]
            steps = evaluate_step_sequence(dp, dt, capacity, ends)
            if keep_series:
                steps["series"] = dict(t=t, f_hz=f, dp=dp, ends=ends, capacity=capacity)
            for key in ("49.9", "50.1"):
                r = steps[key]
                reqs.append(_req("Req. 1", f"stationary activation at {key} Hz", "simulated",
                                 r["ratio"], REQ1_BAND, "in", unit="x theoretical",
                                 margin=r["margin"],
                                 note=f"limits {REQ1_BAND[0]} ... {REQ1_BAND[1]}"
                                      + ("" if key == "49.9" else " (mirrored)")))
        else:
            ramps = ramp_tests(params, pr, mech=mech, turbine=turbine, dt=dt,
                               keep_series=keep_series)
            sh = ramps["shallow"]
            reqs.append(_req("Req. 2", "activated power at 7.5 s", "simulated", ramps["req2"],
                             REQ2_FRACTION, ">=", "x theoretical", "worse of the two ramps"))
            reqs.append(_req("Req. 3", "activated energy in 7.5 s", "simulated", ramps["req3_s"],
                             REQ3_ENERGY_S, ">=", "s x theoretical", "worse of the two ramps"))
            reqs.append(_req("Req. 4", "deactivated power at 7.5 s", "simulated",
                             sh["req4_power"], REQ2_FRACTION, ">=", "x theoretical",
                             "ramp back from full activation (reading: mirror of Req. 2)"))
            reqs.append(_req("Req. 4", "deactivated energy in 7.5 s", "simulated",
                             sh["req4_energy_s"], REQ3_ENERGY_S, ">=", "s x theoretical",
                             "ramp back (reading: mirror of Req. 3)"))
    note = "analytic F, no backlash" + (
        ", dead zones by describing function at 0.1 Hz"
        if (float(params.dead_zone) or float(params.floating_dead_zone)) else "")
    reqs += _frequency_requirements(f_lin, w, pr, "linear", note)
    return FcrReport(pr.name, params, mech, turbine, dt, reqs, sine, linear, steps, ramps)


# ----------------------------------------------------------------------------- text output
def format_report(rep: FcrReport) -> str:
    pr = product(rep.product)
    p = rep.params
    lines = [
        f"govjax fcr: {pr.name.upper()} prequalification check (Nordic FCR technical requirements, "
        "2023, rev. 2025-03-28)",
        f"settings: Kp {float(p.kp):g}, Ki {float(p.ki):.4g} 1/s, bp {float(p.bp):g}, "
        f"Tf {float(p.tf):g} s, dead zone {float(p.dead_zone):g} pu, floating dead zone "
        f"{float(p.floating_dead_zone):g} pu; Ty {rep.mech.ty:g} s, By {rep.mech.by:g} pu, "
        f"Td {rep.mech.td:g} s; turbine {rep.turbine.as_dict()}; dt {rep.dt:g} s",
        f"capacity dP_ss,theoretical = ({pr.df_fcr_hz:g} Hz / 50) / bp = "
        f"{float(pr.capacity_pu(p.bp)):.4g} pu of rated power",
        "",
        f"{'requirement':<8} {'what':<48} {'basis':<10} {'value':>9} {'limit':>12} "
        f"{'result':>6} {'margin':>9}",
    ]
    for r in rep.requirements:
        if r.relation == "in":
            lim = f"{r.limit[0]:g}..{r.limit[1]:g}"
        else:
            lim = f"{r.relation} {r.limit:.4g}"
        lines.append(f"{r.id:<8} {r.name:<48} {r.basis:<10} {r.value:>9.4f} {lim:>12} "
                     f"{'PASS' if r.passed else 'FAIL':>6} {r.margin:>+9.4f}")
    if rep.sine is not None:
        lines += ["", "sine tests: normalised unit response F (simulated | linear, no backlash)",
                  f"{'T [s]':>7} {'|F| sim':>9} {'phase sim':>10} {'|F| lin':>9} {'phase lin':>10}"]
        for T, g, ph, gl, pl in zip(rep.sine["periods"], rep.sine["gain"], rep.sine["phase_deg"],
                                    rep.linear["gain_at_periods"],
                                    rep.linear["phase_deg_at_periods"]):
            lines.append(f"{T:>7.0f} {g:>9.4f} {ph:>9.1f}d {gl:>9.4f} {pl:>9.1f}d")
    verdict = "PASSES" if rep.passed else "FAILS"
    lines += ["", f"simulated tests: {pr.name.upper()} {verdict}"]
    return "\n".join(lines)


# ----------------------------------------------------------------------------- paper settings
def paper_settings() -> list:
    """(label, GovernorParams) of Table 3's PI settings and Table 4's filters (on Table 1's PI)."""
    from ..paper.tables import TABLE3, TABLE4

    return [("T3 " + r.label, r.settings) for r in TABLE3] + \
        [("T4 " + r.label, r.settings) for r in TABLE4[1:]]


def paper_summary(prod="fcr-n", *, mech: Mechanics = Mechanics(), turbine=HydroTurbine(),
                  dt: float = 0.01) -> list:
    rows = []
    for label, p in paper_settings():
        rep = assess(p, prod, mech=mech, turbine=turbine, dt=dt)
        row = dict(label=label, settings={k: float(v) for k, v in p._asdict().items()},
                   passed=rep.passed, requirements=[r.as_dict() for r in rep.requirements])
        rows.append(row)
    return rows


def format_summary(rows, prod="fcr-n") -> str:
    """The margins of ``paper_summary`` as a text table (one row per setting)."""
    pr = product(prod)
    reqs = rows[0]["requirements"]

    def head(q):
        b = "sim" if q["basis"] == "simulated" else "lin"
        extra = ""
        if q["id"] == "Req. 1":
            extra = " " + q["name"].split(" at ")[-1].split()[0]
        elif q["id"] == "Req. 4":
            extra = " P" if "power" in q["name"] else " E"
        return f"{q['id']}{extra} {b}"

    freq = [k for k, q in enumerate(reqs) if q["id"] in ("Req. 8", "Req. 9")]
    lines = [f"{pr.name.upper()}: margins (pass: >= 0; Req. 9 strictly > 0); 'both' = Req. 8 and "
             "Req. 9 (FCR-N) pass", f"{'setting':<31}" + "".join(f" {head(q):>15}" for q in reqs)
             + f" {'both sim':>9} {'both lin':>9}"]
    for row in rows:
        qs = row["requirements"]
        cells = "".join(f" {format(q['margin'], '+.3f') + ('    ' if q['passed'] else ' FAIL'):>15}"
                        for q in qs)
        both = {b: all(qs[k]["passed"] for k in freq if qs[k]["basis"] == b)
                for b in ("simulated", "linear")}
        lines.append(f"{row['label'][:31]:<31}{cells} {'yes' if both['simulated'] else 'no':>9} "
                     f"{'yes' if both['linear'] else 'no':>9}")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- CLI
