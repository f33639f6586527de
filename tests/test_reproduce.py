"""Exact mode against the paper's simulated Tables 3 and 4, on the measured week.

The shared week (Statnett, 2015-01-01..07) is not the paper's month (Finland, December 2012):
only the relative columns are compared, as docs/model.md advises. Default numerics: dt 0.01 s,
GVO counted at 0.2 s, threshold 1e-4 pu, input interpolated between the data's change points
(the values are held ~10 s). Tolerances are the issue's: Table 3 distance within 8 % of the
paper's value, Table 4 distance within 6 percentage points, frequency std within 3 points.
"""

import numpy as np
import pytest

from govjax import paper
from govjax.data import input_for_scan
from govjax.paper.reproduce import REPRODUCE_NUMERICS, reproduce_table
from govjax.sim.scan import simulate


@pytest.fixture(scope="module")
def week_input(shared_week):
    df, scan_interp, used = input_for_scan(shared_week, "auto")
    assert used.startswith("change-point")
    return df, REPRODUCE_NUMERICS.__class__(**{**REPRODUCE_NUMERICS.__dict__,
                                                "input_interp": scan_interp})


@pytest.fixture(scope="module")
def table3(week_input):
    df, nu = week_input
    return reproduce_table(3, df, numerics=nu)


@pytest.fixture(scope="module")
def table4(week_input):
    df, nu = week_input
    return reproduce_table(4, df, numerics=nu)


def test_table3_distance_and_frequency_std(table3):
    for row in table3["rows"]:
        sim, pap = row["sim_pct"], row["paper"]
        assert sim["distance_pu"] == pytest.approx(pap["distance_pct"], rel=0.08), row["label"]
        assert abs(sim["freq_std_hz"] - pap["std_pct"]) < 3.0, row["label"]


def test_table3_findings(table3):
    f = table3["findings"]
    assert f["larger_kp_ki_longer_distance"]
    assert f["distance_order_as_paper"]
    assert f["row5_not_longest_distance"]


def test_table3_row5_has_the_most_movements_with_second_to_second_input(shared_week):
    """Row 5 (Kp 5, Ki 5/12) has the most movements although not the longest distance, when
    the input keeps second-to-second variation, as the paper's 1 s data did (linear between
    the 1 s samples). Interpolating between the change points removes everything faster than
    ~10 s, and then row 3 (Kp 5, Ki 25/12) moves slightly more often (137 % against 134 %):
    the amount depends on the input's high-frequency content (see experiments/results)."""
    df, scan_interp, _ = input_for_scan(shared_week, "linear")
    nu = REPRODUCE_NUMERICS
    res = [simulate(df, r.settings, numerics=nu, closed_loop=False) for r in paper.TABLE3]
    amounts = [r.movements for r in res]
    dist = [r.distance_pu for r in res]
    assert int(np.argmax(amounts)) == 4
    assert int(np.argmax(dist)) != 4
    for r, row in zip(res, paper.TABLE3):
        assert r.distance_pu / res[0].distance_pu * 100 == pytest.approx(row.distance_pct, rel=0.08)


def test_table4_distance_and_frequency_std(table4):
    for row in table4["rows"]:
        sim, pap = row["sim_pct"], row["paper"]
        assert abs(sim["distance_pu"] - pap["distance_pct"]) < 6.0, row["label"]
        assert abs(sim["freq_std_hz"] - pap["std_pct"]) < 3.0, row["label"]


def test_table4_findings(table4):
    f = table4["findings"]
    assert f["fdz_fewer_movements_than_dz"]
    assert f["fdz_better_freq_std_than_dz"]
    assert f["linear_filter_changes_distance_least"]


def test_formula_columns_are_carried_into_the_rows(table3, table4):
    assert round(table3["rows"][0]["formula_distance_pu"], 1) == 243.7
    assert round(table4["rows"][0]["formula_distance_pu"], 1) == 696.3
    for row in table3["rows"]:
        assert round(row["formula_pct"], 2) == row["paper"]["formula_pct"]
