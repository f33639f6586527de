"""Constraints of the tuner besides the parameter box: stability, response time, FCR.

Each constraint is a function g <= 0 in relative units (``constraint_values``, differentiable,
used by the optimiser) and a plain reported check (``check_constraints``); docs/model.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import jax
import jax.numpy as jnp

from ...model.governor import GovernorParams, Mechanics
from ...model.grid import GridParams
from ...model.linear import dominant_eigenvalue, response_time, stability
from ...model.plant import PlantConstants, turbine_of
from .. import fcr as fcr_mod
from ...model.governor import as_jnp

MIN_DECAY_RATE = 1e-3
"""Stability margin used in optimisation: the slowest linear mode must decay at >= 1e-3 1/s
(time constant <= 1000 s); the reported ``stable`` flag is spectral radius < 1."""


def stability_constraint(a_closed, da_closed, a_gov, da_gov, dt: float):
    """Stability constraint g (<= 0: the slowest mode decays at >= ``MIN_DECAY_RATE``) and dg/du
    from the step matrices and their derivatives [n, n, P] (numpy, one member), by the
    dominant eigenvalue of each loop (``model.linear.dominant_eigenvalue``)."""
    rho, drho = max((dominant_eigenvalue(a, da)[1:] for a, da in ((a_closed, da_closed),
                                                                  (a_gov, da_gov))),
                    key=lambda r: r[0])
    rate = -math.log(max(rho, 1e-300)) / dt
    drate = -drho / (max(rho, 1e-300) * dt)
    return (MIN_DECAY_RATE - rate) / MIN_DECAY_RATE * 0.1, -drate / MIN_DECAY_RATE * 0.1


@dataclass(frozen=True)
class Constraints:
    """Constraints besides the parameter box (and the objective bound of the problem)."""

    max_response_time: Optional[float] = None
    """T_r of eq. (17) at most this [s]; None: no bound."""
    fcr: Optional[str] = None
    """FCR product the settings must pass (``fcr-n``, ``fcr-d-up``, ``fcr-d-down``) or None."""
    stability_dt: float = 0.01
    """Integration step of the linearisation for the stability check [s]."""
    fcr_temperature: float = 0.01
    """Smooth minimum over frequency of the FCR margins during optimisation."""
    fcr_margin: float = 0.01
    """Target margin of the linear FCR checks during optimisation (>= 0 passes)."""
    confirm_fcr: bool = True
    """Confirm FCR compliance of every result by the simulated tests (``fcr.assess``)."""
    fcr_t_fme: float = fcr_mod.T_FME_S
    """T_FME of the frequency measurement F_FME = 1/(1 + s T_FME) in the FCR checks [s]
    (the requirements' default 1 s for an internally injected signal; 0: off)."""
    max_minutes_outside: Optional[float] = None
    """The closed loop's minutes outside 49.9-50.1 Hz over the record at most this [min];
    None: no bound. A count, without a gradient: checked on the exact results only
    (``minutes_outside_check``)."""

    def as_dict(self) -> dict:
        return dict(max_response_time_s=self.max_response_time, fcr=self.fcr,
                    max_minutes_outside=self.max_minutes_outside,
                    fcr_t_fme_s=self.fcr_t_fme,
                    stability=f"spectral radius < 1 of the one-step Jacobian at dt "
                              f"{self.stability_dt} s (backlash and dead zones at zero width)")

    def validate(self):
        if self.max_response_time is not None and not self.max_response_time > 0:
            raise ValueError(f"max response time {self.max_response_time} must be > 0 s")
        if self.fcr is not None:
            fcr_mod.product(self.fcr)
        if self.max_minutes_outside is not None and not self.max_minutes_outside >= 0:
            raise ValueError(f"max minutes outside 49.9-50.1 Hz {self.max_minutes_outside} "
                             "must be >= 0 min")
        if not self.fcr_t_fme >= 0:
            raise ValueError(f"T_FME {self.fcr_t_fme} must be >= 0 s (0 switches it off)")


def constraint_values(p: GovernorParams, cons: Constraints, mech: Mechanics = Mechanics(),
                      grid: GridParams = GridParams(), smooth: bool = True) -> dict:
    """Constraint functions g (jnp), each <= 0 when satisfied, in comparable (relative) units.
    The stability constraint is not among them: the optimiser computes it and its gradient
    outside jit (``stability_constraint``)."""
    out = {}
    if cons.max_response_time is not None:
        out["response_time"] = response_time(p.kp, p.ki, p.bp) / cons.max_response_time - 1.0
    if cons.fcr is not None:
        m = fcr_mod.fcr_margins(p, cons.fcr, mech=mech, turbine=_turbine(mech, grid),
                                t_fme=cons.fcr_t_fme,
                                temperature=cons.fcr_temperature if smooth else None)
        out["fcr_stability"] = cons.fcr_margin - m.stability
        if m.performance is not None:
            out["fcr_performance"] = cons.fcr_margin - m.performance
        if cons.fcr == "fcr-n":
            out["fcr_activation"] = req1_shortfall(p) / (0.9 * REQ1_SLACK) - 1.0
    return out


REQ1_SLACK = 0.05
"""FCR-N Req. 1: the stationary activation at 49.9 Hz may fall 5 % short of the theoretical."""


def static_activation_loss(p: GovernorParams):
    """Fraction of the theoretical stationary FCR-N activation lost to the dead zones in Req. 1's
    step sequence: the dead zone takes its half width off the 0.1 Hz step, the floating dead zone
    half its band (its output trails by half the band, + and - around the two 50.0 Hz holds whose
    mean 1/2 (P_ss,0 + P_ss,3) is the baseline of Eq. 1-2). Req. 1 allows 5 %."""
    step = 0.1 / 50.0
    return (p.dead_zone + 0.5 * p.floating_dead_zone) / step


REQ1_STEPS = ((30.0, 0.5), (60.0, -0.5), (360.0, 1.0), (660.0, -2.0), (960.0, 1.0))
"""The FCR-N step sequence as steps of the control error (time [s], size in 0.1 Hz)."""
REQ1_HOLD_ENDS = (360.0, 660.0, 960.0, 1260.0)
"""Ends of the holds of P_ss,0 ... P_ss,3 [s]; each P_ss is the mean of the last 60 s."""


def req1_settling_ratios(p: GovernorParams, window: float = 60.0):
    """Req. 1's ratios (49.9 Hz, 50.1 Hz mirrored) of the PI with droop alone (jnp): a unit step of
    the error gives 1 - r e^(s1 t), r = 1/(1 + bp Kp), s1 = -bp Ki/(1 + bp Kp) (the slow mode; the
    servo, delay, filter and turbine settle within seconds), summed over the sequence and
    averaged over each P_ss window in closed form. Matches the simulated step sequence within
    1e-3 for Table 3's settings; < 1 where the droop loop has not settled in 5 min."""
    r = 1.0 / (1.0 + p.bp * p.kp)
    s1 = -p.bp * p.ki / (1.0 + p.bp * p.kp)
    levels = []
    for end in REQ1_HOLD_ENDS:
        lv = 0.0
        for tk, a in REQ1_STEPS:
            if tk < end:
                m = (jnp.exp(s1 * (end - tk)) - jnp.exp(s1 * (end - window - tk))) / (window * s1)
                lv = lv + a * (1.0 - r * m)
        levels.append(lv)
    base = 0.5 * (levels[0] + levels[3])
    return levels[1] - base, base - levels[2]


def req1_shortfall(p: GovernorParams):
    """1 - the smaller Req. 1 ratio: settling (``req1_settling_ratios``) plus the dead zones'
    loss (``static_activation_loss``); Req. 1 allows 5 %."""
    up, down = req1_settling_ratios(p)
    return 1.0 - jnp.minimum(up, down) + static_activation_loss(p)


def _fcr_margins(p, prod, mech, turbine, t_fme):
    return fcr_mod.fcr_margins(p, prod, mech=mech, turbine=turbine, t_fme=t_fme)


_fcr_margins_jit = jax.jit(_fcr_margins, static_argnames=("prod", "mech", "turbine", "t_fme"))


def _turbine(mech: Mechanics, grid: GridParams):
    """The unit's turbine of the FCR checks: the plant's water time constant."""
    return turbine_of(PlantConstants(actuator=mech, grid=grid))


def check_constraints(p: GovernorParams, cons: Constraints, mech: Mechanics = Mechanics(),
                      grid: GridParams = GridParams(), simulated_fcr: Optional[bool] = None) -> dict:
    """Every constraint of one setting, as reported (plain values; no smoothing, no margins)."""
    st = stability(p, cons.stability_dt, mech, grid)
    tr = float(response_time(p.kp, p.ki, p.bp))
    res = dict(stability=st, response_time_s=tr,
               response_time_ok=cons.max_response_time is None or tr <= cons.max_response_time)
    ok = st["stable"] and res["response_time_ok"]
    if cons.fcr is not None:
        tb = _turbine(mech, grid)
        m = _fcr_margins_jit(as_jnp(p), prod=cons.fcr, mech=mech, turbine=tb,
                             t_fme=cons.fcr_t_fme)
        n_enc = fcr_mod.encirclements(p, cons.fcr, mech=mech, turbine=tb, t_fme=cons.fcr_t_fme)
        lin = dict(stability_margin=float(m.stability),
                   performance_margin=None if m.performance is None else float(m.performance),
                   encirclements=n_enc, t_fme_s=cons.fcr_t_fme)
        lin_ok = lin["stability_margin"] >= 0 and n_enc == 0 and (
            m.performance is None or lin["performance_margin"] >= 0)
        if cons.fcr == "fcr-n":
            lin["static_activation_margin"] = float(REQ1_SLACK - req1_shortfall(as_jnp(p)))
            lin_ok = lin_ok and lin["static_activation_margin"] >= 0
        fc = dict(product=cons.fcr, linear=lin, linear_passed=bool(lin_ok))
        sim = cons.confirm_fcr if simulated_fcr is None else simulated_fcr
        if sim and st["stable"]:
            rep = fcr_mod.assess(p, cons.fcr, plant=PlantConstants(actuator=mech, grid=grid),
                                 t_fme=cons.fcr_t_fme)
            fc["simulated_passed"] = bool(rep.passed)
            fc["failed"] = [f"{r.id} {r.name} ({r.basis})" for r in rep.requirements
                            if not r.passed]
            fc["passed"] = bool(rep.passed and lin_ok)
        else:
            fc["passed"] = bool(lin_ok)
        res["fcr"] = fc
        ok = ok and fc["passed"]
    res["feasible"] = bool(ok)
    return res


def minutes_outside_check(cons: Constraints, ex: dict) -> dict:
    """The bound on the minutes outside 49.9-50.1 Hz, on exact figures ``ex`` (with
    ``freq_minutes_outside_band``): {} without a bound, else the figure, the bound and whether
    it is met."""
    if cons.max_minutes_outside is None:
        return {}
    m = float(ex["freq_minutes_outside_band"])
    return dict(minutes_outside=dict(minutes=m, bound=float(cons.max_minutes_outside),
                                     ok=bool(m <= cons.max_minutes_outside)))
