"""Pareto fronts: non-domination, hypervolume, the traced front, baselines, plot and CLI.

Short synthetic data and dt 0.05 s: the week-long fronts are experiments (experiments/).
"""

import json
import math

import numpy as np
import pytest

import govjax
from govjax import GovernorParams as P, Numerics
from govjax.analysis import baselines as BL
from govjax.analysis import pareto as PT
from govjax.analysis import tuning as T
from govjax.cli import main
from govjax.data import synthetic_nordic

NU = Numerics(dt=0.05)
"""The synthetic record changes every sample: read linearly (auto), as the CLI reads it."""


# ---------------------------------------------------------------- domination and hypervolume
def test_nondominated_mask():
    pts = [[1, 5], [2, 2], [3, 3], [2, 2], [5, 1], [1, 6]]
    np.testing.assert_array_equal(PT.nondominated(pts), [True, True, False, False, True, False])
    assert PT.dominates([1, 1], [1, 2]) and not PT.dominates([1, 2], [1, 2])


def test_hypervolume_2d_by_hand():
    assert PT.hypervolume_2d([[1, 3], [2, 2], [3, 1]], [4, 4]) == pytest.approx(6.0)
    # dominated and out-of-region points add nothing; order does not matter
    assert PT.hypervolume_2d([[3, 1], [2.5, 2.5], [1, 3], [2, 2], [5, 0]], [4, 4]) == \
        pytest.approx(6.0)
    assert PT.hypervolume_2d([[5, 5]], [4, 4]) == 0.0
    assert PT.hypervolume_2d([[0, 0]], [2, 3]) == pytest.approx(6.0)
    # a point on the reference point's edge adds nothing; one dominated point of two
    assert PT.hypervolume_2d([[1, 4], [4, 1]], [4, 4]) == 0.0
    assert PT.hypervolume_2d([[1, 1], [2, 2]], [3, 3]) == pytest.approx(4.0)


class _Defaults:
    """A stand-in problem whose default has distance 2 pu and std 0.1 Hz."""

    def reference(self):
        return dict(distance_pu=2.0, freq_std_hz=0.1)


def test_hypervolumes_of_named_fronts_by_hand():
    """Relative points (0.5, 1.0) and (1.0, 0.5) in the region std <= 1.2; (1.5, 2.0) is
    outside it and neither moves the reference point nor adds area: the reference point is
    (1.0 + 0.05 x (1.0 - 0.5), 1.2) = (1.025, 1.2), the area 0.525 x 0.2 + 0.025 x 0.5."""
    fronts = {"a": [dict(distance_pu=1.0, freq_std_hz=0.1), dict(distance_pu=2.0, freq_std_hz=0.05)],
              "b": [dict(distance_pu=3.0, freq_std_hz=0.2)]}
    hv = PT.hypervolumes(_Defaults(), fronts, 1.2)
    np.testing.assert_allclose(hv["reference_point_rel"], [1.025, 1.2], rtol=1e-12)
    assert hv["reference_point"]["distance_pu"] == pytest.approx(2.05)
    assert hv["reference_point"]["freq_std_hz"] == pytest.approx(0.12)
    assert hv["values"]["a"] == pytest.approx(0.525 * 0.2 + 0.025 * 0.5, rel=1e-12)
    assert hv["values"]["b"] == 0.0


def _paper_point(label, distance, std, in_space=True, feasible=True):
    return dict(label=label, short=label, distance_pu=distance, freq_std_hz=std,
                in_space=in_space, outside_why="kp = 20 is outside the bounds 0:10",
                feasible=feasible)


def test_compare_paper_with_known_points():
    """A front (1, 3), (2, 2), (3, 1) against paper points placed by hand."""
    front = [dict(distance_pu=d, freq_std_hz=s) for d, s in [(2, 2), (1, 3), (3, 1)]]
    paper = [_paper_point("dominated", 2.5, 2.5),
             _paper_point("on the line", 1.5, 2.5),
             _paper_point("below the line", 0.5, 2.5),
             _paper_point("low std", 5.0, 0.5),
             _paper_point("outside", 0.1, 5.0, in_space=False, feasible=False)]
    c = {x["label"]: x for x in PT.compare_paper(front, paper)}
    assert c["dominated"]["dominated"] and c["dominated"]["dominated_by"] == [0]
    assert "why_not_dominated" not in c["dominated"]
    # on the line between (1, 3) and (2, 2): distance 1.5 at std 2.5, a gap of 0 %
    line = c["on the line"]
    assert not line["dominated"] and line["dominated_by"] == []
    assert line["front_distance_at_its_std_pu"] == pytest.approx(1.5)
    assert line["gap_pct"] == pytest.approx(0.0, abs=1e-12) and line["matched"]
    assert line["why_not_dominated"].startswith("matched: 0.0 % more distance")
    assert "between points 1 and 2" in line["why_not_dominated"]
    below = c["below the line"]
    assert below["gap_pct"] == pytest.approx(100 * (0.5 / 1.5 - 1)) and not below["matched"]
    assert below["why_not_dominated"] == ("the front misses it: 66.7 % below the line between "
                                          "points 1 and 2")
    low = c["low std"]
    assert not low["matched"] and low["why_not_dominated"] == "its std is below every front point's"
    out = c["outside"]
    assert out["why_not_dominated"] == ("it breaks a constraint; outside the tuned space: kp = 20 "
                                        "is outside the bounds 0:10; its std is above the "
                                        "front's range")


def test_choose_takes_the_least_distance_at_the_defaults_std_or_better():
    pts = [dict(distance_pu=d, freq_std_hz=s) for d, s in [(3, 0.09), (2, 0.1), (1, 0.11)]]
    assert PT.choose(pts, dict(freq_std_hz=0.1)) is pts[1]
    assert PT.choose(pts, dict(freq_std_hz=0.05)) is None


# ---------------------------------------------------------------- the front
@pytest.fixture(scope="module")
def small():
    rec = synthetic_nordic(days=0.25, seed=7)
    pr = T.Problem(govjax.Study(rec, numerics=NU),
                   space=T.Space.make(("kp", "ki", "floating_dead_zone")),
                   proxy=T.Proxy(days=None, window_s=3 * 3600.0))
    res = PT.pareto(pr, n_points=4, iterations=10, baselines=["random"])
    return rec, pr, res


def test_front_points_are_feasible_non_dominated_and_exact(small):
    df, pr, res = small
    pts = res["points"]
    assert 2 <= len(pts) <= 5
    assert len(pts) + len(res["dropped"]) == 4 + 1  # 4 points and tune's at the default's std
    xy = np.array([[p["distance_pu"], p["freq_std_hz"]] for p in pts])
    assert PT.nondominated(xy).all()
    assert all(p["feasible"] and p["stable"] for p in pts)
    # the front trades: along rising std the distance falls
    assert np.all(np.diff(xy[:, 1]) > 0) and np.all(np.diff(xy[:, 0]) < 0)
    # the reported figures are the exact simulator's on the whole record
    p = pts[len(pts) // 2]
    r = govjax.simulate(df, P(**p["settings"]), numerics=NU)
    assert p["distance_pu"] == pytest.approx(r.distance_pu, rel=1e-9)
    assert p["freq_std_hz"] == pytest.approx(r.freq_std_hz, rel=1e-9)
    assert p["movements"] == r.movements
    from govjax.paper import formulas

    assert p["response_time_s"] == pytest.approx(formulas.response_time(
        p["settings"]["kp"], p["settings"]["ki"]))


def test_front_spans_the_range_and_reaches_below_the_defaults_std(small):
    _, _, res = small
    lo, hi = res["std_range_pct"]
    assert lo < 100 < hi
    assert min(p["freq_std_pct"] for p in res["points"]) < 100
    c = res["chosen"]
    assert c is not None and c["freq_std_hz"] <= res["default"]["freq_std_hz"]


def test_the_front_has_tunes_point_at_the_defaults_std_and_chooses_like_tune(small):
    """``chosen`` (least travel at the default's std or better) agrees with ``tune
    --max-freq-std default`` on the same problem within 1 % of travel (at the front's 30
    iterations with tune's default 40; here 10 and 13), and the front has a point within 1 %
    below the default's std."""
    df, pr, res = small
    ref = res["default"]
    t = T.tune(pr, max_freq_std="default",
               iterations=round(PT.TUNE_ITERATIONS_PER_FRONT * 10))  # the front's 10
    c = res["chosen"]
    assert abs(c["distance_pu"] / t["distance_pu"] - 1) <= 0.01
    assert c["freq_std_hz"] <= ref["freq_std_hz"] * (1 + 1e-9)
    assert any(0.99 <= p["freq_std_hz"] / ref["freq_std_hz"] <= 1 + 1e-9 for p in res["points"])
    # the proxy's bias is reported for every phase-2 point, as exact minus proxy std
    b = res["proxy_bias"]
    assert len(b["std_rel"]) == len(res["points"]) + len(res["dropped"]) - 1
    assert all(math.isfinite(x) for x in b["std_rel"] + b["wear_rel"])


def test_paper_points_are_marked_and_compared(small):
    _, _, res = small
    labels = [q["short"] for q in res["paper"]]
    assert labels[0] == "default" and len(labels) == 15
    assert any(q["short"].startswith("dz") and not q["in_space"] for q in res["paper"])
    fr = [[p["distance_pu"], p["freq_std_hz"]] for p in res["points"]]
    for q, c in zip(res["paper"], res["paper_comparison"]):
        x = [q["distance_pu"], q["freq_std_hz"]]
        # exactly the front points that dominate it are listed
        assert c["dominated_by"] == [i for i, f in enumerate(fr) if PT.dominates(f, x)]
        assert c["dominated"] == bool(c["dominated_by"])
        assert ("why_not_dominated" in c) == (not c["dominated"])
        for i in c["dominated_by"]:
            p = res["points"][i]
            assert p["distance_pu"] <= q["distance_pu"] and p["freq_std_hz"] <= q["freq_std_hz"]


def test_baseline_uses_the_fronts_budget_and_hypervolumes_are_reported(small):
    _, _, res = small
    b = res["baselines"]["random"]
    assert b["simulations"] == b["budget"] == math.ceil(
        res["front_cost"]["full_simulation_equivalents"])
    # the whole run's count (the front, the paper's settings, the baseline) beside its estimate
    c = res["cost"]
    assert c["full_simulation_equivalents"] > res["front_cost"]["full_simulation_equivalents"]
    assert 1 / 1.5 <= c["estimated_full_simulation_equivalents"] / c[
        "full_simulation_equivalents"] <= 1.5
    hv = res["hypervolume"]["values"]
    assert hv["gradient"] > 0
    assert PT.nondominated([[p["distance_pu"], p["freq_std_hz"]] for p in b["front"]]).all()
    # the reported hypervolumes are those of the fronts' relative points in the common region
    d = res["default"]
    ref_pt = res["hypervolume"]["reference_point_rel"]
    assert ref_pt[1] == pytest.approx(res["std_range_pct"][1] / 100, rel=1e-12)
    for name, pts in (("gradient", res["points"]), ("random", b["front"])):
        rel = [[p["distance_pu"] / d["distance_pu"], p["freq_std_hz"] / d["freq_std_hz"]]
               for p in pts]
        assert hv[name] == PT.hypervolume_2d(rel, ref_pt)
    assert b["hypervolume"] == hv["random"]
    # the baseline's front: its feasible non-dominated points among all it simulated
    allp = np.array([[e["distance_pu"], e["freq_std_hz"]] for e in b["all_points"]])
    for p in b["front"]:
        assert not any(PT.dominates(q, [p["distance_pu"], p["freq_std_hz"]]) for q in allp)


def test_random_baseline_respects_its_budget(small):
    _, pr, _ = small
    b = BL.random_search(pr, 7, seed=1)
    assert b["simulations"] <= 7 and len(b["exact"]) == 7


@pytest.fixture
def saved_figures(monkeypatch):
    """The matplotlib figures written while the test runs (their content stays readable after
    the writer closes them)."""
    from matplotlib.figure import Figure

    saved, savefig = [], Figure.savefig

    def recording(fig, *args, **kwargs):
        saved.append(fig)
        return savefig(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", recording)
    return saved


def check_front_figure(fig, res):
    """The figure draws the front's points joined in order of distance, numbered as the result
    lists them, every paper setting labelled, and each baseline's front as a step line."""
    ax = fig.axes[0]
    pts = res["points"]
    lines = {ln.get_label(): ln for ln in ax.lines}
    hv = res["hypervolume"]["values"]["gradient"]
    front_line = lines[f"gradient front ({len(pts)} points) (HV {hv:.3f})"]
    np.testing.assert_array_equal(front_line.get_xydata(),
                                  sorted([p["distance_pu"], p["freq_std_hz"]] for p in pts))
    texts = [t.get_text() for t in ax.texts]
    assert texts[:len(pts)] == [str(i + 1) for i in range(len(pts))]
    assert sorted(texts[len(pts):]) == sorted(q["short"] for q in res["paper"])
    for name, b in (res.get("baselines") or {}).items():
        step = lines[f"{b['method']}: front of {b['simulations']} full simulations "
                     f"(HV {b['hypervolume']:.3f})"]
        np.testing.assert_array_equal(step.get_xydata(), sorted(
            [p["distance_pu"], p["freq_std_hz"]] for p in b["front"]))


def test_plot_is_written(small, tmp_path, saved_figures):
    _, _, res = small
    out = tmp_path / "front.png"
    from govjax.report.figures import pareto_front

    pareto_front(res, str(out))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(saved_figures) == 1
    check_front_figure(saved_figures[0], res)


def test_cli_pareto_writes_json_and_plot(tmp_path, capsys, saved_figures):
    js, png = tmp_path / "f.json", tmp_path / "f.png"
    rc = main(["pareto", "--days", "0.25", "--seed", "7", "--dt", "0.05", "--params",
               "kp,ki,floating_dead_zone", "--points", "3", "--iterations", "4",
               "--proxy-days", "all", "--json", str(js), "--plot", str(png), "--no-progress"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "Pareto front" in out and "paper settings" in out
    res = json.loads(js.read_text())
    p = res["points"][0]
    assert set(p["settings"]) >= {"kp", "ki", "tf", "dead_zone", "floating_dead_zone"}
    for k in ("distance_pu", "movements", "freq_std_hz", "response_time_s"):
        assert k in p
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(saved_figures) == 1
    check_front_figure(saved_figures[0], res)


def test_cli_pareto_refuses_bad_input(capsys):
    assert main(["pareto", "--days", "0.1", "--points", "1"]) == 2
    assert "at least 2 points" in capsys.readouterr().err
    assert main(["pareto", "--days", "0.1", "--baselines", "grid"]) == 2
    assert "unknown baseline" in capsys.readouterr().err


def test_tune_under_fcr_n_finds_a_compliant_setting(small):
    """The defaults fail FCR-N (stability and performance); the tuner moves into the compliant
    region with the linear margins and the simulated tests confirm it."""
    df, pr, _ = small
    cons = T.Constraints(fcr="fcr-n")
    assert not T.check_constraints(P(), cons, simulated_fcr=False)["feasible"]
    prf = T.Problem(pr.study, space=pr.space, constraints=cons, proxy=pr.proxy_spec)
    res = T.tune(prf, max_freq_std=1.0, iterations=12)
    fc = res["constraints"]["fcr"]
    assert fc["linear_passed"] and fc["simulated_passed"] and fc["passed"]
    assert res["stable"]


def test_choose_and_compare_follow_the_wear_objective():
    """Under a damage objective the least-wear point is the least damage, not the least
    distance, and dominance is judged in (damage, std)."""
    pts = [dict(distance_pu=d, damage_sum_m3=m, freq_std_hz=s)
           for d, m, s in [(1.0, 5.0, 0.09), (2.0, 1.0, 0.09), (0.5, 9.0, 0.12)]]
    assert PT.choose(pts, dict(freq_std_hz=0.1)) is pts[0]
    assert PT.choose(pts, dict(freq_std_hz=0.1), "damage_sum_m3") is pts[1]
    q = dict(label="q", short="q", in_space=True, feasible=True, distance_pu=1.5,
             damage_sum_m3=2.0, freq_std_hz=0.095)
    assert PT.compare_paper(pts, [q])[0]["dominated_by"] == [0]
    assert PT.compare_paper(pts, [q], "damage_sum_m3")[0]["dominated_by"] == [1]
