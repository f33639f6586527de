"""The FCR products, their test constants and the grid models of Req. 8 and 9.

Constants as quoted from the Nordic TSOs' technical requirements for FCR (see the package's
docstring, ``govjax.analysis.fcr``, for the readings). Frequencies in Hz, times in s; the
normalisation (capacity per unit of rated power) is ``Product.capacity_pu``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import jax.numpy as jnp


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
"""Req. 1: stationary FCR-N activation within -5 % / +20 % of the theoretical."""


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
    band_hz: tuple
    """Frequencies fed to the governor are clipped to this band (see the package's Reading)."""
    stability_grid: GridModel
    performance_grid: Optional[GridModel]
    """Req. 9 grid; None where the product's performance is the ramp tests (FCR-D)."""

    def capacity_pu(self, bp):
        """dP_ss,theoretical = (df_FCR / 50) / bp [pu of rated power] (static turbine gain 1)."""
        return (self.df_fcr_hz / F0) / bp

    @property
    def centre_error_pu(self) -> float:
        """The control error -(f - 50)/50 [pu] at the sine tests' centre."""
        return -(self.centre_hz - F0) / F0


PRODUCTS = {
    "fcr-n": Product("fcr-n", 0.1, 50.0, 0, (49.9, 50.1), FCR_N_STABILITY, FCR_N_PERFORMANCE),
    "fcr-d-up": Product("fcr-d-up", 0.4, 49.7, 1, (49.5, 49.9), FCR_D_STABILITY, None),
    "fcr-d-down": Product("fcr-d-down", 0.4, 50.3, -1, (50.1, 50.5), FCR_D_STABILITY, None),
}


def product(name) -> Product:
    """The ``Product`` of a name in ``PRODUCTS`` (a ``Product`` is passed through)."""
    if isinstance(name, Product):
        return name
    try:
        return PRODUCTS[name]
    except KeyError:
        raise ValueError(f"unknown FCR product {name!r}; choose one of {sorted(PRODUCTS)}") from None
