"""Pareto fronts of GV travel against frequency quality, and their comparison with baselines.

``front(problem, n_points)`` traces the trade-off between the GV movement distance (wear) and
the closed-loop frequency standard deviation by epsilon constraints on the std, all points
optimised at once (one vmapped batch of the smooth proxy, ``tune.optimise``):

1. the defaults (Table 1) and the paper's settings (Tables 3 and 4) are simulated exactly
   (``evaluate_paper``); the top of the std range is the largest of 120 % of the default's std
   and the std of every paper setting inside the tuned space (+1 point), so that the front spans
   every paper point it is compared with;
2. phase 1 (half the iterations, from the start setting): point 0 minimises the std (the
   anchor), the last point minimises the distance with the std at most the top of the range,
   the others the distance under std bounds evenly spaced in between;
3. phase 2: the bounds are re-spaced at equal arc length along the phase-1 front (the steep
   part near the lowest std gets its share of points), the nearest ones moved just below the
   default's std and each in-space paper setting's std (so a front point can dominate it), and
   each point is warm-started from the phase-1 points that bracket its new bound;
4. every point is re-evaluated exactly on the whole record; the proxy's bias at each point
   (exact std minus proxy std, relative to the default's) is measured and reported
   (``proxy_bias``), and each point whose exact std breaks its bound is re-optimised once with
   the bound moved by that bias (as ``tune`` does between its rounds) and kept when it then
   meets it;
5. the point at the default's std is ``tune``'s (least wear with the std at most the default's,
   the same procedure and options as ``govjax tune --max-freq-std default``), so every front
   has a point there and ``chosen`` agrees with ``tune``;
6. points that break a constraint or are dominated by another point found are dropped (and
   listed), so the front is non-dominated among the points found.

The baselines (``govjax.analysis.baselines``: random search, NSGA-II) run at the same number of
full simulations (``tune.Problem.counts``); the fronts are compared by the hypervolume of their
non-dominated feasible points in a common region of interest (``hypervolumes``). docs/model.md.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple, Optional, Sequence

import numpy as np

from ..defaults import PARETO_ITERATIONS, PARETO_POINTS
from ..model.governor import GovernorParams
from ..paper import tables as paper
from . import baselines as base_methods
from .dominance import dominates, hypervolume_2d, nondominated  # noqa: F401
from . import fcr
from .tuning.constraints import check_constraints
from .tuning.optimiser import Spec, optimise
from .tuning.problem import Problem
from .tuning.space import Space
from .tuning.tuner import InfeasibleError, TuneJob, describe, tune

HV_MARGIN = 0.05
"""The hypervolume's reference point lies this fraction of the front's range beyond its worst
distance (the std's end of the region is the top of the front's range)."""


# ============================================================================ paper points
def paper_rows() -> list:
    """(label, short label, table, settings) of every setting of Tables 3 and 4 (defaults once)."""
    out = []
    for i, r in enumerate(paper.TABLE3):
        out.append((f"T3 {r.label}", "default" if i == 0 else f"T3-{i + 1}", 3, r.settings))
    short = {"Dead zone": "dz", "Floating dead zone": "fdz", "Linear filter": ""}
    for r in paper.TABLE4[1:]:
        lab = r.label
        for k, v in short.items():
            if lab.startswith(k):
                lab = (v + lab[len(k):]).strip()
        out.append((f"T4 {r.label}", lab.replace("+-", "±"), 4, r.settings))
    return out


def in_space(space: Space, p: GovernorParams) -> tuple:
    """(inside, why not): the setting is reachable by the tuner (tuned entries within bounds,
    untuned ones at the base). ``space``: the tuned ``Space`` (its names, bounds and base);
    ``p``: the setting (``GovernorParams``); "why not" is empty when it is inside."""
    for k in GovernorParams._fields:
        v = float(getattr(p, k))
        if k in space.names:
            i = space.names.index(k)
            if not (space.lo[i] - 1e-12 <= v <= space.hi[i] + 1e-12):
                return False, f"{k} = {v:g} is outside the bounds {space.lo[i]:g}:{space.hi[i]:g}"
        elif abs(v - float(getattr(space.base, k))) > 1e-12:
            return False, f"{k} = {v:g} is not tuned (--params) and differs from the base"
    return True, ""


def evaluate_paper(problem: Problem, fcr_product: Optional[str] = None) -> list:
    """Exact figures, constraints and (optionally) FCR compliance of every paper setting.

    ``problem``: the tuning ``Problem`` whose study the settings of Tables 3 and 4
    (``paper_rows``) are simulated on; each row is ``describe``'s dict (the linear constraints
    only) with its ``label``, ``short``, ``table`` and whether it is ``in_space``.
    ``fcr_product``: an FCR product (fcr-n, fcr-d-up, fcr-d-down) whose simulated tests
    (``fcr.assess`` on the study's plant) give each row ``fcr_passed``; None: not assessed."""
    rows = paper_rows()
    ex = problem.exact([r[3] for r in rows], desc="paper settings")
    out = []
    for (label, short, table, p), e in zip(rows, ex):
        d = describe(problem, p, e, simulated_fcr=False)
        inside, why = in_space(problem.space, p)
        d.update(label=label, short=short, table=table, in_space=inside, outside_why=why)
        if fcr_product is not None:
            rep = fcr.assess(p, fcr_product, plant=problem.study.plant)
            d["fcr_passed"] = bool(rep.passed)
        out.append(d)
    return out


def _arc_grid(rel_front: np.ndarray, n: int) -> np.ndarray:
    """n std values at equal arc length along a front given as [k, 2] (wear, std), in the plane
    (log wear, std) with each axis scaled by its range (the ends included). The log keeps the
    steep end near the lowest std (where the wear doubles for a fraction of a percent of std)
    from taking all the points."""
    f = rel_front[np.argsort(rel_front[:, 1])]
    z = np.stack([np.log(np.maximum(f[:, 0], 1e-12)), f[:, 1]], axis=1)
    span = np.maximum(z.max(axis=0) - z.min(axis=0), 1e-12)
    seg = np.sqrt(np.sum(np.square(np.diff(z / span, axis=0)), axis=1))
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    if arc[-1] <= 0:
        return np.linspace(f[0, 1], f[-1, 1], n)
    return np.interp(np.linspace(0, arc[-1], n), arc, f[:, 1])


def _snap_targets(grid: np.ndarray, targets: Sequence[float], margin: float = 0.002) -> tuple:
    """Move an interior grid value a hair below each target (the default's std, the paper
    settings' stds), so that a front point can dominate it: always for the first target, for the
    others only where the nearest free grid value is within half the local spacing (coverage of
    the range comes first). Returns (grid, which entries were snapped)."""
    g = np.sort(grid.copy())
    snapped = np.zeros(g.size, bool)
    orig = g.copy()
    targets = list(targets)
    for k, t in enumerate(targets[:1] + sorted(targets[1:])):
        if not (g[0] < t - margin < g[-1]):
            continue
        free = [i for i in range(1, g.size - 1) if not snapped[i]]
        if not free:
            break
        i = min(free, key=lambda j: abs(orig[j] - t))
        half = 0.5 * min(orig[i] - orig[i - 1], orig[i + 1] - orig[i])
        # the first target (the default's std: "same frequency quality, least wear") always
        # gets a point; the others only where that keeps the coverage
        if k == 0 or abs(orig[i] - t) <= half:
            g[i] = t - margin
            snapped[i] = True
    order = np.argsort(g)
    return g[order], snapped[order]


# ============================================================================ the front
class _Phase1(NamedTuple):
    """Phase 1 of ``front``: its result and its non-dominated points sorted by std."""

    result: object
    """The optimiser's result (``OptResult``) of every point."""
    ok: np.ndarray
    """Which points carry on (finite and non-dominated on the proxy)."""
    front: np.ndarray
    """Their relative (wear, std) on the proxy [k, 2], by rising std."""
    u: np.ndarray
    """Their box coordinates [k, P]."""
    origin: np.ndarray
    """Which start each came from (0: the given setting, 1: the middle of the box)."""


def _std_range(paper_points, std_max_rel):
    """(in-space feasible paper points, top of the std range, first guess of its bottom)."""
    inside = [p for p in (paper_points or []) if p["in_space"] and p["feasible"]]
    if std_max_rel is None:
        std_max_rel = max([1.2] + [p["freq_std_pct"] / 100 + 0.01 for p in inside])
    guess_lo = min([0.95] + [p["freq_std_pct"] / 100 - 0.01 for p in inside])
    return inside, float(std_max_rel), guess_lo


def _weights(n: int):
    """(a_w, a_s): point 0 minimises the std (a 1e-3 weight on the wear breaks ties), the
    others the wear."""
    a_w = np.ones(n)
    a_s = np.zeros(n)
    a_w[0], a_s[0] = 1e-3, 1.0
    return a_w, a_s


def _phase1(problem: Problem, u_start, eps1, iterations: int, temperatures) -> _Phase1:
    """Phase 1 from two starts, alternating along the range: the given setting and the middle
    of the box (high Kp with a wide floating dead zone is a second basin that the defaults'
    start misses); of the two starts' points, the non-dominated ones carry on."""
    sp = problem.space
    n = eps1.size
    a_w, a_s = _weights(n)
    u_init = np.tile(u_start, (n, 1))
    u_init[1::2] = sp.centre()
    r1 = optimise(problem, u_init, Spec(a_w, a_s, eps1, np.full(n, np.inf)),
                  iterations=iterations, lr=0.1, lr_end=0.02, temperatures=temperatures,
                  desc="front, phase 1")
    pref = problem.proxy_reference()
    rel1 = np.stack([problem.wear(r1.values, pref), r1.values[:, 1] / pref[1]], axis=1)
    ok = np.all(np.isfinite(rel1), axis=1)
    ok[ok] = nondominated(rel1[ok])
    order = np.argsort(rel1[ok, 1])
    origin = (np.arange(n) % 2)[ok][order]
    return _Phase1(r1, ok, rel1[ok][order], r1.u[ok][order], origin)


def _warm_starts(ph: _Phase1, grid: np.ndarray, size: int) -> np.ndarray:
    """Phase 2's starts: u interpolated between the phase-1 points that bracket each new bound
    (point 0, the std's minimum, carries on from its own phase-1 point)."""
    f1, u1, origin = ph.front, ph.u, ph.origin
    u2 = np.empty((grid.size, size))
    for i, e in enumerate(grid):
        j = int(np.searchsorted(f1[:, 1], e))
        if j <= 0:
            u2[i] = u1[0]
        elif j >= len(f1):
            u2[i] = u1[-1]
        elif origin[j - 1] != origin[j]:
            # the bracketing points lie in different basins (different starts): a blend of the
            # two is neither; start from the one with less wear and let the restoration step
            # bring the std within the new bound
            u2[i] = u1[j] if f1[j, 0] < f1[j - 1, 0] else u1[j - 1]
        else:
            w = (e - f1[j - 1, 1]) / max(f1[j, 1] - f1[j - 1, 1], 1e-12)
            u2[i] = (1 - w) * u1[j - 1] + w * u1[j]
    u2[0] = ph.result.u[0] if ph.ok[0] else u1[0]
    return u2


def _correct_bias(problem: Problem, r2, eps2, iterations: int, temperature: float) -> tuple:
    """(theta, proxy_bias): the phase-2 points, those whose exact std broke their bound
    re-optimised once from where they were with the bound moved by the proxy's bias there (the
    whole batch at once, one compiled shape; the others keep their setting unless the round
    gives them less wear within their bound), and the bias report."""
    sp = problem.space
    pref = problem.proxy_reference()
    v, _ = problem.proxy(r2.theta, temperature)
    exs = problem.exact([sp.settings(t) for t in r2.theta], desc="front points")
    rel = np.array([problem.relative(e) for e in exs])
    bias = rel[:, 1] - v[:, 1] / pref[1]
    tol = 1 + 1e-9
    over = np.isfinite(eps2) & (rel[:, 1] > eps2 * tol)
    theta = np.array(r2.theta, copy=True)
    report = dict(std_rel=bias.tolist(), wear_rel=(rel[:, 0] - problem.wear(v, pref)).tolist(),
                  over_bound_before=int(over.sum()), corrected=[])
    if not over.any():
        return theta, report
    eps3 = np.where(over, eps2 - bias - 0.002, eps2)
    a_w, a_s = _weights(eps2.size)
    r3 = optimise(problem, r2.u, Spec(a_w, a_s, eps3, np.full(eps2.size, np.inf)),
                  iterations=max(5, iterations), lr=0.1, lr_end=0.003,
                  temperatures=(temperature, temperature), final_values=False,
                  desc="front, bias correction")
    ex3 = problem.exact([sp.settings(t) for t in r3.theta], desc="front points")
    for i in range(1, eps2.size):
        w3, s3 = problem.relative(ex3[i])
        if s3 <= eps2[i] * tol and (over[i] or w3 < rel[i, 0]):
            theta[i] = r3.theta[i]
            report["corrected"].append(i)
    return theta, report


TUNE_ITERATIONS_PER_FRONT = 40 / 30
"""The front's point at the default's std gets this many ``tune`` iterations per front
iteration: at the front's default 30, tune's default 40 (the same run as ``govjax tune
--max-freq-std default``)."""


def _tune_point(problem: Problem, start: GovernorParams, iterations: int,
                tuned: Optional[dict] = None) -> Optional[dict]:
    """The front's point at the default's std: ``tune``'s least-wear setting with the std at
    most the default's (None when ``tune`` finds none, e.g. under FCR constraints). ``tuned``:
    the result of that ``tune`` run on ``problem`` where the caller has it already."""
    if tuned is None:
        try:
            tuned = tune(problem, start=start, max_freq_std="default",
                         iterations=max(1, round(TUNE_ITERATIONS_PER_FRONT * iterations)))
        except InfeasibleError:
            return None
    p = GovernorParams(**tuned["settings"])
    d = describe(problem, p, problem.exact([p])[0])
    d["std_bound_pct"] = 100.0
    d["role"] = "the default's std (tune)"
    return d


def _exact_points(problem: Problem, theta, eps2, snapped, extra=()) -> tuple:
    """(kept, dropped): the points simulated exactly; those that break a constraint or are
    dominated by another found are dropped, each saying why."""
    sp = problem.space
    pts_p = [sp.settings(t) for t in theta]
    pts_e = problem.exact(pts_p, desc="front points")
    points = []
    for i, (p, e) in enumerate(zip(pts_p, pts_e)):
        d = describe(problem, p, e)
        d["std_bound_pct"] = None if i == 0 else 100 * float(eps2[i])
        d["role"] = "min std" if i == 0 else ("std bound at a paper setting's or the default's"
                                              if snapped[i] else "std bound")
        points.append(d)
    points += list(extra)
    rel = np.array([problem.relative(p) for p in points])
    feas = np.array([p["feasible"] for p in points])
    nd = np.zeros(len(points), bool)
    if feas.any():
        idx = np.flatnonzero(feas)
        nd[idx[nondominated(rel[idx])]] = True
    kept, dropped = [], []
    for p, f, k in zip(points, feas, nd):
        if f and k:
            kept.append(p)
        else:
            same = any(q is not p and q["settings"] == p["settings"] for q in kept)
            p["dropped_because"] = "breaks a constraint" if not f else (
                "the same setting as another point" if same else
                "dominated by another point found")
            dropped.append(p)
    kept.sort(key=lambda p: p["freq_std_hz"])
    return kept, dropped


def front(problem: Problem, n_points: int = PARETO_POINTS, *, iterations: int = PARETO_ITERATIONS,
          std_max_rel: Optional[float] = None, paper_points: Optional[list] = None,
          start: GovernorParams = GovernorParams(), snap_to_paper: bool = True,
          tune_point=True) -> dict:
    """Trace the front (see the module docstring): all ``n_points`` settings optimised at once.
    ``tune_point``: add ``tune``'s point at the default's std (True: run it; a dict: the result
    of a ``tune(..., max_freq_std="default")`` on ``problem`` already run; False: leave it out).

    Phase 1 (half the iterations): point 0 minimises the std (a 1e-3 weight on the wear breaks
    ties), the last point minimises the wear with the std at most the top of the range, the others
    the wear under std bounds evenly spaced in between, all from ``start``. Phase 2: the bounds are
    re-spaced at equal arc length along the phase-1 front (so its steep part gets its share of
    points), the nearest ones moved to the default's std and to the std of each paper setting
    inside the space (so that a front point can dominate it), and every point warm-started from
    the phase-1 points on either side of its new bound. Then all are simulated exactly; points
    that break a constraint or are dominated by another found are dropped.

    ``problem``: the tuning ``Problem``; ``n_points``: at least 2 (default 12);
    ``iterations``: both phases together (default 30); ``std_max_rel``: the top of the std
    range as a fraction of the default's std (None: the largest of 1.2 and each in-space
    feasible paper setting's std + 0.01); ``paper_points``: the rows of ``evaluate_paper``
    that set the range and the snapped bounds (None: none); ``start``: the phase-1 start
    (default Table 1's settings), also ``tune``'s; ``snap_to_paper``: move the nearest
    bounds just below the default's std and the in-space paper settings' stds (False: keep the
    arc-length grid)."""
    if n_points < 2:
        raise ValueError(f"--points {n_points}: a front needs at least 2 points")
    t_begin = time.time()
    sp = problem.space
    sp.check_start(start)
    counts_before = dict(problem.counts)
    ref = problem.reference()
    inside, s_hi, guess_lo = _std_range(paper_points, std_max_rel)
    it1 = max(1, iterations // 2)
    it2 = max(1, iterations - it1)
    t0, t1 = problem.proxy_spec.t_start, problem.proxy_spec.t_end
    t_mid = math.sqrt(t0 * t1)
    n = n_points
    eps1 = np.linspace(guess_lo, s_hi, n)
    eps1[0] = np.inf
    ph = _phase1(problem, sp.u_of_theta(sp.theta_of(start)), eps1, it1, (t0, t_mid))
    f1 = ph.front
    s_lo = float(f1[0, 1])
    grid = _arc_grid(f1[f1[:, 1] <= s_hi + 1e-9], n) if len(f1) > 1 else eps1
    grid[0], grid[-1] = s_lo, s_hi
    targets = [1.0] + [p["freq_std_pct"] / 100 for p in inside] if snap_to_paper else []
    grid, snapped = _snap_targets(grid, targets)
    u2 = _warm_starts(ph, grid, sp.size)
    eps2 = grid.copy()
    eps2[0] = np.inf
    a_w, a_s = _weights(n)
    r2 = optimise(problem, u2, Spec(a_w, a_s, eps2, np.full(n, np.inf)), iterations=it2,
                  lr=0.04, lr_end=0.003, temperatures=(t_mid, t1), final_values=False,
                  desc="front, phase 2")
    theta, bias = _correct_bias(problem, r2, eps2, it2, t1)
    tp = None
    if isinstance(tune_point, dict):
        tp = _tune_point(problem, start, iterations, tune_point)
    elif tune_point:
        tp = _tune_point(problem, start, iterations)
    kept, dropped = _exact_points(problem, theta, eps2, snapped, [] if tp is None else [tp])
    cost = {k: problem.counts[k] - counts_before.get(k, 0) for k in problem.counts}
    return dict(points=kept, dropped=dropped, std_range_pct=[100 * s_lo, 100 * s_hi],
                phase1=dict(iterations=it1, proxy_front_rel=f1.tolist()), proxy_bias=bias,
                iterations=iterations, cost=cost, time_s=time.time() - t_begin, default=ref)


def choose(points: list, default: dict, key: str = "distance_pu") -> Optional[dict]:
    """What a user would pick first: the least wear (``key``: the objective's exact figure, GV
    travel by default) with a frequency std no worse than the default's (None when no point has
    that). ``points``: the front's points (dicts of exact figures, as ``front`` returns them);
    ``default``: the default settings' exact figures (its ``freq_std_hz`` is the bound)."""
    ok = [p for p in points if p["freq_std_hz"] <= default["freq_std_hz"] * (1 + 1e-9)]
    return min(ok, key=lambda p: p[key]) if ok else None


MATCH_PCT = 2.0
"""A paper setting that no front point dominates is *matched* when its distance is at most this
much below the front's line (linear between the two front points around its std)."""


def _against_line(d: dict, x, fr, order, wear: str = "distance") -> list:
    """A paper point ``x`` (distance, std) inside the front's std range against the front's line
    there: sets ``front_distance_at_its_std_pu``, ``gap_pct`` and ``matched`` in ``d``; returns
    the reason it is not dominated."""
    fd = float(np.interp(x[1], fr[order, 1], fr[order, 0]))
    j = int(np.searchsorted(fr[order, 1], x[1]))
    d["front_distance_at_its_std_pu"] = fd
    d["gap_pct"] = 100 * (x[0] / fd - 1)
    d["matched"] = bool(d["gap_pct"] >= -MATCH_PCT)
    a, b = int(order[max(j - 1, 0)]) + 1, int(order[min(j, len(order) - 1)]) + 1
    if d["matched"] and d["gap_pct"] >= 0:
        return [f"matched: {d['gap_pct']:.1f} % more {wear} than the front's line between "
                f"points {a} and {b} at its std, but between them (no single point has both its "
                "std and its distance)"]
    if d["matched"]:
        return [f"matched: within {abs(d['gap_pct']):.1f} % of the front's line between points "
                f"{a} and {b} (a front point at its std would dominate it if the front is convex "
                "there)"]
    return [f"the front misses it: {abs(d['gap_pct']):.1f} % below the line between points {a} "
            f"and {b}"]


def compare_paper(points: list, paper_pts: list, key: str = "distance_pu") -> list:
    """For each paper setting: which front points dominate it in (wear ``key``, std), or why
    none does. ``points``: the front's points (``front``); ``paper_pts``: the paper's rows
    (``evaluate_paper``). A setting no point dominates but within ``MATCH_PCT`` of the line
    between the front points around its std is ``matched``."""
    out = []
    fr = np.array([[p[key], p["freq_std_hz"]] for p in points]).reshape(-1, 2)
    order = np.argsort(fr[:, 1]) if len(fr) else np.array([], int)
    for q in paper_pts:
        x = np.array([q[key], q["freq_std_hz"]])
        dom = [int(i) for i in range(len(fr)) if dominates(fr[i], x)]
        d = dict(label=q["label"], short=q["short"], in_space=q["in_space"],
                 dominated_by=dom, dominated=bool(dom))
        if not dom:
            why = []
            if len(fr) and fr[:, 1].min() <= x[1] <= fr[:, 1].max():
                why = _against_line(d, x, fr, order,
                                    "distance" if key == "distance_pu" else key)
            else:
                d["matched"] = False
            if not q["in_space"]:
                why.insert(0, "outside the tuned space: " + q["outside_why"])
            if not q["feasible"]:
                why.insert(0, "it breaks a constraint")
            if len(fr) and x[1] < fr[:, 1].min():
                why.append("its std is below every front point's")
            if len(fr) and x[1] > fr[:, 1].max():
                why.append("its std is above the front's range")
            d["why_not_dominated"] = "; ".join(why) or "no front point"
        out.append(d)
    return out


# ============================================================================ against baselines
def feasible_front(problem: Problem, settings, exact) -> list:
    """The non-dominated points among the feasible ones of evaluated settings.

    ``problem``: the tuning ``Problem`` (its linear constraints decide feasibility; the
    simulated FCR tests are not run; its ``relative`` figures decide domination);
    ``settings``: the ``GovernorParams`` evaluated; ``exact``: their exact figures (dicts), in
    the same order. Returns one dict per kept point: its settings and figures."""
    feas = [check_constraints(p, problem.constraints, problem.mech, problem.grid,
                              simulated_fcr=False)["feasible"] for p in settings]
    pts = [(p, e) for p, e, f in zip(settings, exact, feas) if f]
    if not pts:
        return []
    rel = np.array([problem.relative(e) for _, e in pts])
    nd = nondominated(rel)
    return [dict(settings=p._asdict(), **e) for (p, e), k in zip(pts, nd) if k]


def hypervolumes(problem: Problem, fronts: dict, std_max_rel: float,
                 key: str = "distance_pu") -> dict:
    """Hypervolume of each named front (lists of exact points) in relative units (distance and
    std as fractions of the default's) within the common region std <= ``std_max_rel``, with the
    reference point's distance 5 % of the range beyond the worst distance of any front there
    (``key``: the wear figure, the objective's; distance by default).

    ``problem``: the tuning ``Problem`` (the default's figures, ``reference``, normalise);
    ``fronts``: {name: list of point dicts with ``key`` and ``freq_std_hz``}; ``std_max_rel``:
    the top of the region as a fraction of the default's std."""
    ref = problem.reference()
    rel = {k: np.array([[p[key] / ref[key],
                         p["freq_std_hz"] / ref["freq_std_hz"]] for p in v]).reshape(-1, 2)
           for k, v in fronts.items()}
    inside = np.concatenate([r[r[:, 1] <= std_max_rel] for r in rel.values()])
    d_max = inside[:, 0].max() if len(inside) else 1.0
    d_min = inside[:, 0].min() if len(inside) else 0.0
    ref_pt = np.array([d_max + HV_MARGIN * (d_max - d_min), std_max_rel])
    out = dict(reference_point_rel=ref_pt.tolist(),
               reference_point={key: float(ref_pt[0] * ref[key]),
                                "freq_std_hz": float(ref_pt[1] * ref["freq_std_hz"])},
               units=f"relative: ({key} / default's) x (std / default's)", values={})
    for k, r in rel.items():
        out["values"][k] = hypervolume_2d(r, ref_pt)
    return out


# ============================================================================ plot


BASELINES = ("random",)
"""The baselines ``pareto`` can run beside the front (``baselines.random_search``)."""


def _run_baselines(problem: Problem, names: Sequence[str], budget: int, seed: int) -> tuple:
    """({name: result}, {name: front}) of each baseline at ``budget`` full simulations."""
    results, fronts = {}, {}
    for name in names:
        tb = time.time()
        if name != "random":
            raise ValueError(f"unknown baseline {name!r}; choose {', '.join(BASELINES)}")
        b = base_methods.random_search(problem, budget, seed)
        bf = feasible_front(problem, b["settings"], b["exact"])
        fronts[name] = bf
        results[name] = dict(
            method=b["method"], simulations=b["simulations"], budget=budget, front=bf,
            all_points=[{k: e[k] for k in ("distance_pu", "freq_std_hz", problem.objective.key)}
                        for e in b["exact"]],
            time_s=time.time() - tb,
            **{k: b[k] for k in ("rejected", "generations", "pop_size", "seed") if k in b})
    return results, fronts


class FrontJob:
    """What ``pareto`` will run, for ``Study.cost`` / ``pareto_cost``: the proxy's reference,
    phase 1 and phase 2 of every point, the bias check (and its correction for about half
    the points), the exact runs of the points, of the paper's settings and of the default,
    and the tuner's point at the default's std (``tuner.TuneJob``); charged to the counter the
    run charges."""

    CORRECTED = 0.5
    """The share of points whose exact std breaks its bound and is optimised again."""

    def __init__(self, problem: Problem, n_points: int, iterations: int, tune_point: bool,
                 baselines: int = 0):
        self.problem, self.n, self.iterations = problem, n_points, iterations
        self.tune_point, self.baselines = tune_point, baselines

    def charge(self, study, counter) -> None:
        """Charge ``counter`` (a ``CostCounter`` of ``study``'s full simulations) with what the
        front plans to run (the class docstring), each baseline at the front's budget, and the
        paper's settings. ``study``: the problem's study (its counter sizes the budget)."""
        front = study.counter()
        self._front(study, front)
        for k, v in front.counts.items():
            counter.counts[k] += v
        budget = math.ceil(front.full_simulation_equivalents)
        counter.exact(self.baselines * budget)           # each baseline: the front's budget
        counter.exact(len(paper_rows()))                  # the paper's, the default among them

    def _front(self, study, counter) -> None:
        pr, n = self.problem, self.n
        n_tan, steps = pr.space.size, pr.proxy_runs.steps
        it1 = max(1, self.iterations // 2)
        it2 = max(1, self.iterations - it1)
        counter.proxy(n, n_tan, steps)                    # the proxy's reference
        counter.proxy(n * (it1 + 1), n_tan, steps)        # phase 1 and its final values
        counter.proxy(n * it2, n_tan, steps)              # phase 2
        counter.proxy(n, n_tan, steps)                    # the bias check
        counter.exact(n)
        k = int(round(self.CORRECTED * n))
        counter.proxy(k * max(5, it2), n_tan, steps)      # the bias correction
        counter.exact(k + 1)                              # and the default
        if self.tune_point:
            TuneJob(pr, max(1, round(TUNE_ITERATIONS_PER_FRONT * self.iterations)), 2
                    ).charge(study, counter)


def pareto_cost(problem: Problem, *, n_points: int = PARETO_POINTS,
                iterations: int = PARETO_ITERATIONS, tune_point=True,
                baselines: Sequence[str] = ()) -> dict:
    """The estimated cost of ``pareto`` (``FrontJob``) in full simulations of the problem's
    study, made before running by the counter the run charges.

    ``problem``, ``n_points``, ``iterations`` (defaults 12 and 30), ``tune_point`` and
    ``baselines`` are those ``pareto`` is given: only ``tune_point=True`` charges a ``tune``
    run (a dict is a run made already), and each baseline runs at the front's budget."""
    return problem.study.cost(FrontJob(problem, n_points, iterations, tune_point is True,
                                       len(baselines)))


def pareto(problem: Problem, *, n_points: int = PARETO_POINTS,
           iterations: int = PARETO_ITERATIONS, baselines: Sequence[str] = (),
           std_max_rel: Optional[float] = None, seed: int = 0,
           start: Optional[GovernorParams] = None, tune_point=True) -> dict:
    """The front of ``problem`` (a ``Problem``: its study, space, constraints, proxy and
    objective; :func:`front`), the paper's settings on the same basis, the comparison, the
    point a user would choose, hypervolumes and (optionally) ``baselines`` (``BASELINES``) in
    one result dict. ``tune_point``: add ``tune``'s point at the default's std (see
    :func:`front`). ``cost``: ``full_simulation_equivalents`` counted beside
    ``estimated_full_simulation_equivalents`` (``pareto_cost``, made before running).

    ``n_points``: the front's points (default 12); ``iterations``: the optimiser's, both
    phases (default 30); ``std_max_rel``: the top of the std range as a fraction of the
    default's std (None: decided by :func:`front`); ``seed``: the random seed of the
    baselines; ``start``: where the front's phase 1 and ``tune`` start (default the plant's
    settings in service). The baselines run at the front's budget of full simulations."""
    if not isinstance(problem, Problem):
        raise TypeError(f"pareto takes a tuning Problem (Problem(study, ...)), got "
                        f"{type(problem).__name__}")
    for b in baselines:
        if b not in BASELINES:
            raise ValueError(f"unknown baseline {b!r}; choose {', '.join(BASELINES)}")
    t0 = time.time()
    start = problem.study.plant.settings if start is None else start
    estimate = pareto_cost(problem, n_points=n_points, iterations=iterations,
                           tune_point=tune_point, baselines=baselines)
    problem.reference()
    t_paper = time.time()
    paper_pts = evaluate_paper(problem, problem.constraints.fcr)
    t_paper = time.time() - t_paper
    fr = front(problem, n_points, iterations=iterations, std_max_rel=std_max_rel,
               paper_points=paper_pts, start=start, tune_point=tune_point)
    # the default's simulation is part of the front's budget (its normalisation)
    fr["cost"]["full_simulation_equivalents"] += 1
    fr["cost"]["exact_simulations"] += 1
    ref = problem.reference()
    res = dict(points=fr["points"], dropped=fr["dropped"], std_range_pct=fr["std_range_pct"],
               phase1=fr["phase1"], proxy_bias=fr["proxy_bias"],
               default=ref, paper=paper_pts, params=list(problem.space.names),
               bounds=problem.space.as_dict(), constraints=problem.constraints.as_dict(),
               fcr=problem.constraints.fcr, proxy=problem.proxy_info(), cost=fr["cost"],
               time_s=dict(front=fr["time_s"], paper_points=t_paper), iterations=iterations)
    key = problem.objective.key
    res["objective"] = problem.objective.as_dict()
    res["chosen"] = choose(fr["points"], ref, key)
    res["paper_comparison"] = compare_paper(fr["points"], paper_pts, key)
    budget = int(math.ceil(fr["cost"]["full_simulation_equivalents"]))
    fronts = {"gradient": fr["points"]}
    if baselines:
        res["baselines"], bfronts = _run_baselines(problem, baselines, budget, seed)
        fronts.update(bfronts)
    res["hypervolume"] = hypervolumes(problem, fronts, fr["std_range_pct"][1] / 100, key)
    for name in res.get("baselines", {}):
        res["baselines"][name]["hypervolume"] = res["hypervolume"]["values"][name]
    res["time_s"]["total"] = time.time() - t0
    res["counts_total"] = dict(problem.counts)
    # the whole run's count beside its estimate; the front's own share (the baselines'
    # budget) as front_cost
    res["front_cost"] = res["cost"]
    res["cost"] = dict(problem.counts, estimated_full_simulation_equivalents=estimate[
        "full_simulation_equivalents"])
    return res
