"""The whole FCR check of one setting: each requirement as a ``Requirement`` (value, limit,
margin, pass), collected in an ``FcrReport``; and the summary over the paper's settings.

Requirements on the basis "simulated" come from the time-domain tests (``signals``), those on
the basis "linear" from the analytic F(jw) (``linear``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from ...model import governor as gv
from ...model.governor import GovernorParams, Mechanics
from ...model.turbine import HydroTurbine
from ...paper.tables import TABLE3, TABLE4
from .linear import frequency_grid, performance_curve, stability_curve, unit_response
from .products import (MARGIN_FACTOR, PERIODS, REQ1_BAND, REQ2_FRACTION, REQ3_ENERGY_S,
                       STABILITY_RADIUS, Product, product)
from .signals import (evaluate_step_sequence, interpolate_response, ramp_tests, simulate_response,
                      sine_tests, step_profile)


@dataclass
class Requirement:
    """One requirement's verdict: ``margin`` >= 0 passes (> 0 for a strict relation "<").

    ``id`` "Req. 1" ... "Req. 9"; ``basis`` "simulated" or "linear"; ``value`` and ``limit`` in
    ``unit`` (fraction of the theoretical activation, seconds for energies, or the Nyquist
    plane's units for Req. 8).
    """

    id: str
    name: str
    basis: str
    value: float
    limit: Any
    """a float, or (low, high) for relation "in" (Req. 1)"""
    relation: str
    passed: bool
    margin: float
    unit: str = ""
    note: str = ""

    def as_dict(self) -> dict:
        return dict(id=self.id, name=self.name, basis=self.basis, value=self.value,
                    limit=self.limit, relation=self.relation, passed=self.passed,
                    margin=self.margin, unit=self.unit, note=self.note)


def _req(id_, name, basis, value, limit, relation, unit="", note="", margin=None):
    value = float(value)
    if margin is None:
        margin = value - limit if relation.startswith(">") else limit - value
    passed = margin >= 0 if relation in (">=", "<=", "in") else margin > 0
    limit = tuple(float(v) for v in limit) if relation == "in" else float(limit)
    return Requirement(id_, name, basis, value, limit, relation, bool(passed), float(margin),
                       unit, note)


@dataclass
class FcrReport:
    """What ``assess`` found: the requirements and the tests' results (``as_dict``: JSON)."""

    product: str
    params: GovernorParams
    mech: Mechanics
    turbine: Any
    dt: float
    requirements: list
    sine: Optional[dict]
    linear: dict
    steps: Optional[dict] = None
    ramps: Optional[dict] = None
    extra: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """All requirements of the simulated tests (what a prequalification would see)."""
        return all(r.passed for r in self.requirements if r.basis != "linear")

    def requirement(self, id_, basis="simulated"):
        for r in self.requirements:
            if r.id == id_ and r.basis == basis:
                return r
        raise KeyError((id_, basis))

    def as_dict(self) -> dict:
        pr = product(self.product)
        d = dict(
            product=self.product,
            settings={k: float(v) for k, v in self.params._asdict().items()},
            mechanics=self.mech._asdict(),
            turbine=self.turbine.as_dict(),
            numerics=dict(dt_s=self.dt, integration="govjax exact step functions (ZOH)",
                          sine_fit="least squares, sine + constant + linear drift",
                          sine_settle_s="1200 s per period minus the stationary periods (>= 600 s)"),
            normalisation=dict(
                capacity_pu=float(pr.capacity_pu(self.params.bp)),
                text=f"dP_ss,theoretical = (df_FCR / 50) / bp = ({pr.df_fcr_hz} / 50) / "
                     f"{float(self.params.bp):g} pu of rated power (turbine static gain 1)"),
            grids=dict(stability=pr.stability_grid.as_dict(),
                       performance=pr.performance_grid.as_dict() if pr.performance_grid else None),
            passed=self.passed,
            passed_linear=all(r.passed for r in self.requirements if r.basis == "linear"),
            requirements=[r.as_dict() for r in self.requirements],
        )
        if self.sine is not None:
            d["sine_tests"] = [
                dict(period_s=float(T), gain=float(g), phase_deg=float(ph),
                     gain_linear=float(gl), phase_linear_deg=float(pl))
                for T, g, ph, gl, pl in zip(self.sine["periods"], self.sine["gain"],
                                            self.sine["phase_deg"], self.linear["gain_at_periods"],
                                            self.linear["phase_deg_at_periods"])]
        if self.ramps is not None:
            d["ramp_tests"] = {k: v for k, v in self.ramps.items() if k != "series"}
        if self.steps is not None:
            d["step_test"] = {k: v for k, v in self.steps.items() if k != "series"}
        return d


def _frequency_requirements(f, w, pr: Product, basis: str, note: str) -> list:
    out = []
    st = np.asarray(stability_curve(f, w, pr))
    k = int(np.argmin(st))
    out.append(_req("Req. 8", "stability: min |1 + F G_stab|", basis, st[k],
                    STABILITY_RADIUS * MARGIN_FACTOR, ">=",
                    note=f"{note}; worst at T = {2 * math.pi / w[k]:.1f} s; "
                         f"limit 0.95 x 0.43"))
    if pr.performance_grid is not None:
        pc = np.asarray(performance_curve(f, w, pr))
        k = int(np.argmax(pc))
        out.append(_req("Req. 9", "performance: max 0.95 |D G_perf / (1 + F G_perf)|", basis, pc[k],
                        1.0, "<", note=f"{note}; worst at T = {2 * math.pi / w[k]:.1f} s"))
    return out


def _linear_response(params, w, mech, turbine, pr: Product) -> dict:
    """The analytic F on the grid w (dead zones by describing function, and left out) and its
    gain and unwrapped phase at the tested periods."""
    wp = 2.0 * math.pi / np.asarray(PERIODS)
    f_lin = np.asarray(unit_response(params, w, mech=mech, turbine=turbine, prod=pr))
    f_lin_p = np.asarray(unit_response(params, wp, mech=mech, turbine=turbine, prod=pr))
    f_lin_ign = np.asarray(unit_response(params, w, mech=mech, turbine=turbine, prod=pr,
                                         filters_mode="ignore"))
    order = np.argsort(wp)
    ph_p = np.empty(len(wp))
    ph_p[order] = np.unwrap(np.angle(f_lin_p[order]))
    return dict(w=w, f=f_lin, f_ignore_dead_zones=f_lin_ign, gain_at_periods=np.abs(f_lin_p),
                phase_deg_at_periods=np.degrees(ph_p))


def _step_requirements(params, pr: Product, mech, turbine, dt, keep_series):
    """FCR-N Req. 1 from the simulated step sequence: (step-test dict, requirements)."""
    capacity = float(pr.capacity_pu(params.bp))
    t, f, ends = step_profile(dt)
    dp = simulate_response(params, f[None], pr, mech=mech, turbine=turbine, dt=dt)[0]
    steps = evaluate_step_sequence(dp, dt, capacity, ends)
    if keep_series:
        steps["series"] = dict(t=t, f_hz=f, dp=dp, ends=ends, capacity=capacity)
    reqs = []
    for key in ("49.9", "50.1"):
        r = steps[key]
        reqs.append(_req("Req. 1", f"stationary activation at {key} Hz", "simulated",
                         r["ratio"], REQ1_BAND, "in", unit="x theoretical",
                         margin=r["margin"],
                         note=f"limits {REQ1_BAND[0]} ... {REQ1_BAND[1]}"
                              + ("" if key == "49.9" else " (mirrored)")))
    return steps, reqs


def _ramp_requirements(params, pr: Product, mech, turbine, dt, keep_series):
    """FCR-D Req. 2, 3 and 4 from the simulated ramp tests: (ramp-test dict, requirements)."""
    ramps = ramp_tests(params, pr, mech=mech, turbine=turbine, dt=dt, keep_series=keep_series)
    sh = ramps["shallow"]
    reqs = [
        _req("Req. 2", "activated power at 7.5 s", "simulated", ramps["req2"],
             REQ2_FRACTION, ">=", "x theoretical", "worse of the two ramps"),
        _req("Req. 3", "activated energy in 7.5 s", "simulated", ramps["req3_s"],
             REQ3_ENERGY_S, ">=", "s x theoretical", "worse of the two ramps"),
        _req("Req. 4", "deactivated power at 7.5 s", "simulated",
             sh["req4_power"], REQ2_FRACTION, ">=", "x theoretical",
             "ramp back from full activation (reading: mirror of Req. 2)"),
        _req("Req. 4", "deactivated energy in 7.5 s", "simulated",
             sh["req4_energy_s"], REQ3_ENERGY_S, ">=", "s x theoretical",
             "ramp back (reading: mirror of Req. 3)"),
    ]
    return ramps, reqs


def assess(params: GovernorParams = GovernorParams(), prod="fcr-n", *,
           mech: Mechanics = Mechanics(), turbine=HydroTurbine(), dt: float = 0.01,
           simulate: bool = True, keep_series: bool = False, n_grid: int = 400) -> FcrReport:
    """Every requirement of the product for the settings: simulated tests and the linear F(jw).

    Requirements on the basis "simulated" come from the non-linear time-domain tests (what a
    prequalification test would see); "linear" from the analytic F(jw) without backlash (dead
    zones by their describing function at the test amplitude).
    """
    gv.validate_settings(params, mech)
    pr = product(prod)
    w = frequency_grid(n_grid)
    linear = _linear_response(params, w, mech, turbine, pr)
    reqs: list = []
    sine = steps = ramps = None
    if simulate:
        sine = sine_tests(params, pr, mech=mech, turbine=turbine, dt=dt, keep_series=keep_series)
        f_sim = interpolate_response(sine["periods"], sine["f"], w)
        sine["w"], sine["f_interp"] = w, f_sim
        reqs += _frequency_requirements(f_sim, w, pr, "simulated",
                                        "sine tests, F interpolated between the periods")
        if pr.direction == 0:
            steps, more = _step_requirements(params, pr, mech, turbine, dt, keep_series)
        else:
            ramps, more = _ramp_requirements(params, pr, mech, turbine, dt, keep_series)
        reqs += more
    note = "analytic F, no backlash" + (
        ", dead zones by describing function at 0.1 Hz"
        if (float(params.dead_zone) or float(params.floating_dead_zone)) else "")
    reqs += _frequency_requirements(linear["f"], w, pr, "linear", note)
    return FcrReport(pr.name, params, mech, turbine, dt, reqs, sine, linear, steps, ramps)


def paper_settings() -> list:
    """(label, GovernorParams) of Table 3's PI settings and Table 4's filters (on Table 1's PI)."""
    return [("T3 " + r.label, r.settings) for r in TABLE3] + \
        [("T4 " + r.label, r.settings) for r in TABLE4[1:]]


def paper_summary(prod="fcr-n", *, mech: Mechanics = Mechanics(), turbine=HydroTurbine(),
                  dt: float = 0.01) -> list:
    """``assess`` of every ``paper_settings`` row: JSON-able dicts (label, settings, passed,
    requirements)."""
    rows = []
    for label, p in paper_settings():
        rep = assess(p, prod, mech=mech, turbine=turbine, dt=dt)
        row = dict(label=label, settings={k: float(v) for k, v in p._asdict().items()},
                   passed=rep.passed, requirements=[r.as_dict() for r in rep.requirements])
        rows.append(row)
    return rows
