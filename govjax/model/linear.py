"""The linearisation of the model: one integration step's Jacobians (stability of the
discretised closed loop and of the governor's droop loop), and the response time (17).

Used by the tuner's stability constraint, by ``govjax fcr`` and by ``simulate``'s stability check.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from . import governor as gv
from . import grid as gr
from .loop import closed_loop_step
from .governor import GovernorParams, Mechanics
from .grid import GridParams


def response_time(kp, ki, bp):
    """T_r of eq. (17) [s] (jnp version of ``formulas.response_time``)."""
    return (1.0 + bp * kp) / (bp * ki) * (1.0 - jnp.log1p(bp * kp))


def _state_vector(gs: gv.GovState, *rest):
    return jnp.concatenate([jnp.stack([gs.lin, gs.fdz, gs.integ, gs.x, gs.z]), gs.buf,
                            jnp.stack(rest) if rest else jnp.zeros((0,))])


def step_matrices(p: GovernorParams, dt: float = 0.01, mech: Mechanics = Mechanics(),
                  grid: GridParams = GridParams()):
    """(A_closed, A_governor): Jacobians of one integration step w.r.t. the state, linearised at
    rest with the backlash, dead zone and floating dead zone at zero width.

    A_closed: governor + plant + grid (the load disturbance is an input, so the grid inverse and
    its reference governor do not enter). A_governor: the governor alone (droop loop), error 0.
    The smooth blocks at zero width are exactly the identity, so these are the linear model's.
    """
    cfg = gv.StepConfig.make(dt, mech, "smooth")  # the shortest buffer that holds Td
    mc = gv.mech_coefficients(mech._replace(by=0.0), cfg)
    p = gv.as_jnp(p)
    p = p._replace(dead_zone=jnp.zeros(()), floating_dead_zone=jnp.zeros(()))
    c = gv.coefficients(p, cfg)
    gc = gr.coefficients(grid, dt)
    nb = cfg.buffer_len

    def unpack(x):
        return gv.GovState(x[0], x[1], x[2], x[3], x[4], x[5:5 + nb])

    def governor(x):
        gs, _ = gv.governor_step(p, c, unpack(x), jnp.zeros(()), cfg, mc, 1e-6)
        return _state_vector(gs)

    def closed(x):
        gs, q, df, _ = closed_loop_step(p, c, unpack(x), x[5 + nb], x[6 + nb], 0.0, cfg, mc,
                                        grid, gc, 1e-6)
        return _state_vector(gs, q, df)

    return (jax.jacfwd(closed)(jnp.zeros(7 + nb)), jax.jacfwd(governor)(jnp.zeros(5 + nb)))


def spectral_radii(p: GovernorParams, dt: float = 0.01, mech: Mechanics = Mechanics(),
                   grid: GridParams = GridParams()):
    """(rho_closed, rho_governor) of ``step_matrices`` (jnp; differentiable)."""
    a, b = step_matrices(p, dt, mech, grid)
    return (jnp.max(jnp.abs(jnp.linalg.eigvals(a))), jnp.max(jnp.abs(jnp.linalg.eigvals(b))))


_radii_jit = jax.jit(spectral_radii, static_argnames=("dt", "mech", "grid"))
_matrices_jit = jax.jit(step_matrices, static_argnames=("dt", "mech", "grid"))


def linear_stability(p: GovernorParams, dt: float = 0.01, mech: Mechanics = Mechanics(),
                     grid: GridParams = GridParams()) -> dict:
    """Stability of the linearised discretised model of ``p`` (plain floats).

    ``stable``: both spectral radii < 1; ``decay_rate_per_s``: -ln(rho)/dt of the least damped
    of the two (> 0 stable); ``slowest_time_constant_s``: 1 / decay rate.

    >>> round(linear_stability(GovernorParams())["spectral_radius"], 6) < 1
    True
    """
    p = gv.as_jnp(p)
    rc, rg = (float(v) for v in _radii_jit(p, dt=float(dt), mech=mech, grid=grid))
    rho = max(rc, rg)
    rate = -math.log(rho) / dt if rho > 0 else math.inf
    return dict(stable=bool(rho < 1.0), spectral_radius=rho, spectral_radius_closed_loop=rc,
                spectral_radius_governor=rg, decay_rate_per_s=rate,
                slowest_time_constant_s=(1.0 / rate) if rate > 0 else math.inf,
                linearisation=f"one step at dt {dt} s, backlash and dead zones at zero width")


def least_damped_mode(p: GovernorParams, dt: float = 0.01, mech: Mechanics = Mechanics(),
                      grid: GridParams = GridParams()) -> dict:
    """The least damped mode of the linearised discretised model (``step_matrices``), host-side:
    the eigenvalue z of largest modulus of the closed loop and of the governor's own droop loop,
    as the continuous rate s = ln(z)/dt.

    ``loop``: "closed loop" or "governor droop loop"; ``growth_rate_per_s``: Re s (> 0: the
    mode grows, the setting is unstable); ``time_constant_s``: 1/|Re s|; ``period_s``: 2 pi/|Im s|
    (None for a real mode); ``spectral_radius``: |z|.
    """
    import numpy as np

    found = []
    for loop, a in zip(("closed loop", "governor droop loop"),
                       _matrices_jit(gv.as_jnp(p), dt=float(dt), mech=mech, grid=grid)):
        z = np.linalg.eigvals(np.asarray(a))
        found.append((loop, z[int(np.argmax(np.abs(z)))]))
    loop, z = max(found, key=lambda lz: abs(lz[1]))
    s = complex(np.log(complex(z))) / dt if z != 0 else complex(-math.inf, 0.0)
    return dict(loop=loop, growth_rate_per_s=s.real, spectral_radius=float(abs(z)),
                time_constant_s=(1.0 / abs(s.real)) if s.real != 0 else math.inf,
                period_s=(2 * math.pi / abs(s.imag)) if abs(s.imag) > 1e-12 else None)
