"""The linearisation of the model: one integration step's Jacobians (stability of the
discretised closed loop and of the governor's droop loop), and the response time (17).

Used by the tuner's stability constraint, by ``govjax fcr`` and by ``simulate``'s stability check.
"""

from __future__ import annotations

import cmath
import math

import jax
import jax.numpy as jnp

from . import governor as gv
from . import grid as gr
from .loop import closed_loop_step
from .governor import GovernorParams, Mechanics
from .grid import GridParams


def response_time(kp, ki, bp):
    """T_r of eq. (17) [s] (jnp version of ``formulas.response_time``):
    (1 + bp Kp) / (bp Ki) (1 - ln(1 + bp Kp)).

    ``kp``: proportional gain Kp [pu/pu]; ``ki``: integral gain Ki [1/s]; ``bp``: permanent
    droop bp [pu/pu] (> 0). Scalars or arrays (broadcast), traceable."""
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

    ``p``: the settings (Kp, Ki, bp, Tf; the widths are set to zero); ``dt``: the integration
    step [s] (default 0.01 s); ``mech``: the actuator (Ty [s], Td [s]; its backlash By is set
    to zero), whose delay sets the buffer's length; ``grid``: the turbine and grid (K, Tw, M,
    D).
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


_matrices_jit = jax.jit(step_matrices, static_argnames=("dt", "mech", "grid"))


def dominant_eigenvalue(a, da=None):
    """The eigenvalue of largest modulus of a step matrix ``a`` [n, n] (host-side, NumPy):
    (z, rho = |z|, d rho / du) where ``da`` [n, n, P] gives the matrix's derivatives (else
    None). The derivative is (V^-1 dA V)_kk (V the eigenvectors): no eigen-decomposition is
    differentiated inside jit (slow to compile and to run on CPU)."""
    import numpy as np

    a = np.asarray(a)
    if da is None:
        lam = np.linalg.eigvals(a)
        k = int(np.argmax(np.abs(lam)))
        return lam[k], float(np.abs(lam[k])), None
    lam, v = np.linalg.eig(a)
    k = int(np.argmax(np.abs(lam)))
    rho = float(np.abs(lam[k]))
    vinv = np.linalg.inv(v)
    dlam = np.einsum("i,ijp,j->p", vinv[k], np.asarray(da), v[:, k])
    return lam[k], rho, np.real(np.conj(lam[k]) * dlam) / max(rho, 1e-300)


def stability(p: GovernorParams, dt: float = 0.01, mech: Mechanics = Mechanics(),
              grid: GridParams = GridParams()) -> dict:
    """The stability of the linearised discretised model of ``p`` (``step_matrices``; one
    eigenproblem per loop), plain floats: what every command, the tuner's check and the FCR
    assessment report.

    ``stable``: every eigenvalue of both loops inside the unit circle; ``spectral_radius``
    (and ``_closed_loop``, ``_governor``); ``decay_rate_per_s`` = -ln(rho)/dt of the least
    damped loop (> 0 stable) and ``slowest_time_constant_s``; ``slowest_mode``: that mode as
    the continuous rate s = ln(z)/dt (``loop``: "closed loop" or "governor droop loop";
    ``growth_rate_per_s`` Re s, > 0 grows; ``time_constant_s`` 1/|Re s|; ``period_s``
    2 pi/|Im s|, None for a real mode; ``spectral_radius`` |z|).

    ``p``: the settings; ``dt``: the integration step [s] (default 0.01 s); ``mech``: the
    actuator (default Table 1's: Ty, By, Td); ``grid``: the turbine and grid (default Table
    2's: K, Tw, M, D). ``dt``, ``mech`` and ``grid`` are static (a new value recompiles).

    >>> stability(GovernorParams())["stable"]
    True
    """
    a_cl, a_gov = _matrices_jit(gv.as_jnp(p), dt=float(dt), mech=mech, grid=grid)
    found = [(loop, dominant_eigenvalue(a)[0])
             for loop, a in (("closed loop", a_cl), ("governor droop loop", a_gov))]
    rc, rg = (float(abs(z)) for _, z in found)
    loop, z = max(found, key=lambda lz: abs(lz[1]))
    sc = complex(cmath.log(complex(z))) / dt if z != 0 else complex(-math.inf, 0.0)
    rho = max(rc, rg)
    rate = -math.log(rho) / dt if rho > 0 else math.inf
    mode = dict(loop=loop, growth_rate_per_s=sc.real, spectral_radius=float(abs(z)),
                time_constant_s=(1.0 / abs(sc.real)) if sc.real != 0 else math.inf,
                period_s=(2 * math.pi / abs(sc.imag)) if abs(sc.imag) > 1e-12 else None)
    return dict(stable=bool(rho < 1.0), spectral_radius=rho, spectral_radius_closed_loop=rc,
                spectral_radius_governor=rg, decay_rate_per_s=rate,
                slowest_time_constant_s=(1.0 / rate) if rate > 0 else math.inf,
                slowest_mode=mode,
                linearisation=f"one step at dt {dt:g} s, backlash and dead zones at zero width")


def mode_text(m: dict) -> str:
    """A mode of ``stability``'s ``slowest_mode`` in words."""
    osc = f", period {m['period_s']:.1f} s" if m.get("period_s") else ""
    if not m["growth_rate_per_s"] > 0:
        return f"its {m['loop']} has a mode that does not decay (marginally stable{osc})"
    return (f"its {m['loop']} has a mode growing at {m['growth_rate_per_s']:.3g} 1/s "
            f"(doubling every {math.log(2) / m['growth_rate_per_s']:.3g} s{osc})")
