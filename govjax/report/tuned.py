"""What the report shows of the tuner: its Pareto front (each point with its FCR verdict), the
paper's settings on the same basis, the recommended setting and its FCR checks, and the wear of
the default and the recommended settings.

Everything here is computed on a stated *basis* (:class:`Basis`): the record itself (its longest
segment, the default numerics), or, with ``quick``, a proxy of it (its first 6 h at dt 0.05 s, a
3-point front); the report prints the basis beside every figure computed on it.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

from ..analysis import fcr
from ..analysis.pareto import pareto as pareto_front
from ..analysis.dominance import read_front
from ..analysis.tuning import InfeasibleError, Problem, Proxy, tune
from ..model.governor import GovernorParams
from ..model.plant import Plant
from ..sim.study import Study

QUICK_WINDOW_S = 6 * 3600.0
"""Length [s] of the quick proxy's record (its first 6 h)."""
QUICK_DT_S = 0.05
"""Integration step [s] of the quick proxy."""
FCR_PRODUCT = "fcr-n"
"""The FCR product every front point and the recommended setting are checked against."""


class Basis(NamedTuple):
    """The study the tuner's figures are computed on, and what it is in words."""
    study: Study
    text: str                    # in words, for captions
    proxy: bool                  # True where it differs from the record reported on


def basis_of(study: Study, quick: bool) -> Basis:
    """The longest segment of ``study`` (quick: its first 6 h at dt 0.05 s), read as the
    whole record is."""
    n_seg = len(study.segments)
    st = study.longest()
    rec = st.record
    if quick and rec.duration_s > QUICK_WINDOW_S:
        st = st.slice(0, QUICK_WINDOW_S)
    if quick:
        st = st.with_numerics(dt=QUICK_DT_S)
    nu, rec = st.numerics, st.record
    start = f"from {rec.start}" if rec.start is not None else "from time 0"
    text = (f"{rec.duration_s / 3600:.1f} h {start}"
            + (" (the longest segment)" if n_seg > 1 else "")
            + f", dt {nu.dt} s, input {st.reading.used}, GVO counted at "
              f"{nu.output_step} s")
    proxy = quick or n_seg > 1
    if proxy:
        text = "a proxy of the record: " + text
    return Basis(st, text, proxy)


def _fcr_verdict(settings: dict, plant: Plant, simulate: bool) -> dict:
    """FCR-N verdict of one setting: passed, and each requirement's value, limit and margin."""
    key = (tuple(sorted((k, float(v)) for k, v in settings.items())), plant.actuator,
           plant.grid.tw, simulate)
    if key not in _VERDICTS:
        _VERDICTS[key] = _assess(settings, plant, simulate)
    return _VERDICTS[key]


_VERDICTS: dict = {}
"""Verdicts already found in this process (the paper's settings recur in every report)."""


def _assess(settings: dict, plant: Plant, simulate: bool) -> dict:
    p = GovernorParams(**{k: float(v) for k, v in settings.items()})
    rep = fcr.assess(p, FCR_PRODUCT, plant=plant, simulate=simulate)
    reqs = [r.as_dict() for r in rep.requirements]
    basis = "simulated" if simulate else "linear"
    return dict(product=FCR_PRODUCT, basis=basis,
                passed=all(r["passed"] for r in reqs if r["basis"] == basis),
                requirements=reqs)


def load_front(path: str) -> Optional[dict]:
    """A front from a JSON file (``analysis.dominance.read_front``); None when it holds no
    point."""
    got = read_front(path)
    return got if got["points"] else None


def problem_of(basis: Basis, quick: bool, progress: bool = False) -> Problem:
    """The tuning problem of ``basis`` that the front and the recommendation share (its exact
    runs are cached, so a setting both simulate is simulated once)."""
    proxy = Proxy(days=None, window_s=QUICK_WINDOW_S) if quick else Proxy()
    return Problem(basis.study, proxy=proxy, progress=progress)


def front_of(basis: Basis, quick: bool, problem: Problem, recommended: Optional[dict] = None
             ) -> dict:
    """The Pareto front of ``basis`` on ``problem`` (the result of
    ``govjax.analysis.pareto.pareto``); ``recommended``: :func:`recommend`'s result, used as
    the front's point at the default's std instead of running the tuner a second time."""
    n_points, iterations = (3, 6) if quick else (12, 30)
    tp = recommended if recommended and "settings" in recommended else True
    return pareto_front(problem, n_points=n_points, iterations=iterations, tune_point=tp)


def add_fcr_verdicts(front: dict, plant: Plant) -> None:
    """Each front point and paper setting with settings gets ``fcr`` (the linear FCR-N
    verdict: the analytic F(jw), a fraction of a second per setting)."""
    for p in list(front.get("points", [])) + list(front.get("paper", [])):
        if p.get("settings") and "fcr" not in p:
            p["fcr"] = _fcr_verdict(p["settings"], plant, simulate=False)


def recommend(basis: Basis, problem: Problem, quick: bool) -> dict:
    """The tuner's recommended setting: least GV travel at the default's frequency std or better
    (``govjax tune --max-freq-std default``) on ``basis``, with its simulated FCR-N checks.
    A dict with ``settings`` and the tuner's figures, or with ``error`` where it found none."""
    kw = dict(iterations=8, multistart=False) if quick else {}
    try:
        res = tune(problem, max_freq_std="default", **kw)
    except InfeasibleError as e:
        return dict(error=str(e))
    res["fcr"] = _fcr_verdict(res["settings"], basis.study.plant, simulate=True)
    return res


def wear_of(basis: Basis, settings: dict) -> dict:
    """The rainflow wear block of one setting on ``basis`` (``Study.simulate(..., wear=True)``:
    ``gvo`` and ``power`` with cycles, damage sums, range histogram)."""
    p = GovernorParams(**{k: float(v) for k, v in settings.items()})
    return dict(basis.study.simulate(p, wear=True).wear)
