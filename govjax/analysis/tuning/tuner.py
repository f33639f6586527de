"""``tune``: the best setting under one bound, re-evaluated exactly (docs/model.md).

The optimiser works on the proxy; every candidate is then simulated exactly on the whole record,
and a round whose exact figures break the bound moves the proxy's target by its measured bias
and warm-starts again.
"""

from __future__ import annotations

import time
from typing import Optional, Sequence

import numpy as np

from ...model import governor as gv
from ...defaults import TUNE_ITERATIONS
from ...model.governor import GovernorParams
from .constraints import check_constraints, minutes_outside_check
from .optimiser import OptResult, Spec, optimise
from .problem import Problem
from .space import Space

SETTINGS = ("kp", "ki", "tf", "dead_zone", "floating_dead_zone", "bp")
"""The reported entries of a setting."""


class InfeasibleError(ValueError):
    """No setting meets the bound; ``best`` holds the best reachable setting and its figures."""


def describe(problem: Problem, p: GovernorParams, ex: Optional[dict] = None,
             simulated_fcr: Optional[bool] = None) -> dict:
    """One setting as reported: settings, exact figures, relative figures, constraints.

    ``problem``: the tuning ``Problem`` (its study, constraints, actuator and grid); ``p``:
    the setting; ``ex``: its exact figures (default: simulated now, ``problem.exact``); the
    relative figures are in percent of the default settings' (Table 1, ``problem.reference``).
    ``simulated_fcr``: whether the FCR constraint is also confirmed by the simulated tests
    (None: as the constraints say, ``Constraints.confirm_fcr``)."""
    if ex is None:
        ex = problem.exact([p])[0]
    ref = problem.reference()
    cons = check_constraints(p, problem.constraints, problem.mech, problem.grid, simulated_fcr)
    mo = minutes_outside_check(problem.constraints, ex)
    cons.update(mo, feasible=cons["feasible"] and all(v["ok"] for v in mo.values()))
    d = dict(settings={k: float(getattr(p, k)) for k in SETTINGS})
    d.update(ex)
    d.update(distance_pct=100 * ex["distance_pu"] / ref["distance_pu"],
             movements_pct=100 * ex["movements"] / ref["movements"] if ref["movements"] else None,
             freq_std_pct=100 * ex["freq_std_hz"] / ref["freq_std_hz"],
             response_time_s=cons["response_time_s"], stable=cons["stability"]["stable"],
             spectral_radius=cons["stability"]["spectral_radius"], feasible=cons["feasible"],
             constraints=cons)
    return d


def _bound_rel(problem: Problem, max_freq_std, max_distance):
    ref = problem.reference()
    eps_s = eps_w = np.inf
    if max_freq_std is not None:
        v = ref["freq_std_hz"] if max_freq_std == "default" else float(max_freq_std)
        if not v > 0:
            raise ValueError(f"--max-freq-std {v} must be > 0 Hz")
        eps_s = v / ref["freq_std_hz"]
    if max_distance is not None:
        v = ref["distance_pu"] if max_distance == "default" else float(max_distance)
        if not v > 0:
            raise ValueError(f"--max-distance {v} must be > 0 pu (strokes)")
        eps_w = v / ref["distance_pu"]
        if problem.amount_weight or problem.objective.kind != "distance":
            raise ValueError("--max-distance bounds the distance; it cannot be combined with "
                             "--amount-weight or another --objective")
    return eps_s, eps_w


def _starts(sp: Space, start: GovernorParams, multistart: bool) -> np.ndarray:
    """Box coordinates of the starts: the given setting and the middle of the box (the front
    showed a second basin, high Kp with a wide floating dead zone, that a start at the defaults
    does not reach)."""
    starts = [sp.u_of_theta(sp.theta_of(start))]
    if multistart and np.max(np.abs(starts[0] - sp.centre())) > 0.05:
        starts.append(sp.centre())
    return np.stack(starts)


def _judge_round(problem: Problem, res: OptResult, target: Spec, rnd: int, eps_s, eps_w,
                 minimise_wear: bool, best, rounds_log: list):
    """Simulate a round's candidates exactly and log them; returns (best so far as (score,
    setting, exact figures) or None, the next round's target moved by the proxy's bias)."""
    sp = problem.space
    ps_ = [sp.settings(t) for t in res.theta]
    exs = problem.exact(ps_)
    pref = problem.proxy_reference()
    es_new, ew_new = target.eps_s.copy(), target.eps_w.copy()
    for i, (p, ex) in enumerate(zip(ps_, exs)):
        w, s_ = problem.relative(ex)
        pw = float(problem.wear(res.values[i], pref))
        pstd = float(res.values[i][1] / pref[1])
        cons = check_constraints(p, problem.constraints, problem.mech, problem.grid,
                                 simulated_fcr=False)
        ok_bound = (s_ <= eps_s * (1 + 1e-9)) and (w <= eps_w * (1 + 1e-9)) and all(
            v["ok"] for v in minutes_outside_check(problem.constraints, ex).values())
        rounds_log.append(dict(round=rnd + 1, start="given" if i == 0 else "box centre",
                               settings=p._asdict(), wear_rel=w, std_rel=s_,
                               proxy_wear_rel=pw, proxy_std_rel=pstd,
                               target_std_rel=float(target.eps_s[i]),
                               target_wear_rel=float(target.eps_w[i]),
                               bound_met=bool(ok_bound), constraints_met=cons["feasible"]))
        score = w if minimise_wear else s_
        if ok_bound and cons["feasible"] and (best is None or score < best[0]):
            best = (score, p, ex)
        # the proxy's bias at this solution, for the next round
        if np.isfinite(eps_s):
            es_new[i] = target.eps_s[i] - (s_ - pstd) - (0.002 if s_ > eps_s else 0.0)
        if np.isfinite(eps_w):
            ew_new[i] = target.eps_w[i] - (w - pw) - (0.005 if w > eps_w else 0.0)
    return best, Spec(target.a_w, target.a_s, es_new, ew_new)


def _refuse_failed_fcr(problem: Problem, p: GovernorParams, ex: dict, described: dict,
                       rounds_log: list) -> None:
    """Raise ``InfeasibleError`` when the best setting fails the simulated FCR tests."""
    fc = described["constraints"].get("fcr")
    if fc is None or fc["passed"]:
        return
    err = InfeasibleError(
        f"infeasible: the best setting that passes the linear {fc['product']} checks ("
        + ", ".join(f"{k}={getattr(p, k):.4g}" for k in problem.space.names)
        + ") fails the simulated tests: " + "; ".join(fc.get("failed", [])))
    err.best = dict(settings=p._asdict(), **ex, constraints=described["constraints"])
    err.rounds = rounds_log
    raise err


def _tuned_result(problem: Problem, ex: dict, described: dict, minimise_wear: bool, eps_s,
                  eps_w, rounds_log: list, t_begin: float) -> dict:
    """The result dict of ``tune`` (without the hold-out)."""
    sp = problem.space
    ref = problem.reference()
    return dict(settings={k: described["settings"][k] for k in SETTINGS},
                distance_pu=ex["distance_pu"], movements=ex["movements"],
                freq_std_hz=ex["freq_std_hz"], freq_mean_offset_hz=ex["freq_mean_offset_hz"],
                response_time_s=described["response_time_s"], stable=described["stable"],
                constraints=described["constraints"],
                objective=problem.objective.key if minimise_wear else "freq_std_hz",
                wear_objective=problem.objective.as_dict(),
                freq_minutes_outside_band=ex.get("freq_minutes_outside_band"),
                **{k: v for k, v in ex.items() if k.startswith("damage_sum_")},
                bound=dict(freq_std_hz=None if not np.isfinite(eps_s) else
                           eps_s * ref["freq_std_hz"],
                           distance_pu=None if not np.isfinite(eps_w) else
                           eps_w * ref["distance_pu"]),
                default=dict(settings=GovernorParams()._asdict(), **ref),
                change_pct=dict(distance=100 * (ex["distance_pu"] / ref["distance_pu"] - 1),
                                freq_std=100 * (ex["freq_std_hz"] / ref["freq_std_hz"] - 1),
                                movements=100 * (ex["movements"] / ref["movements"] - 1)
                                if ref["movements"] else None),
                params=list(sp.names), bounds=sp.as_dict(), rounds=rounds_log,
                proxy=problem.proxy_info(), cost=dict(problem.counts),
                time_s=time.time() - t_begin)


def later_iterations(iterations: int) -> int:
    """Iterations of a round after the first (one that corrects the proxy's bias): half the
    first's, at least 10, never more than the first's. ``iterations``: the first round's (at
    least 1 is returned)."""
    return max(1, min(iterations, max(10, iterations // 2)))


class TuneJob:
    """What ``tune`` will run, for ``Study.cost`` / ``tune_cost`` before it runs: the proxy's
    reference; per round, ``iterations`` (later: ``later_iterations``) proxy gradients of every
    member and their final values, and the members' exact runs; the default's exact run; a
    hold-out. Charged to the same counter the run charges. Whether a second round is needed
    (the first missed its bound by the proxy's bias) is not known before: it is counted as
    ``SECOND_ROUND`` of one; a third round and the fallback search are not foreseen."""

    SECOND_ROUND = 0.5
    """The share of a second round in the estimate (about every other run needs one)."""

    def __init__(self, problem: Problem, iterations: int, members: int,
                 holdout_steps: int = 0):
        self.problem, self.iterations, self.members = problem, iterations, members
        self.holdout_steps = holdout_steps

    def charge(self, study, counter) -> None:
        """Charge ``counter`` (a ``CostCounter`` of the study's full simulations) with what the
        tuning plans to run (the class docstring). ``study``: the study charged for, unused
        here: the steps come from the problem's proxy and the hold-out's ``holdout_steps``."""
        pr = self.problem
        b, n_tan, steps = self.members, pr.space.size, pr.proxy_runs.steps
        w = self.SECOND_ROUND
        counter.proxy(b, n_tan, steps)                                   # the reference
        counter.proxy(b * (self.iterations + 1), n_tan, steps)           # round 1
        counter.proxy(round(w * b * (later_iterations(self.iterations) + 1)), n_tan, steps)
        counter.exact(round(b * (1 + w)) + 1)                  # the members, the default
        if self.holdout_steps:
            counter.exact(2, self.holdout_steps)


def tune_cost(problem: Problem, *, iterations: int = TUNE_ITERATIONS, multistart: bool = True,
              start: Optional[GovernorParams] = None, holdout=None) -> dict:
    """The estimated cost of ``tune`` (``TuneJob``), in full simulations of the problem's
    study, with the counter's counts; made before running, by the counter the run charges.

    ``problem``, ``iterations`` (the first round's), ``multistart``, ``start`` (default the
    plant's settings in service) and ``holdout`` (a Study, or None) are those ``tune`` is
    given: ``multistart`` and ``start`` decide how many members run, ``holdout`` adds its two
    exact runs (the tuned and the default settings)."""
    start = problem.study.plant.settings if start is None else start
    members = len(_starts(problem.space, start, multistart))
    job = TuneJob(problem, iterations, members, 0 if holdout is None else holdout.n_steps)
    return problem.study.cost(job)


def tune(problem: Problem, *, max_freq_std=None, max_distance=None,
         start: Optional[GovernorParams] = None, iterations: int = TUNE_ITERATIONS,
         rounds: int = 3, holdout=None, multistart: bool = True) -> dict:
    """The best setting of ``problem`` (a ``Problem``: its study, space, constraints, proxy
    and objective) under one bound, re-evaluated exactly on the study's whole record.

    Exactly one of ``max_freq_std`` [Hz] (minimise the wear subject to the closed-loop
    frequency std at most this) or ``max_distance`` [pu] (minimise the std subject to the
    distance at most this) must be given; either may be ``"default"``: the default settings'
    own figure on the same data. ``start``: where the search starts (default the plant's
    settings in service, which also fill the untuned entries). ``holdout``: a Study on which
    the tuned and the default settings are also evaluated exactly (never used for tuning).
    ``multistart``: optimise from the middle of the box as well as from ``start`` (in one
    batch) and keep the better exact result. ``iterations``: the first round's; ``rounds``:
    at most this many rounds, each moving the proxy's target by its measured bias.

    Returns a dict with ``settings`` (kp, ki, tf, dead_zone, floating_dead_zone, bp) and the exact
    ``distance_pu``, ``movements``, ``freq_std_hz`` of the tuned setting, the same for the
    defaults, the constraints' state, and the ``cost``: ``full_simulation_equivalents`` counted
    beside ``estimated_full_simulation_equivalents`` (``tune_cost``, made before running).
    """
    if not isinstance(problem, Problem):
        raise TypeError(f"tune takes a tuning Problem (Problem(study, ...)), got "
                        f"{type(problem).__name__}")
    if (max_freq_std is None) == (max_distance is None):
        raise ValueError("give exactly one of max_freq_std (--max-freq-std HZ) or max_distance "
                         "(--max-distance PU)")
    t_begin = time.time()
    start = problem.study.plant.settings if start is None else start
    problem.space.check_start(start)
    gv.validate_settings(start, problem.mech)
    estimate = tune_cost(problem, iterations=iterations, multistart=multistart, start=start,
                         holdout=holdout)
    eps_s, eps_w = _bound_rel(problem, max_freq_std, max_distance)
    minimise_wear = max_freq_std is not None
    u = _starts(problem.space, start, multistart)
    target = Spec.make(len(u), a_w=1.0 if minimise_wear else 0.0,
                       a_s=0.0 if minimise_wear else 1.0, eps_s=eps_s, eps_w=eps_w)
    rounds_log = []
    best = _rounds(problem, u, target, range(max(1, rounds)), iterations, eps_s, eps_w,
                   minimise_wear, rounds_log)
    if best is None:
        # the rounds did not reach the constraints' feasible set within the bound (e.g. FCR
        # checks far from the start): search the best reachable value of the bounded quantity
        # under the constraints, and when it meets the bound, minimise again from there
        reach = _best_reachable(problem, start, minimise_wear)
        if _meets(problem, reach, eps_s, eps_w):
            u = reach[4]
            target = Spec.make(len(u), a_w=target.a_w[0], a_s=target.a_s[0], eps_s=eps_s,
                               eps_w=eps_w)
            best = _rounds(problem, u, target, range(max(1, rounds), 2 * max(1, rounds)),
                           iterations, eps_s, eps_w, minimise_wear, rounds_log)
            if best is None:  # the reachable point itself meets everything
                best = (problem.relative(reach[1])[0 if minimise_wear else 1], reach[0],
                        reach[1])
    if best is None:
        _raise_infeasible(problem, start, minimise_wear, eps_s, eps_w, rounds_log, reach)
    _, p, ex = best
    described = describe(problem, p, ex)
    _refuse_failed_fcr(problem, p, ex, described, rounds_log)
    out = _tuned_result(problem, ex, described, minimise_wear, eps_s, eps_w, rounds_log, t_begin)
    if holdout is not None:
        out["holdout"] = evaluate_on(holdout, [GovernorParams(**out["settings"]), GovernorParams()],
                                     ["tuned", "default"], problem.cost)
    out["cost"] = dict(problem.counts, estimated_full_simulation_equivalents=estimate[
        "full_simulation_equivalents"])
    return out


def evaluate_on(study, settings: Sequence[GovernorParams], labels: Sequence[str],
                counter=None) -> dict:
    """Exact figures of several settings on another study (e.g. days held out from tuning),
    through its batch path; ``counter`` (a ``CostCounter``) is charged their cost.

    ``study``: the Study to evaluate on; ``settings``: the ``GovernorParams`` to simulate;
    ``labels``: one name per setting, the keys of the result (each a dict of the exact
    figures; with a label ``default``, every entry also gets ``distance_pct`` and
    ``freq_std_pct`` relative to it); the result's ``duration_s`` is the study's [s]."""
    r = study.simulate_batch(list(settings))
    if counter is not None:
        counter.exact(len(settings), study.n_steps)
    keys = ("distance_pu", "movements", "freq_std_hz", "freq_mean_offset_hz",
            "raw_distance_pu", "freq_minutes_outside_band")
    out = {lab: {k: float(getattr(r, k)[i]) for k in keys} for i, lab in enumerate(labels)}
    if "default" in out:
        d = out["default"]
        for lab, e in out.items():
            e["distance_pct"] = 100 * e["distance_pu"] / d["distance_pu"]
            e["freq_std_pct"] = 100 * e["freq_std_hz"] / d["freq_std_hz"]
    out["duration_s"] = study.duration_s
    return out


def _infeasible_message(problem: Problem, start, p, ex, cons, minimise_wear, eps_s,
                        eps_w) -> str:
    """Why no setting met the bound, with the best reachable value of the bounded quantity."""
    ref = problem.reference()
    what = "frequency std" if minimise_wear else "GV distance"
    if minimise_wear:
        bound, best, unit = eps_s * ref["freq_std_hz"], ex["freq_std_hz"], "Hz"
        if not cons["feasible"]:
            best = None
    else:
        bound, best, unit = eps_w * ref["distance_pu"], ex["distance_pu"], "pu"
    why = []
    if problem.constraints.fcr:
        fails = [s for s in (start, p) if not check_constraints(
            s, problem.constraints, problem.mech, problem.grid, simulated_fcr=False)["feasible"]]
        if len(fails) == 2:
            why.append(f"no setting found passes {problem.constraints.fcr} within the bounds")
    at = ", ".join(f"{k}={getattr(p, k):.4g}" for k in problem.space.names)
    if best is not None and best <= bound and problem.constraints.fcr:
        # the bound is reachable within the linearised constraints: what failed is the
        # confirmation by the simulated tests
        return (f"infeasible: settings within the bounds reach a {what} of {best:.6g} {unit} "
                f"(bound {bound:.6g} {unit}, e.g. at {at}) and pass the linearised "
                f"{problem.constraints.fcr} checks, but none found passes the simulated "
                f"{problem.constraints.fcr} tests (see govjax fcr for the failing requirement)")
    msg = (f"infeasible: no setting within the bounds and constraints has a {what} of at most "
           f"{bound:.6g} {unit}")
    if best is not None:
        msg += f"; the best reachable is about {best:.6g} {unit} at {at}"
    if why:
        msg += " (" + "; ".join(why) + ")"
    return msg


def _rounds(problem: Problem, u, target: Spec, rounds, iterations: int, eps_s, eps_w,
            minimise_wear: bool, rounds_log: list):
    """Optimise and judge exactly, round after round (each moving the proxy's target by its
    bias), until a round gives a setting within the bound and the constraints (returned as
    (score, setting, exact figures)); None when none did."""
    best = None
    for rnd in rounds:
        first = rnd == rounds[0]
        res = optimise(problem, u, target, iterations=iterations if first else
                       later_iterations(iterations), lr=0.1 if first else 0.03,
                       desc=f"tune round {rnd + 1}")
        best, target = _judge_round(problem, res, target, rnd, eps_s, eps_w, minimise_wear, best,
                                    rounds_log)
        if best is not None:
            return best
        u = res.u
    return None


def _best_reachable(problem: Problem, start, minimise_wear: bool) -> tuple:
    """(setting, exact figures, constraints, feasible, box coordinates of both members): the
    least value of the bounded quantity under the constraints, from the start and the middle
    of the box."""
    sp = problem.space
    spec = Spec.make(2, a_w=1e-3 if minimise_wear else 1.0, a_s=1.0 if minimise_wear else 0.0)
    u0 = np.stack([sp.u_of_theta(sp.theta_of(start)), sp.centre()])
    res = optimise(problem, u0, spec, iterations=30, desc="best reachable")
    cands = [sp.settings(t) for t in res.theta]
    exs = problem.exact(cands)
    cons = [check_constraints(p, problem.constraints, problem.mech, problem.grid,
                              simulated_fcr=False) for p in cands]
    key = "freq_std_hz" if minimise_wear else "distance_pu"
    # a member within the constraints first, then the least value
    i = min(range(len(cands)), key=lambda j: (not cons[j]["feasible"], exs[j][key]))
    order = [i] + [j for j in range(len(cands)) if j != i]
    return cands[i], exs[i], cons[i], cons[i]["feasible"], res.u[order]


def _meets(problem: Problem, reach: tuple, eps_s, eps_w) -> bool:
    w, s_ = problem.relative(reach[1])
    return bool(reach[3] and s_ <= eps_s * (1 + 1e-9) and w <= eps_w * (1 + 1e-9))


def _raise_infeasible(problem: Problem, start, minimise_wear, eps_s, eps_w, rounds_log,
                      reach=None):
    """Say why no setting met the bound, and the best reachable value of the bounded quantity."""
    p, ex, cons, _, _ = reach if reach is not None else _best_reachable(problem, start,
                                                                         minimise_wear)
    err = InfeasibleError(_infeasible_message(problem, start, p, ex, cons, minimise_wear, eps_s,
                                              eps_w))
    err.best = dict(settings=p._asdict(), **ex, constraints=cons)
    err.rounds = rounds_log
    raise err


def split_holdout(study, days: Optional[float]):
    """(tuning study, held-out study or None): the last ``days`` days held out, both read as
    the whole record is."""
    if days is None:
        return study, None
    rec = study.record
    if not days > 0:
        raise ValueError(f"--holdout-days {days} must be > 0")
    hold = days * 86400.0
    span = sum(s.span_s for s in rec.segments)
    if hold >= span - 3 * rec.interval_s:
        raise ValueError(f"--holdout-days {days} leaves no data to tune on (the record is "
                         f"{span / 86400:.3g} days)")
    cut = span - hold
    return study.slice(None, cut), study.slice(cut, None)
