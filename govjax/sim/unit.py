"""The unit driven by a frequency profile from steady state: governor and turbine in open loop.

No grid closes the loop: the control error e = -(f - 50)/50 [pu] is given (a test profile), the
governor's step (``model.governor.governor_step``, exact step functions) turns it into the GVO
and the turbine (``model.turbine.HydroTurbine`` or any object of that interface) into power.
What a prequalification test of one unit sees; the FCR checks (``analysis.fcr``) drive it.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp

from ..model import governor as gv
from ..model.governor import GovernorParams, Mechanics


@partial(jax.jit, static_argnames=("cfg", "turbine"))
def run_unit(p: GovernorParams, e, e0, cfg: gv.StepConfig, turbine, mech: Mechanics = Mechanics()):
    """dP [pu] of the unit driven by the error rows e [batch, n] [pu] from the steady state at e0.

    dP is relative to the initial steady state; row k's sample j is at t = j dt. ``cfg`` and
    ``turbine`` are static (hashable), the actuator ``mech`` traced.
    """
    p = gv.as_jnp(p)
    mech = Mechanics(*[jnp.asarray(v, jnp.float64) for v in mech])
    c = gv.coefficients(p, cfg)
    mc = gv.mech_coefficients(mech, cfg)
    s0 = gv.steady_state(p, cfg, e0, mech.by)
    q0 = turbine.init(s0.z)
    _, dp0 = turbine.step(q0, s0.z, cfg.dt)

    def one(row):
        def body(carry, ek):
            s, q = carry
            s, y = gv.governor_step(p, c, s, ek, cfg, mc)
            q, dp = turbine.step(q, y, cfg.dt)
            return (s, q), dp - dp0

        return jax.lax.scan(body, (s0, q0), row)[1]

    return jax.vmap(one)(e)
