"""The hydro turbine seen by one unit: the paper's plant P(s) of eq. (2), normalised (docs/model.md).

    dP = K (1 - Tw s) / (1 + 0.5 Tw s) dY = K (3 q - 2 dY),   q = dY / (1 + 0.5 Tw s)

- dY: guide-vane opening (GVO) deviation [pu of stroke], the governor's output y;
- dP: mechanical power deviation [pu of rated power];
- Tw: water time constant [s] (the non-minimum-phase zero at 1/Tw, the pole at 2/Tw);
- K: static gain [pu of rated power per pu of stroke]. Here K = 1 (``HydroTurbine.steady_gain``):
  the unit's own power, as the FCR tests normalise it. The simulator's lumped Nordic system uses
  the same P(s) with K = ``GridParams.k`` (0.4), the plant of the whole area.

One discretisation of P(s) serves every user, exact for a GVO that is linear between samples
(first-order hold), ``hold_lag``:

    q[k] = a q[k-1] + (1 - a) y[k-1] + b (y[k] - y[k-1]),   dP[k] = K (3 q[k] - 2 y[k]),
    a = exp(-dt / (0.5 Tw)),  b = 1 - 0.5 Tw (1 - a) / dt.

``HydroTurbine.step`` (the FCR tests, K = 1) carries (q, y[k-1]); the simulator's plant
(``grid.plant_step``, K = ``GridParams.k``) carries the lag's response to the past alone,
r[k] = hold_lag(q[k-1], y[k-1], 0), and adds b y[k] at the step (the same q[k], by linearity):
one state per plant. Its error against P(jw): 0.004 % of |F| at T = 10 s with dt = 0.01 s (the
former zero-order hold of the simulator's plant, whose lag saw the GVO half a step before its
direct term did, was 0.46 %).
"""

from __future__ import annotations

from dataclasses import dataclass

import jax.numpy as jnp


def hold_coefficients(tw, dt: float):
    """(a, b) of ``hold_lag`` for the water time constant Tw [s] and the step dt [s]
    (traceable: Tw may be a jnp scalar)."""
    tau = 0.5 * tw
    a = jnp.exp(-dt / tau)
    return a, 1.0 - tau * (1.0 - a) / dt


def hold_lag(q_prev, y_prev, y, a, b):
    """q[k] of q = y / (1 + 0.5 Tw s) for y linear from y[k-1] to y[k] over the step, exact:
    a q[k-1] + (1 - a) y[k-1] + b (y[k] - y[k-1]) (``hold_coefficients``)."""
    return a * q_prev + (1.0 - a) * y_prev + b * (y - y_prev)


@dataclass(frozen=True)
class HydroTurbine:
    """dP = K (1 - Tw s) / (1 + 0.5 Tw s) dY with K = 1: dP in pu of rated power, dY in pu of
    stroke (the paper's plant, eq. (2), per unit of the unit's own rating).

    ``step`` is the first-order-hold discretisation ``hold_lag``, the one the simulator's plant
    (``grid.plant_step``) uses too.

    A turbine model is any hashable object with ``tf(s)`` (jnp, complex), ``init(y0)``,
    ``step(state, y, dt) -> (state, dP)``, ``steady_gain`` (the FCR normalisation assumes 1) and
    ``as_dict()``; pass another one to use another turbine.
    """

    tw: float = 1.5
    """T_w, water time constant [s]; 0 = an ideal turbine dP = dY."""

    steady_gain = 1.0
    """K, static gain P(0) [pu of rated power per pu of stroke]."""

    def tf(self, s):
        """P(s) / K = (1 - Tw s) / (1 + 0.5 Tw s) at the complex frequency s [1/s]."""
        return (1.0 - self.tw * s) / (1.0 + 0.5 * self.tw * s)

    def init(self, y0):
        """The steady state at the GVO y0 [pu]: (lag state q, previous GVO)."""
        y0 = jnp.asarray(y0, jnp.float64)
        return (y0, y0)

    def step(self, state, y, dt):
        """One step of length dt [s] to the GVO y [pu]: returns (state, dP [pu])."""
        if self.tw == 0:
            return state, y
        q, y_prev = state
        q = hold_lag(q, y_prev, y, *hold_coefficients(self.tw, dt))
        return (q, y), 3.0 * q - 2.0 * y

    def as_dict(self) -> dict:
        return dict(model="(1 - Tw s) / (1 + 0.5 Tw s)", tw_s=self.tw)
