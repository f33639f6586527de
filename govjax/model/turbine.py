"""The hydro turbine seen by one unit: the paper's plant P(s) of eq. (2), normalised (docs/model.md).

    dP = K (1 - Tw s) / (1 + 0.5 Tw s) dY = K (3 q - 2 dY),   q = dY / (1 + 0.5 Tw s)

- dY: guide-vane opening (GVO) deviation [pu of stroke], the governor's output y;
- dP: mechanical power deviation [pu of rated power];
- Tw: water time constant [s] (the non-minimum-phase zero at 1/Tw, the pole at 2/Tw);
- K: static gain [pu of rated power per pu of stroke]. Here K = 1 (``HydroTurbine.steady_gain``):
  the unit's own power, as the FCR tests normalise it. The simulator's lumped Nordic system uses
  the same P(s) with K = ``GridParams.k`` (0.4), the plant of the whole area.

Two discretisations of P(s) exist, and they differ:

- ``HydroTurbine.step`` (here; the FCR tests) is exact for a GVO that is linear between samples
  (first-order hold): q[k] = a q[k-1] + (1 - a) y[k-1] + b (y[k] - y[k-1]),
  a = exp(-dt / (0.5 Tw)), b = 1 - 0.5 Tw (1 - a) / dt; dP[k] = 3 q[k] - 2 y[k].
- ``grid.plant_step`` (the simulator's closed loop) is exact for a GVO held over the step
  *ending* at the sample (zero-order hold of y[k]): q[k] = a q[k-1] + (1 - a) y[k];
  dP[k] = K (3 q[k] - 2 y[k]). Its lag therefore sees the GVO half a step earlier than its
  direct term -2 y[k] does; that half-step misalignment costs 0.46 % of |F| at T = 10 s with
  dt = 0.01 s (the first-order hold here: 0.004 %).

Unifying the two (one step function for both users) changes the simulator's numbers, so it is
left for a change that may do so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jax.numpy as jnp


@dataclass(frozen=True)
class HydroTurbine:
    """dP = K (1 - Tw s) / (1 + 0.5 Tw s) dY with K = 1: dP in pu of rated power, dY in pu of
    stroke (the paper's plant, eq. (2), per unit of the unit's own rating).

    ``step`` is the first-order-hold discretisation (see the module docstring for how it differs
    from ``grid.plant_step``).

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
        tau = 0.5 * self.tw
        a = math.exp(-dt / tau)
        b = 1.0 - tau * (1.0 - a) / dt
        q = a * q + (1.0 - a) * y_prev + b * (y - y_prev)
        return (q, y), 3.0 * q - 2.0 * y

    def as_dict(self) -> dict:
        return dict(model="(1 - Tw s) / (1 + 0.5 Tw s)", tw_s=self.tw)
