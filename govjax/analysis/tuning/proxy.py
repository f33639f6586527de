"""The proxy the optimiser simulates.

The smooth-mode simulation at a coarser step on windows of the record spread evenly over it,
all windows and all settings of a batch in one vmapped scan, with forward-mode Jacobians
(``proxy_batch``). The results are judged by the exact simulator through the study's batch
path (``Study.simulate_batch``). docs/model.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Optional

import jax
import jax.numpy as jnp
import numpy as np

from ...defaults import PROXY_DAYS, PROXY_DT_S, PROXY_WINDOW_S
from ...model.plant import PlantConstants
from ...sim.drivers import simulate_traced

@dataclass(frozen=True)
class Proxy:
    """What the optimiser simulates (see the module docstring)."""

    dt: float = PROXY_DT_S
    """Integration step of the proxy [s]."""
    days: Optional[float] = PROXY_DAYS
    """Days of the record simulated per evaluation (windows spread over it); None: all."""
    window_s: float = PROXY_WINDOW_S
    """Length of one window [s] (each starts from rest)."""
    t_start: float = 1e-5
    t_end: float = 1e-6
    """Temperature of the smooth relaxations [pu], lowered geometrically over the iterations."""

    def as_dict(self) -> dict:
        return dict(dt_s=self.dt, days=self.days, window_s=self.window_s,
                    temperature_pu=[self.t_start, self.t_end], mode="smooth",
                    differentiation="forward mode (jvp), vmapped over settings and windows")


def proxy_windows(n_samples: int, interval_s: float, days: Optional[float],
                  window_s: float) -> list:
    """(start, stop) sample indices of the proxy's windows (stop inclusive end + 1)."""
    n_int = n_samples - 1
    per = max(1, int(round(window_s / interval_s)))
    if n_int <= per:
        return [(0, n_samples)]
    n_total = n_int // per
    n_use = n_total if days is None else max(1, min(n_total, int(round(days * 86400.0 / window_s))))
    starts = np.linspace(0, n_int - per, n_use).round().astype(int) if n_use > 1 else \
        np.array([(n_int - per) // 2])
    if n_use == n_total:
        starts = np.arange(n_total) * per
    return [(int(s), int(s) + per + 1) for s in starts]


def _combine(r, cfg):
    """Windows (leading axis) -> (distance, std, movements, damage proxy) of the union (the
    damage proxy 0 when ``cfg`` does not accumulate it)."""
    mean_i = -r.freq_mean_offset_hz
    m = jnp.mean(mean_i)
    ex2 = jnp.mean(r.freq_std_hz ** 2 + mean_i ** 2)
    std = jnp.sqrt(jnp.maximum(ex2 - m * m, 0.0))
    dmg = (jnp.sum(r.damage_proxy) if getattr(cfg.indicators, "damage_exponent", 0.0)
           else jnp.zeros_like(std))
    return jnp.stack([jnp.sum(r.distance_pu), std, jnp.sum(r.movements), dmg])


def _proxy_one(theta, base, windows, temperature, plant, cfg, names, chunk):
    p = base._replace(**{k: theta[i] for i, k in enumerate(names)})
    r = jax.vmap(lambda d: simulate_traced(p, d, cfg, temperature, chunk_intervals=chunk,
                                           plant=plant))(windows)
    return _combine(r, cfg)


@partial(jax.jit, static_argnames=("cfg", "names", "chunk", "with_jac"))
def proxy_batch(thetas, base, windows, temperature, plant: PlantConstants, *, cfg, names, chunk,
                with_jac):
    """The proxy's values [B, 4] (and Jacobians [B, 4, P] by forward mode) of the tuned
    entries ``thetas`` [B, P] over the ``windows`` [W, n]; ``plant``: the plant's constants,
    traced (a new plant does not recompile)."""
    f = partial(_proxy_one, base=base, windows=windows, temperature=temperature, plant=plant,
                cfg=cfg, names=names, chunk=chunk)
    if not with_jac:
        return jax.vmap(f)(thetas), None

    def vj(theta):
        basis = jnp.eye(theta.shape[0], dtype=theta.dtype)
        v, jt = jax.vmap(lambda t: jax.jvp(f, (theta,), (t,)), out_axes=(None, 0))(basis)
        return v, jt.T

    return jax.vmap(vj)(thetas)
