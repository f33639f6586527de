"""The tuned parameters, their box and the bounded parameterisation x(u) (docs/model.md).

The tuner changes some entries of ``GovernorParams`` (``TUNABLE``) within a box [lo, hi] each
(``DEFAULT_BOUNDS``, overridden by ``--bounds``), searched in box coordinates u in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import jax.numpy as jnp
import numpy as np

from ...model.governor import GovernorParams
from ..box import Box
from ...defaults import DEFAULT_BOUNDS, DEFAULT_PARAMS, TUNABLE

LOG_SCALE = ("ki",)
"""Parameters searched on a log scale (positive, spanning decades)."""
UNITS = {"kp": "pu/pu", "ki": "1/s", "tf": "s", "dead_zone": "pu", "floating_dead_zone": "pu",
         "bp": "pu/pu"}
START_INSIDE = 0.01
"""A start on a bound is moved this fraction of the box inside: at Tf = 0 the discretised filter's
derivative is 0 (exp(-dt/Tf) is flat there), so a filter started exactly off would stay off."""
SNAP_FRACTION = 0.015
"""Final widths / Tf closer than this fraction of their box to 0 are set to exactly 0 (off) before
the exact evaluation: a start on 0 begins ``START_INSIDE`` of the box inside, where these
parameters' gradients are nearly flat (d exp(-dt/Tf)/dTf -> 0 as Tf -> 0), so an optimiser that
found no use for the filter leaves it there; 1.5 % of the default boxes is Tf 0.075 s, a floating
dead zone of 1.5e-5 pu (0.75 mHz), a dead zone of 7.5e-6 pu: negligible effects, reported as
off."""


def parse_params(text) -> tuple:
    """``"kp,ki,tf,floating_dead_zone"`` (or a sequence) -> validated tuple of names."""
    if text is None:
        return DEFAULT_PARAMS
    names = [s.strip() for s in (text.split(",") if isinstance(text, str) else text)]
    names = [n.replace("-", "_") for n in names if n]
    if not names:
        raise ValueError("--params is empty; choose from " + ",".join(TUNABLE))
    bad = [n for n in names if n not in TUNABLE]
    if bad:
        raise ValueError(f"unknown parameter name(s) {', '.join(map(repr, bad))}; the tuner can "
                         f"change {', '.join(TUNABLE)}")
    if len(set(names)) != len(names):
        raise ValueError(f"--params lists a parameter twice: {','.join(names)}")
    return tuple(names)


def parse_bounds(text) -> dict:
    """``"kp=0:5,ki=0.1:2"`` -> {name: (lo, hi)} (names validated; merged over the defaults)."""
    out = {}
    if not text:
        return out
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        try:
            name, rng = item.split("=")
            lo, hi = rng.split(":")
            name = name.strip().replace("-", "_")
            lo, hi = float(lo), float(hi)
        except ValueError:
            raise ValueError(f"cannot read bound {item!r}: write NAME=LO:HI, e.g. kp=0:5") from None
        if name not in TUNABLE:
            raise ValueError(f"unknown parameter name {name!r} in --bounds; choose from "
                             + ", ".join(TUNABLE))
        out[name] = (lo, hi)
    return out


@dataclass(frozen=True)
class Space:
    """The tuned parameters, their box and the bounded parameterisation x(u).

    Box coordinates u in [0, 1]: x = lo + (hi - lo) u on a linear scale, exp(log lo + log(hi/lo) u)
    on a log scale; the optimiser projects u onto [0, 1] after every step. Untuned parameters
    stay at ``base``.
    """

    names: tuple
    lo: tuple
    hi: tuple
    log: tuple
    base: GovernorParams = GovernorParams()

    @staticmethod
    def make(names=DEFAULT_PARAMS, bounds: Optional[dict] = None,
             base: GovernorParams = GovernorParams()) -> "Space":
        names = parse_params(names)
        b = dict(DEFAULT_BOUNDS)
        for k, v in (bounds or {}).items():
            if k not in TUNABLE:
                raise ValueError(f"unknown parameter name {k!r} in bounds; choose from "
                                 + ", ".join(TUNABLE))
            b[k] = (float(v[0]), float(v[1]))
        lo, hi, log = [], [], []
        for k in names:
            l, h = b[k]
            if not (math.isfinite(l) and math.isfinite(h) and l < h):
                raise ValueError(f"bounds of {k} must be finite with lo < hi, got {l}:{h}")
            if k in ("ki", "bp") and l <= 0:
                raise ValueError(f"the lower bound of {k} must be > 0 (got {l})")
            if k in ("kp", "tf", "dead_zone", "floating_dead_zone") and l < 0:
                raise ValueError(f"the lower bound of {k} must be >= 0 (got {l})")
            if k in ("dead_zone", "floating_dead_zone") and h > 0.01:
                raise ValueError(f"the upper bound of {k}, {h} pu, is {h * 50:g} Hz: widths are in "
                                 "pu of 50 Hz (0.0001 pu = 5 mHz)")
            lo.append(l), hi.append(h), log.append(k in LOG_SCALE and l > 0)
        return Space(names, tuple(lo), tuple(hi), tuple(log), base)

    @property
    def size(self) -> int:
        return len(self.names)

    def check_start(self, p: GovernorParams) -> None:
        bad = []
        for k, l, h in zip(self.names, self.lo, self.hi):
            v = float(getattr(p, k))
            if not (l <= v <= h):
                bad.append(f"{k} = {v:g} is outside its bounds {l:g}:{h:g}")
        if bad:
            raise ValueError("the bounds exclude the start: " + "; ".join(bad)
                             + " (widen --bounds or choose another start)")

    def theta_of(self, p: GovernorParams) -> np.ndarray:
        return np.array([float(getattr(p, k)) for k in self.names])

    def frac_of_theta(self, theta):
        """Box coordinates (numpy, not clipped) of the physical parameters ``theta``."""
        return self.box.frac_of_theta(theta)

    def theta_of_frac(self, frac) -> np.ndarray:
        """Physical parameters (numpy) of box coordinates ``frac``, clipped to [0, 1]."""
        return self.box.theta_of_frac(frac)

    def u_of_theta(self, theta) -> np.ndarray:
        """Box coordinates of theta, a start on a bound moved ``START_INSIDE`` inside."""
        return np.clip(self.frac_of_theta(theta), START_INSIDE, 1.0 - START_INSIDE)

    def theta(self, u):
        """Physical parameters x(u) (jnp; the last axis is the parameter; u in [0, 1])."""
        return self.box.theta(u)

    @property
    def box(self) -> Box:
        """The box and box coordinates of the tuned parameters (``analysis.box``)."""
        return Box(self.lo, self.hi, self.log)

    def centre(self) -> np.ndarray:
        """Box coordinates of the middle of the box (a second start, away from the defaults)."""
        return np.full(self.size, 0.5)

    def params(self, theta) -> GovernorParams:
        """GovernorParams (jnp) with the tuned entries from ``theta`` (last axis)."""
        theta = jnp.asarray(theta)
        vals = {k: jnp.asarray(float(v)) for k, v in self.base._asdict().items()}
        for i, k in enumerate(self.names):
            vals[k] = theta[..., i]
        shape = theta.shape[:-1]
        return GovernorParams(**{k: jnp.broadcast_to(v, shape) for k, v in vals.items()})

    def settings(self, theta, snap: bool = True) -> GovernorParams:
        """Plain-float GovernorParams of one theta; tiny filter values snapped to exactly 0."""
        d = {k: float(v) for k, v in self.base._asdict().items()}
        for i, k in enumerate(self.names):
            v = float(theta[i])
            l, h = self.lo[i], self.hi[i]
            if snap and k in ("tf", "dead_zone", "floating_dead_zone") and l == 0.0 \
                    and v < SNAP_FRACTION * h:
                v = 0.0
            d[k] = min(max(v, l), h)
        return GovernorParams(**d)

    def as_dict(self) -> dict:
        return {k: dict(lo=l, hi=h, scale="log" if lg else "linear", unit=UNITS[k])
                for k, l, h, lg in zip(self.names, self.lo, self.hi, self.log)}
