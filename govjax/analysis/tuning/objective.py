"""What the tuner counts as wear: the GV movement distance (the paper's, the default), the
number of movements (amount), or a rainflow damage sum D_M = sum n_i r_i^M of the GVO
(``govjax.sim.wear``), whose differentiable proxy the optimiser follows
(``govjax.sim.indicators.damage_proxy_step``) while every result is judged by the exact count.
"""

from __future__ import annotations

import math
from typing import NamedTuple

KINDS = ("distance", "amount", "damage")

VALUE_INDEX = {"distance": 0, "amount": 2, "damage": 3}
"""Column of the proxy's values [distance, std, movements, damage proxy] that is the wear."""


class Objective(NamedTuple):
    """The wear a tuning minimises (or bounds, along a front)."""

    kind: str = "distance"
    """``distance`` (GV travel, strokes), ``amount`` (movements) or ``damage`` (D_M)."""
    exponent: float = 1.0
    """M, the S-N exponent of ``damage`` [dimensionless]."""

    @property
    def key(self) -> str:
        """The exact figure's name in the results."""
        if self.kind == "damage":
            return f"damage_sum_m{self.exponent:g}"
        return {"distance": "distance_pu", "amount": "movements"}[self.kind]

    @property
    def index(self) -> int:
        return VALUE_INDEX[self.kind]

    @property
    def label(self) -> str:
        return f"damage:{self.exponent:g}" if self.kind == "damage" else self.kind

    def as_dict(self) -> dict:
        d = dict(objective=self.label, figure=self.key)
        if self.kind == "damage":
            d.update(exact="rainflow (ASTM E1049-85) of the open-loop GVO at the output step, "
                           "threshold as the movement threshold",
                     proxy="smooth sum of 0.5 run^M over monotone runs (each leg a half cycle)")
        return d


def parse_objective(text: str) -> Objective:
    """'distance' | 'amount' | 'damage:M' (M >= 1); raises ValueError naming the fix."""
    t = str(text).strip().lower()
    if t in ("distance", "amount"):
        return Objective(t)
    if t.startswith("damage:"):
        try:
            m = float(t.split(":", 1)[1])
        except ValueError:
            m = math.nan
        if math.isfinite(m) and m >= 1:
            return Objective("damage", m)
    raise ValueError(f"objective {text!r}: choose distance, amount or damage:M with an S-N "
                     "exponent M >= 1 (e.g. damage:3)")
