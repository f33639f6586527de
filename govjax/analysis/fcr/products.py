"""The FCR products, their test constants and the grid models of Req. 8 and 9.

Constants as quoted from the Nordic TSOs' technical requirements for FCR (see the package's
docstring, ``govjax.analysis.fcr``, for the readings). Frequencies in Hz, times in s; the
normalisation (capacity per unit of rated power) is ``Product.capacity_pu``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import jax.numpy as jnp

from ...defaults import RAMP_READINGS, T_FME_S  # noqa: F401 (the products' vocabulary)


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
"""Req. 8 and 9: 0.95 of the requirement is accepted (a leniency, as quoted)."""
D_TIME_CONSTANT = 70.0
"""Req. 9: D(s) = 1 / (70 s + 1) [s]."""
RAMP_RATE_HZ_S = 0.24
"""FCR-D ramp tests: 0.24 Hz/s."""
REQ2_FRACTION = 0.86
"""Req. 2 (and 4): activated power 7.5 s after the ramp's start >= 0.86 of the theoretical."""
REQ2_TIME_S = 7.5
"""Req. 2, 3 (and 4): the time counted from the ramp's start [s]."""
REQ3_ENERGY_S = 3.2
"""Req. 3 (and 4): activated energy in those 7.5 s >= 3.2 s times the theoretical power [s]."""
REQ1_BAND = (0.95, 1.20)
"""Req. 1 (§3.1.1, §3.1.2): stationary activation within -5 % / +20 % of the theoretical."""
FCR_D_PERIODS = PERIODS[:7]
"""Req. 9 for FCR-D without mode shifting (§3.2, test programme): the periods 10 ... 70 s."""
CROSSING_LIMIT = -(1.0 - STABILITY_RADIUS * MARGIN_FACTOR)
"""Req. 8 (§3.2): every crossing of the negative real axis by F G_stab at Re > -0.5915."""
REQ4_DELAY_S = 4.4
"""Req. 4 (§3.1.2, Fig. 5): t_n = start of ramp 1 + 4.4 s [s]."""
REQ4_WINDOW_S = 40.0
"""Req. 4: the running integral is taken over [t_n, t_n + 40 s] [s]."""
REQ4_ENERGY_S = 2.5
"""Req. 4: the running integral of (dP - ref) stays <= 2.5 s dP_th [s]."""
REQ4_REF_FRACTION = 0.5
"""Req. 4: ref = min(|dP(t_n)|, 0.5 dP_th)."""
REQ10_LIMIT = 1.0
"""Req. 10 (§3.4.1): residual / sine norm ratio of the sine fit < 1."""
K_MIN = {"fcr-n": 0.9, "fcr-d-up": 0.75, "fcr-d-down": 0.75}
"""Smallest reduction factor K with which a product still qualifies (§3.1.1, §3.1.2, Eq. 3, 5)."""
K_SS_FRACTION = 0.95
"""Reading: K_ss = min(1, dP_meas / (0.95 dP_th)) (the Req. 1 lower band)."""


@dataclass(frozen=True)
class GridModel:
    """G(jw) = (dP_FCR / df_FCR) (f0 / S_n) / (2 H jw + K_f f0): the Nordic grid seen by FCR.

    Input: FCR power in units of dP_FCR; output: frequency in units of df_FCR (both normalised).
    """

    dp_mw: float
    """dP_FCR, the dimensioning FCR power [MW]."""
    df_hz: float
    """df_FCR, the frequency deviation of full activation [Hz]."""
    sn_mw: float
    """S_n, the rated power of the synchronous system [MW]."""
    h_s: float
    """H, its inertia constant [s]."""

    def response(self, w):
        """G(jw) at the angular frequencies w [rad/s] (complex, jnp)."""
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
    band_hz: Optional[tuple]
    """Frequencies fed to the governor are clipped to this band; None: not clipped (FCR-D: the
    unit delivers FCR-N and FCR-D with one droop, §3.6.1; see the package's Reading)."""
    stability_grid: GridModel
    performance_grid: Optional[GridModel]
    """Req. 9 grid (Tab. 7)."""

    def periods(self, mode_shifting: bool = False) -> tuple:
        """The sine-test periods [s] of the product (§3.2, Tab. 6): FCR-N all ten, FCR-D 10 ... 70 s
        (and 90, 150, 300 s in the high-stability mode when the unit shifts modes)."""
        if self.direction == 0 or mode_shifting:
            return PERIODS
        return FCR_D_PERIODS

    def capacity_pu(self, bp):
        """dP_ss,theoretical = (df_FCR / 50) / bp [pu of rated power] (static turbine gain 1)."""
        return (self.df_fcr_hz / F0) / bp

    @property
    def centre_error_pu(self) -> float:
        """The control error -(f - 50)/50 [pu] at the sine tests' centre."""
        return -(self.centre_hz - F0) / F0


PRODUCTS = {
    "fcr-n": Product("fcr-n", 0.1, 50.0, 0, (49.9, 50.1), FCR_N_STABILITY, FCR_N_PERFORMANCE),
    "fcr-d-up": Product("fcr-d-up", 0.4, 49.7, 1, None, FCR_D_STABILITY, FCR_D_PERFORMANCE),
    "fcr-d-down": Product("fcr-d-down", 0.4, 50.3, -1, None, FCR_D_STABILITY, FCR_D_PERFORMANCE),
}


RAMP_SEQUENCE = (
    # (start [s], printed end [s], rate [Hz/s], target of FCR-D up [Hz], hold to [s])
    (30.0, 33.1, 0.14, 49.45, 34.9),
    (34.9, 39.9, 0.09, 49.9, 90.0),
    (90.0, 91.7, 0.24, 49.5, 390.0),
    (390.0, 391.7, 0.24, 49.9, 690.0),
    (690.0, 693.8, 0.24, 49.0, 750.0),
    (750.0, 754.2, 0.24, 50.0, 1050.0),
    (1050.0, 1050.8, 0.24, 49.7, 1350.0),
    (1350.0, 1350.4, 0.24, 49.89, 1650.0),
)
"""FCR-D fast-ramp sequence (§3.1.2, Tab. 4), ramps 1 ... 8 after 30 s at 49.9 Hz (ramp 0);
FCR-D down mirrors the targets about 50 Hz."""
RAMP_START_HZ = 49.9
"""Ramp 0: the sequence starts settled at 49.9 Hz (FCR-D down 50.1 Hz)."""


def product(name) -> Product:
    """The ``Product`` of a name in ``PRODUCTS`` (a ``Product`` is passed through)."""
    if isinstance(name, Product):
        return name
    try:
        return PRODUCTS[name]
    except KeyError:
        raise ValueError(f"unknown FCR product {name!r}; choose one of {sorted(PRODUCTS)}") from None
