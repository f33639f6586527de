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
from ...model.linear import stability
from ...model.plant import DEFAULT_PLANT, Plant, turbine_of
from ...paper.tables import TABLE3, TABLE4
from .linear import (axis_crossings, encirclements, frequency_grid, performance_curve,
                     stability_curve, unit_response)
from .products import (CROSSING_LIMIT, K_MIN, K_SS_FRACTION, MARGIN_FACTOR, REQ1_BAND,
                       REQ10_LIMIT, REQ2_FRACTION, REQ3_ENERGY_S, REQ4_ENERGY_S,
                       STABILITY_RADIUS, T_FME_S, Product, product)
from .ramps import ramp_tests
from .signals import (evaluate_step_sequence, interpolate_response, simulate_response,
                      sine_tests, step_profile)


@dataclass
class Requirement:
    """One requirement's verdict: ``margin`` >= 0 passes (> 0 for a strict relation "<").

    ``id`` "Req. 1" ... "Req. 10" (and "Req. 1b"); ``basis`` "simulated" or "linear";
    ``value`` and ``limit`` in ``unit`` (fraction of the theoretical activation, seconds for
    energies, or the Nyquist plane's units for Req. 8).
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
    source: str = ""
    """the requirement's place in the Nordic FCR technical requirements (section, equation)"""

    def as_dict(self) -> dict:
        """Every field as a plain dict (a result's JSON entry of the requirement)."""
        return dict(id=self.id, name=self.name, basis=self.basis, value=self.value,
                    limit=self.limit, relation=self.relation, passed=self.passed,
                    margin=self.margin, unit=self.unit, note=self.note, source=self.source)


def _req(id_, name, basis, value, limit, relation, unit="", note="", margin=None, source=""):
    value = float(value)
    if margin is None:
        margin = value - limit if relation.startswith(">") else limit - value
    passed = margin >= 0 if relation in (">=", "<=", "in") else margin > 0
    limit = tuple(float(v) for v in limit) if relation == "in" else float(limit)
    return Requirement(id_, name, basis, value, limit, relation, bool(passed), float(margin),
                       unit, note, source)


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
    """t_fme_s, mode_shifting, readings, capacity (what ``as_dict`` adds to the JSON)"""

    @property
    def passed(self) -> bool:
        """All requirements of the simulated tests (what a prequalification would see)."""
        return all(r.passed for r in self.requirements if r.basis != "linear")

    def requirement(self, id_, basis="simulated"):
        """The requirement ``id_`` (e.g. "Req. 8") on ``basis`` ("simulated" or "linear"); the
        first of several with that id (Req. 8 has three entries); KeyError when none."""
        for r in self.requirements:
            if r.id == id_ and r.basis == basis:
                return r
        raise KeyError((id_, basis))

    def as_dict(self) -> dict:
        """The report as ``govjax fcr``'s JSON: product, settings, actuator, turbine,
        numerics, the normalisation (theoretical capacity), the grids, the verdicts
        (``passed``, ``passed_linear``), the requirements, ``extra`` and the sine, ramp and step
        tests' figures (without their time series)."""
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
        d.update(self.extra)
        if self.sine is not None:
            d["sine_tests"] = [
                dict(period_s=float(T), gain=float(g), phase_deg=float(ph),
                     gain_linear=float(gl), phase_linear_deg=float(pl), linearity=float(lr))
                for T, g, ph, gl, pl, lr in zip(
                    self.sine["periods"], self.sine["gain"], self.sine["phase_deg"],
                    self.linear["gain_at_periods"], self.linear["phase_deg_at_periods"],
                    self.sine["linearity"])]
        if self.ramps is not None:
            d["ramp_tests"] = {k: v for k, v in self.ramps.items() if k != "series"}
        if self.steps is not None:
            d["step_test"] = {k: v for k, v in self.steps.items() if k != "series"}
        return d


SRC_REQ8 = "§3.2 Req. 8, Eq. 10, §4.4 Eq. 33"
SRC_REQ9 = "§3.3 Req. 9, Eq. 11, Tab. 7, §4.4 Eq. 33"


def largest_k_dyn(f, w, pr: Product, t_fme) -> float:
    """The largest K_dyn <= 1 (steps of 0.001 down to 0.5) with which Req. 9 passes: F / K_dyn
    in the closed loop (§3.3); 0.5 when none does.

    ``f``: the unit's response F on the grid ``w`` [rad/s]; ``pr``: the FCR ``Product`` (its
    Req. 9 grid); ``t_fme``: the measurement lag T_FME [s] (0: off)."""
    for k in np.arange(1.0, 0.4995, -0.001):
        if float(np.max(np.asarray(performance_curve(f, w, pr, t_fme, k)))) < 1.0:
            return float(k)
    return 0.5


def frequency_requirements(f, w, pr: Product, basis: str, note: str, t_fme: float,
                           closed_loop: Optional[dict]) -> list:
    """Req. 8 (distance to -1, negative-axis crossings, closed-loop poles unless ``closed_loop``
    is None) and Req. 9 of F on the grid w.

    ``f``: the unit's response F(jw) on ``w`` [rad/s]; ``pr``: the FCR ``Product`` (its
    stability and performance grids); ``basis``: "simulated" or "linear", written into each
    entry; ``note``: where F came from, the start of each entry's note; ``t_fme``: the
    measurement lag T_FME [s] (0: off); ``closed_loop``: ``closed_loop_check``'s dict."""
    fme = f"T_FME {t_fme:g} s" if t_fme else "no F_FME"
    st = np.asarray(stability_curve(f, w, pr, t_fme))
    k = int(np.argmin(st))
    out = [_req("Req. 8", "stability: min |1 + F G_stab|", basis, st[k],
                STABILITY_RADIUS * MARGIN_FACTOR, ">=",
                note=f"{note}, {fme}; worst at T = {2 * math.pi / w[k]:.1f} s; limit 0.95 x 0.43; "
                     "sign F G (Eq. 10), not the box's -F G", source=SRC_REQ8)]
    cr = axis_crossings(f, w, pr, t_fme)
    out.append(_req("Req. 8", "stability: negative real axis crossings of F G_stab", basis,
                    float(np.min(cr)) if cr.size else 0.0, CROSSING_LIMIT, ">",
                    note=f"{len(cr)} crossing(s) in the tested periods, {fme}; each at Re > "
                         "-(1 - 0.4085) (0.0 when none)", source=SRC_REQ8))
    if closed_loop is not None:
        out.append(_req("Req. 8", "stability: unstable closed-loop poles", basis,
                        closed_loop["unstable_poles"], 0.0, "<=",
                        note=closed_loop["note"], source=SRC_REQ8 + ", Nyquist criterion"))
    pc = np.asarray(performance_curve(f, w, pr, t_fme))
    k = int(np.argmax(pc))
    out.append(_req("Req. 9", "performance: max 0.95 |D G_perf / (1 + F G_perf)|", basis, pc[k],
                    1.0, "<", note=f"{note}, {fme}, K_dyn 1; worst at T = "
                                   f"{2 * math.pi / w[k]:.1f} s", source=SRC_REQ9))
    return out


def closed_loop_check(params, pr: Product, mech, turbine, dt, t_fme) -> dict:
    """Unstable poles of the unit's own droop loop (``model.linear.stability``, at dt) plus
    those of the loop F G_stab with the grid (encirclements of -1 on 1e-5 ... 1e3 rad/s).

    ``params``: the settings; ``pr``: the FCR ``Product`` (its stability grid); ``mech``: the
    actuator; ``turbine``: the turbine model; ``dt``: the integration step [s]; ``t_fme``:
    the measurement lag T_FME [s] (0: off)."""
    own = stability(params, dt=dt, mech=mech)["spectral_radius_governor"]
    n = encirclements(params, pr, mech=mech, turbine=turbine, t_fme=t_fme)
    own_unstable = own >= 1.0
    poles = (1 if own_unstable else 0) + (max(n, 0) if not own_unstable else 0)
    note = (f"unit's own loop spectral radius {own:.6f}; encirclements of -1 by the linear "
            f"F G_stab over w 1e-5 ... 1e3 rad/s: {n} (the sine tests cover the tested periods "
            "only, so both bases use the linearised model)")
    return dict(unstable_poles=float(poles), encirclements=n, own_spectral_radius=own, note=note)
def _linear_response(params, w, mech, turbine, pr: Product, mode_shifting=False) -> dict:
    """The analytic F on the grid w (dead zones by describing function, and left out) and its
    gain and unwrapped phase at the tested periods."""
    wp = 2.0 * math.pi / np.asarray(pr.periods(mode_shifting))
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
    return steps, step_requirements(steps, "simulated")


def step_requirements(steps, basis) -> list:
    """FCR-N Req. 1 entries of ``evaluate_step_sequence``'s result.

    ``steps``: that result (its 49.9 and 50.1 Hz ratios and margins); ``basis``: "simulated" or
    "linear", written into each entry."""
    reqs = []
    for key in ("49.9", "50.1"):
        r = steps[key]
        reqs.append(_req("Req. 1", f"stationary activation at {key} Hz", basis,
                         r["ratio"], REQ1_BAND, "in", unit="x theoretical",
                         margin=r["margin"], source="§3.1.1 Req. 1, Eq. 1-2, Tab. 3",
                         note=f"limits {REQ1_BAND[0]} ... {REQ1_BAND[1]}"
                              + ("" if key == "49.9" else " (mirrored)")
                              + "; baseline 1/2 (P_ss,0 + P_ss,3); P_ss = mean of the last "
                                "60 s of each hold (reading: the window is not defined)"))
    return reqs


def _ramp_requirements(params, pr: Product, mech, turbine, dt, keep_series, reading, integrand):
    """FCR-D Req. 1, 1b, 2, 3 and 4 from the simulated ramp sequence: (ramp dict, requirements)."""
    ramps = ramp_tests(params, pr, mech=mech, turbine=turbine, dt=dt, reading=reading,
                       integrand=integrand, keep_series=keep_series)
    return ramps, ramp_requirements(ramps, "simulated")


def ramp_requirements(ramps, basis) -> list:
    """FCR-D Req. 1, 1b, 2, 3 and 4 entries of ``evaluate_ramps``'s result.

    ``ramps``: that result (as ``ramps.ramp_tests`` returns it); ``basis``: "simulated" or
    "linear", written into each entry."""
    act, de = ramps["activation"], ramps["deactivation"]
    src = "Tab. 4"
    reqs = [
        _req("Req. 1", "stationary activation P_ss,3 - P_ss,4", basis, ramps["req1"],
             REQ1_BAND, "in", "x theoretical", source=f"§3.1.2 Req. 1, {src}",
             margin=min(ramps["req1"] - REQ1_BAND[0], REQ1_BAND[1] - ramps["req1"]),
             note="ramps 3-4 (49.5 -> 49.9 Hz, mirrored for down); P_ss = mean of the last 60 s"),
    ]
    for x in (7, 8):
        r = ramps[f"req1b_{x}"]
        reqs.append(_req("Req. 1b", f"FCR-N + FCR-D, ramps 6 -> {x}", basis, r["ratio"],
                         REQ1_BAND, "in", "x T_X", source=f"§3.1.2 Req. 1b, {src}",
                         margin=min(r["ratio"] - REQ1_BAND[0], REQ1_BAND[1] - r["ratio"]),
                         note=f"T_X = dP_N,th + {r['a']:g} dP_D,th = {r['target_pu']:.4g} pu"))
    ramp_note = ("ramp 5 to 49.0 Hz (51.0 Hz), t0 = 690 s; dP from the power just before the "
                 "ramp (reading A; B: a logged setpoint)")
    reqs += [
        _req("Req. 2", "activated power at 7.5 s", basis, act["req2"], REQ2_FRACTION,
             ">=", "x theoretical", ramp_note, source=f"§3.1.2 Req. 2, {src}"),
        _req("Req. 3", "activated energy in 7.5 s", basis, act["req3_s"], REQ3_ENERGY_S,
             ">=", "s x theoretical", ramp_note, source=f"§3.1.2 Req. 3, Eq. 4, {src}"),
        _req("Req. 4", "deactivation: max running integral of (dP - ref)", basis,
             de["req4_s"], REQ4_ENERGY_S, "<=", "s x theoretical",
             f"ramps 1-2, t_n = {de['t_n']:g} s, ref = min(|dP(t_n)|, 0.5 dP_th) = "
             f"{de['reference_pu']:.4g} pu, window 40 s, integrand {de['integrand']} "
             f"(other reading: {'positive part only' if de['integrand'] == 'signed' else 'signed'})"
             f"; dP_th not scaled by K", source=f"§3.1.2 Req. 4, Fig. 5, {src}"),
    ]
    return reqs


def linearity_requirement(sine, basis="simulated") -> Requirement:
    """Req. 10 entry of the sine tests (the worst period). ``sine``: ``signals.sine_tests``'s
    result (its ``periods`` and ``linearity``); ``basis``: written into the entry."""
    k = int(np.argmax(sine["linearity"]))
    return _req("Req. 10", "dynamic linearity: residual / sine of the fit", basis,
                sine["linearity"][k], REQ10_LIMIT, "<",
                note=f"worst at T = {sine['periods'][k]:g} s; each period T separately, fit with "
                     "constant and drift (reading; other: each cycle)", source="§3.4.1 Req. 10")


def capacity(reqs, pr: Product, bp, k_dyn_req9, rated_mw=None) -> dict:
    """Reduction factors and capacity (Eq. 3, 5; the digest's reading of K): K_ss = min(1,
    dP_meas / (0.95 dP_th)); K_dyn = min(1, Req. 2 / 0.86, Req. 3 / 3.2 (FCR-D), the largest K
    with which Req. 9 passes); C = min(K_ss, K_dyn) dP_th; qualifies when K >= 0.9 (FCR-N),
    0.75 (FCR-D).

    ``reqs``: the report's requirements (those on the basis "simulated" are used); ``pr``: the
    FCR ``Product``; ``bp``: the permanent droop bp [pu/pu] (it sets dP_th); ``k_dyn_req9``:
    the largest K_dyn with which Req. 9 passes (``largest_k_dyn``); ``rated_mw``: the unit's
    rated power [MW], which adds ``capacity_mw`` (None: left out)."""
    sim = {(r.id, r.name): r for r in reqs if r.basis == "simulated"}
    r1 = [r.value for r in sim.values() if r.id == "Req. 1"]
    k_ss = min([1.0] + [v / K_SS_FRACTION for v in r1]) if r1 else None
    k_dyn = [1.0, k_dyn_req9]
    for r in sim.values():
        if r.id == "Req. 2":
            k_dyn.append(r.value / REQ2_FRACTION)
        elif r.id == "Req. 3":
            k_dyn.append(r.value / REQ3_ENERGY_S)
    k_dyn = max(0.0, min(k_dyn))
    k = k_dyn if k_ss is None else min(k_ss, k_dyn)
    cap = float(pr.capacity_pu(bp))
    out = dict(k_ss=k_ss, k_dyn=k_dyn, k=k, k_min=K_MIN[pr.name], k_passed=bool(k >= K_MIN[pr.name]),
               capacity_pu=k * cap, theoretical_pu=cap, source="§3.1.1-3.1.2 Eq. 3, 5",
               note="K cures under-delivery only (Req. 1, 2, 3, 9), not Req. 4, 8 or 10")
    if rated_mw is not None:
        out["capacity_mw"] = k * cap * float(rated_mw)
    return out


def assess(params: GovernorParams = GovernorParams(), prod="fcr-n", *,
           plant: Plant = DEFAULT_PLANT, ideal_turbine: bool = False, turbine=None,
           dt: float = 0.01, simulate: bool = True, keep_series: bool = False,
           n_grid: int = 400, t_fme: float = T_FME_S, mode_shifting: bool = False,
           ramp_reading: str = "rate", req4_integrand: str = "signed",
           rated_mw: Optional[float] = None) -> FcrReport:
    """Every requirement of the product for the settings: simulated tests and the linear F(jw).

    ``plant``: the unit's actuator and turbine (``model.plant``; its rated power where
    ``rated_mw`` is not given); ``ideal_turbine``: dP = dY (Tw 0); ``turbine``: another turbine
    model (the ``model.turbine.HydroTurbine`` interface) instead of the plant's.

    Requirements on the basis "simulated" come from the non-linear time-domain tests (what a
    prequalification test would see); "linear" from the analytic F(jw) without backlash (dead
    zones by their describing function at the test amplitude). F_FME (``t_fme`` [s], 0: off) is
    applied once, to the frequency-domain checks (Req. 8, 9).

    ``params``: the settings (default Table 1's); ``prod``: fcr-n (default), fcr-d-up or
    fcr-d-down; ``dt``: the integration step of the simulated tests [s] (default 0.01 s);
    ``simulate``: run the time-domain tests (False: the linear checks only);
    ``keep_series``: keep the tests' time series in the report; ``n_grid``: points of the
    frequency grid over the tested periods (default 400); ``mode_shifting``: FCR-D also tested
    at the high-stability periods (90, 150, 300 s); ``ramp_reading``: Tab. 4's ramp times,
    "rate" (default) or "printed"; ``req4_integrand``: Req. 4's integrand, "signed" (default)
    or "positive".
    """
    mech = plant.actuator
    turbine = turbine_of(plant, ideal_turbine) if turbine is None else turbine
    if rated_mw is None and isinstance(plant, Plant) and plant.unit.rated_mw is not None:
        rated_mw = float(plant.unit.rated_mw)
    gv.validate_settings(params, mech)
    if not t_fme >= 0:
        raise ValueError(f"T_FME {t_fme} must be >= 0 s (0 switches the measurement lag off)")
    pr = product(prod)
    per = pr.periods(mode_shifting)
    w = frequency_grid(n_grid, (min(per), max(per)))
    linear = _linear_response(params, w, mech, turbine, pr, mode_shifting)
    loop = closed_loop_check(params, pr, mech, turbine, dt, t_fme)
    reqs: list = []
    sine = steps = ramps = None
    f_k = linear["f"]
    if simulate:
        sine = sine_tests(params, pr, mech=mech, turbine=turbine, dt=dt, keep_series=keep_series,
                          periods=per)
        f_sim = interpolate_response(sine["periods"], sine["f"], w)
        sine["w"], sine["f_interp"] = w, f_sim
        f_k = f_sim
        reqs += frequency_requirements(f_sim, w, pr, "simulated",
                                        "sine tests, F interpolated between the periods", t_fme,
                                        loop)
        reqs.append(linearity_requirement(sine))
        if pr.direction == 0:
            steps, more = _step_requirements(params, pr, mech, turbine, dt, keep_series)
        else:
            ramps, more = _ramp_requirements(params, pr, mech, turbine, dt, keep_series,
                                             ramp_reading, req4_integrand)
        reqs += more
    note = "analytic F, no backlash" + (
        ", dead zones by describing function at 0.1 Hz"
        if (float(params.dead_zone) or float(params.floating_dead_zone)) else "")
    reqs += frequency_requirements(linear["f"], w, pr, "linear", note, t_fme, loop)
    extra = dict(t_fme_s=float(t_fme), mode_shifting=bool(mode_shifting),
                 periods_s=[float(x) for x in per],
                 readings=dict(ramp_times=ramp_reading, req4_integrand=req4_integrand),
                 closed_loop=loop,
                 capacity=capacity(reqs, pr, params.bp, largest_k_dyn(f_k, w, pr, t_fme), rated_mw))
    return FcrReport(pr.name, params, mech, turbine, dt, reqs, sine, linear, steps, ramps, extra)


def paper_settings() -> list:
    """(label, GovernorParams) of Table 3's PI settings and Table 4's filters (on Table 1's PI)."""
    return [("T3 " + r.label, r.settings) for r in TABLE3] + \
        [("T4 " + r.label, r.settings) for r in TABLE4[1:]]


def paper_summary(prod="fcr-n", *, plant: Plant = DEFAULT_PLANT, ideal_turbine: bool = False,
                  dt: float = 0.01, **options) -> list:
    """``assess`` of every ``paper_settings`` row (``options``: those of ``assess``): JSON-able
    dicts (label, settings, passed, requirements, capacity).

    ``prod``: the FCR product (default fcr-n); ``plant``: the unit's actuator and turbine
    (default the paper's); ``ideal_turbine``: dP = dY (Tw 0); ``dt``: the integration step of
    the simulated tests [s] (default 0.01 s). An unknown keyword in ``options`` raises
    TypeError."""
    rows = []
    for label, p in paper_settings():
        rep = assess(p, prod, plant=plant, ideal_turbine=ideal_turbine, dt=dt, **options)
        row = dict(label=label, settings={k: float(v) for k, v in p._asdict().items()},
                   passed=rep.passed, requirements=[r.as_dict() for r in rep.requirements],
                   capacity=rep.extra["capacity"], t_fme_s=rep.extra["t_fme_s"])
        rows.append(row)
    return rows
