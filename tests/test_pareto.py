"""Pareto fronts: non-domination, hypervolume, the traced front, baselines, plot and CLI.

Short synthetic data and dt 0.05 s: the week-long fronts are experiments (experiments/).
"""

import json
import math

import numpy as np
import pytest

import govjax
from govjax import GovernorParams as P, Numerics
from govjax.analysis import pareto as PT
from govjax.analysis import tune as T
from govjax.cli import main
from govjax.data import synthetic_nordic

NU = Numerics(dt=0.05)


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


# ---------------------------------------------------------------- the front
@pytest.fixture(scope="module")
def small():
    rec = synthetic_nordic(days=0.25, seed=7)
    df = rec.df
    pr = T.Problem(df, numerics=NU, space=T.Space.make(("kp", "ki", "floating_dead_zone")),
                   proxy=T.Proxy(days=None, window_s=3 * 3600.0))
    res = PT.pareto(df, n_points=4, iterations=10, problem=pr, baselines=["random"])
    return df, pr, res


def test_front_points_are_feasible_non_dominated_and_exact(small):
    df, pr, res = small
    pts = res["points"]
    assert 2 <= len(pts) <= 4
    assert len(pts) + len(res["dropped"]) == 4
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


def test_paper_points_are_marked_and_compared(small):
    _, _, res = small
    labels = [q["short"] for q in res["paper"]]
    assert labels[0] == "default" and len(labels) == 15
    assert any(q["short"].startswith("dz") and not q["in_space"] for q in res["paper"])
    for q, c in zip(res["paper"], res["paper_comparison"]):
        assert c["dominated"] or c["why_not_dominated"]
        for i in c["dominated_by"]:
            p = res["points"][i]
            assert p["distance_pu"] <= q["distance_pu"] and p["freq_std_hz"] <= q["freq_std_hz"]


def test_baseline_uses_the_fronts_budget_and_hypervolumes_are_reported(small):
    _, _, res = small
    b = res["baselines"]["random"]
    assert b["simulations"] == b["budget"] == math.ceil(res["cost"]["full_simulation_equivalents"])
    hv = res["hypervolume"]["values"]
    assert hv["gradient"] > 0 and hv["random"] >= 0
    assert PT.nondominated([[p["distance_pu"], p["freq_std_hz"]] for p in b["front"]]).all()


def test_nsga2_baseline_respects_its_budget(small):
    pytest.importorskip("pymoo")
    _, pr, _ = small
    b = PT.nsga2(pr, 14, seed=1, pop_size=6)
    assert b["simulations"] == 14 and len(b["exact"]) == 14


def test_plot_is_written(small, tmp_path):
    _, _, res = small
    out = tmp_path / "front.png"
    from govjax.report.figures import pareto_front

    pareto_front(res, str(out))
    assert out.stat().st_size > 20_000


def test_cli_pareto_writes_json_and_plot(tmp_path, capsys):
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
    assert png.stat().st_size > 20_000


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
    prf = T.Problem(df, numerics=NU, space=pr.space, constraints=cons, proxy=pr.proxy_spec)
    res = T.tune(df, max_freq_std=1.0, iterations=12, problem=prf)
    fc = res["constraints"]["fcr"]
    assert fc["linear_passed"] and fc["simulated_passed"] and fc["passed"]
    assert res["stable"]
