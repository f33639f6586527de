"""The box that the tuner and calibration search in, and the one projected step both take.

Each searched quantity x has bounds [lo, hi] and is searched in box coordinates u in [0, 1]:
x = lo + (hi - lo) u on a linear scale, x = exp(log lo + log(hi / lo) u) on a log scale (for
quantities that span decades, e.g. Ki). An optimiser's update is applied in u and the iterate
projected back onto [0, 1] (``project_to_box``), so no iterate ever leaves its bounds: the
tuner's constrained descent (``tuning.optimiser``) and calibration's Adam (``calibrate.fit``)
are both optax transformations followed by this projection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jax.numpy as jnp
import numpy as np
import optax
from optax.projections import projection_box


@dataclass(frozen=True)
class Box:
    """Bounds and scales of the searched quantities, and their box coordinates."""

    lo: tuple
    """Lower bound of each quantity, in its own unit."""
    hi: tuple
    """Upper bound of each quantity (> lo)."""
    log: tuple
    """Whether each is searched on a log scale (lo > 0)."""

    @staticmethod
    def linear(lo, hi) -> "Box":
        """A box with every quantity on a linear scale."""
        lo, hi = tuple(float(v) for v in lo), tuple(float(v) for v in hi)
        return Box(lo, hi, (False,) * len(lo))

    def theta(self, u):
        """The quantities at box coordinates ``u`` [..., n] (jnp: traceable, differentiable)."""
        cols = []
        for i, (l, h, lg) in enumerate(zip(self.lo, self.hi, self.log)):
            if lg:
                cols.append(jnp.exp(math.log(l) + math.log(h / l) * u[..., i]))
            else:
                cols.append(l + (h - l) * u[..., i])
        return jnp.stack(cols, axis=-1)

    def frac_of_theta(self, theta) -> np.ndarray:
        """Box coordinates of the quantities ``theta`` [..., n] (NumPy; not clipped)."""
        theta = np.asarray(theta, float)
        out = np.empty_like(theta)
        for i, (l, h, lg) in enumerate(zip(self.lo, self.hi, self.log)):
            x = theta[..., i]
            out[..., i] = (np.log(x / l) / np.log(h / l)) if lg else (x - l) / (h - l)
        return out

    def theta_of_frac(self, frac) -> np.ndarray:
        """The quantities at box coordinates ``frac`` [..., n], clipped to the box (NumPy)."""
        frac = np.clip(np.asarray(frac, float), 0.0, 1.0)
        out = np.empty_like(frac)
        for i, (l, h, lg) in enumerate(zip(self.lo, self.hi, self.log)):
            out[..., i] = np.exp(math.log(l) + math.log(h / l) * frac[..., i]) if lg else \
                l + (h - l) * frac[..., i]
        return out


def project_to_box(u, updates) -> np.ndarray:
    """The iterate after a step: ``u + updates`` (``optax.apply_updates``) projected onto the
    box [0, 1] of every coordinate."""
    return np.array(projection_box(optax.apply_updates(jnp.asarray(u), updates), 0.0, 1.0))
