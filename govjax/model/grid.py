"""The lumped Nordic power system (paper Figures 6-7, equations (2)-(4), Table 2).

- Plant, eq. (2):      dP_m = P(s) y,  P(s) = K (1 - Tw s) / (1 + 0.5 Tw s) = K (3 / (1 + 0.5 Tw s) - 2)
- Grid, eq. (3):       df   = G(s) (dP_m - dP_L),  G(s) = 1 / (M s + D)
- Grid inverse, eq. (4): dP_L = P(s) y_meas - G_r(s) df_meas,  G_r(s) = (M s + D) / (tp s + 1)

All in pu (df = (f - 50) / 50). Discretisation with step dt:

- the plant is ``turbine.hold_lag``, exact for y linear between samples (first-order hold),
  with the gain K; its state is the lag's response to the past, r[k] = hold_lag(q[k-1],
  y[k-1], 0), so q[k] = r[k] + b y[k] (one state per plant);
- the grid is exact for the net power held over the step: df[k+1] = a df[k] + (1 - a)/D (dP_m - dP_L)[k],
  a = exp(-dt D / M);
- the grid inverse is the exact inverse of that discretised grid,
  w[k] = D / (1 - a) (df[k+1] - a df[k]), followed by the discretised pole 1/(tp s + 1)
  (docs/model.md: discretising G_r(s) on its own leaves ~5 % of a 26 s mode uncancelled).

By construction, the closed loop with the default settings driven by this dP_L gives back the
measured frequency, up to the tp pole.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import jax.numpy as jnp

from ..defaults import TABLE2_GRID
from . import filters
from .turbine import hold_coefficients, hold_lag


class GridParams(NamedTuple):
    """Parameters of the plant and the grid (docs/model.md section 3). Traced: floats, or jnp
    scalars inside a compiled run, so that gradients flow through them and a new value does
    not recompile the scan."""

    k: float = TABLE2_GRID["k"]
    """K, plant scaling factor [pu]; Table 2: "10 x b_p" = 0.4 with the default b_p 0.04. Kept
    fixed when a setting changes b_p, so that b_p changes the system's regulating strength
    (Section 3.1)."""
    tw: float = TABLE2_GRID["tw"]
    """T_w, water time constant [s]; Table 2: 1.5."""
    m: float = TABLE2_GRID["m"]
    """M, system inertia [s]; Table 2: 13."""
    d: float = TABLE2_GRID["d"]
    """D, load damping constant [pu]; Table 2: 0.5."""
    tp: float = TABLE2_GRID["tp"]
    """t_p, time constant of the grid inverse's noise pole [s]; not in Table 2: 0.1 s
    (Section 2.1.3, docs/model.md section 3)."""


def validate_grid(g: GridParams) -> None:
    bad = [f"{k} = {float(v)} must be > 0" for k, v in g._asdict().items()
           if not (math.isfinite(float(v)) and float(v) > 0)]
    if bad:
        raise ValueError("invalid grid parameters: " + "; ".join(bad))


class GridCoeffs(NamedTuple):
    """Per-run coefficients (traced jnp scalars)."""

    a_plant: jnp.ndarray  # exp(-dt / (0.5 Tw))
    b_plant: jnp.ndarray  # 1 - 0.5 Tw (1 - a_plant) / dt (turbine.hold_coefficients)
    a_grid: jnp.ndarray   # exp(-dt D / M)
    a_pole: jnp.ndarray   # exp(-dt / tp)


def traced(g: GridParams) -> GridParams:
    """``g`` with jnp float64 scalars (the form a compiled run takes)."""
    return GridParams(*[jnp.asarray(v, jnp.float64) for v in g])


def coefficients(g: GridParams, dt: float) -> GridCoeffs:
    """The coefficients for the step dt [s]; traceable, differentiable in every parameter."""
    g = traced(g)
    return GridCoeffs(*hold_coefficients(g.tw, dt), jnp.exp(-dt * g.d / g.m),
                      jnp.exp(-dt / g.tp))


def plant_step(r, y, g: GridParams, c: GridCoeffs):
    """Plant P(s) on the GVO y[k] (``turbine.hold_lag``): from the lag's response to the past
    r[k], returns (r[k+1], mechanical power dP_m [pu])."""
    q = r + c.b_plant * y
    return hold_lag(q, y, 0.0, c.a_plant, c.b_plant), g.k * (3.0 * q - 2.0 * y)


def grid_step(df, net_power, g: GridParams, c: GridCoeffs):
    """Grid G(s) = 1/(M s + D): df[k+1] from df[k] and dP_m - dP_L held over the step."""
    return c.a_grid * df + (1.0 - c.a_grid) / g.d * net_power


def inverse_net_power(df_now, df_next, g: GridParams, c: GridCoeffs):
    """Exact inverse of ``grid_step``: the net power dP_m - dP_L that moves df_now to df_next."""
    return g.d / (1.0 - c.a_grid) * (df_next - c.a_grid * df_now)


def load_disturbance_step(w_f, df_now, df_next, dpm_ref, g: GridParams, c: GridCoeffs):
    """One step of the grid inverse, eq. (4). Returns (pole state, dP_L [pu])."""
    w_f = filters.first_order(w_f, inverse_net_power(df_now, df_next, g, c), c.a_pole)
    return w_f, dpm_ref - w_f
