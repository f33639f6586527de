"""Exact mode against the paper's simulated Tables 3 and 4, on the measured week.

The shared week (Statnett, 2015-01-01..07) is not the paper's month (Finland, December 2012):
only the relative columns are compared, as docs/model.md advises, and only the rows after the
default one (100 % by construction). Default numerics: dt 0.01 s, GVO counted at 0.2 s,
threshold 1e-4 pu, input interpolated between the data's change points (the values are held
~10 s). Expected values are the paper's (govjax.paper.tables). Table 3 distance within 8 % of the
paper's value, Table 4 distance within 6 percentage points, frequency std within 3 points; the
changes from 100 % are compared where a bound on the value alone would hold without the
settings' effect (each test's docstring gives its bound and why).
"""

import numpy as np
import pytest

from dataclasses import replace

from govjax import Study, paper
from govjax.paper.reproduce import REPRODUCE_NUMERICS, reproduce_table


@pytest.fixture(scope="module")
def week(shared_week):
    st = Study(shared_week, numerics=REPRODUCE_NUMERICS)
    assert st.reading.used == "change-point"
    return st


@pytest.fixture(scope="module")
def table3(week):
    return reproduce_table(3, week)


@pytest.fixture(scope="module")
def table4(week):
    return reproduce_table(4, week)


def _pct(rows, sim_key, paper_key) -> tuple:
    """(simulated, paper's) values of one column, % of the default row, for ``rows``."""
    return ([r["sim_pct"][sim_key] for r in rows], [r["paper"][paper_key] for r in rows])


def test_table3_distance_and_frequency_std(table3):
    for row in table3["rows"][1:]:
        sim, pap = row["sim_pct"], row["paper"]
        assert sim["distance_pu"] == pytest.approx(pap["distance_pct"], rel=0.08), row["label"]
        assert abs(sim["freq_std_hz"] - pap["std_pct"]) < 3.0, row["label"]


def test_table3_std_change_as_the_paper(table3):
    """Rows 2-6 lower the frequency std, as in the paper, by between half and twice the
    paper's change from 100 %. The bound is derived from the week: the change is set by how
    much of the record's variation lies where the governor acts, which the week and the paper's
    month need not share; rows 2-5 come out at 1.07-1.28 times the paper's change, row 6 (Kp 1,
    Ki 10/12) at 1.88 (-3.1 against -1.6 points). Without the settings' effect the ratio would
    be 0, where the 3-point bound above still holds for rows 5 and 6 (paper -2.3, -1.6)."""
    sim, pap = _pct(table3["rows"][1:], "freq_std_hz", "std_pct")
    for row, s, p in zip(table3["rows"][1:], sim, pap):
        assert p < 100.0
        assert 0.5 < (s - 100.0) / (p - 100.0) < 2.0, row["label"]


def test_table3_movement_amount_grows_with_kp_as_the_paper(table3):
    """At the same Ki a larger Kp gives more movements, in the paper and here: rows 1 < 5
    (Ki 5/12), 6 < 2 < 4 (Ki 10/12). The rest of the paper's order is not asserted on this
    input: at Kp 5 the paper's amount falls as Ki grows (rows 5 > 4 > 3), but between the
    change points row 3 moves more often than row 4 (137 % against 129 %); that order holds
    with the input linear between the 1 s samples (the test below). The amounts' sizes are not
    compared either: they depend on the input's high-frequency content (row 4: 129 % against
    the paper's 180 %)."""
    rows = table3["rows"]
    sim, pap = _pct(rows, "movements", "movements_pct")
    kk = [(r["settings"]["kp"], r["settings"]["ki"]) for r in rows]
    pairs = [(i, j) for i in range(len(rows)) for j in range(len(rows))
             if kk[i][1] == kk[j][1] and kk[i][0] < kk[j][0]]
    assert sorted(pairs) == [(0, 4), (1, 3), (5, 1), (5, 3)]
    for i, j in pairs:
        assert pap[i] < pap[j]
        assert sim[i] < sim[j], (rows[i]["label"], rows[j]["label"])


def test_table3_mean_offset_change_as_the_paper(table3):
    """Rows 2-6 bring 50 - mean below the default's, as in the paper: row 3 (the largest Kp
    and Ki) the most, row 5 (Kp 5, Ki 5/12; paper 99.98 %) the least. Rows 2, 4 and 6 tie in
    the paper (99.40 %), so only the order's ends are compared; the sizes are not (the paper
    0.6-1.0 points, here 0.02-0.27): the offset is the record's own (here -6.1e-4 Hz, the
    paper's month +1.55e-4 Hz), and so is its relative change."""
    sim, pap = _pct(table3["rows"][1:], "freq_mean_offset_hz", "mean_offset_pct")
    assert max(pap) < 100.0 and max(sim) < 100.0
    assert int(np.argmin(pap)) == int(np.argmin(sim)) == 1
    assert int(np.argmax(pap)) == int(np.argmax(sim)) == 3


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
    st = Study(shared_week, numerics=replace(REPRODUCE_NUMERICS, input_interp="linear"))
    res = [st.simulate(r.settings, closed_loop=False) for r in paper.TABLE3]
    amounts = [r.movements for r in res]
    dist = [r.distance_pu for r in res]
    assert int(np.argmax(amounts)) == 4
    assert int(np.argmax(dist)) != 4
    # at Kp 5 the amount falls as Ki grows (rows 5 > 4 > 3), as in the paper
    assert paper.TABLE3[2].movements_pct < paper.TABLE3[3].movements_pct < \
        paper.TABLE3[4].movements_pct
    assert amounts[2] < amounts[3] < amounts[4]
    for r, row in zip(res, paper.TABLE3):
        assert r.distance_pu / res[0].distance_pu * 100 == pytest.approx(row.distance_pct, rel=0.08)


def test_table4_distance_and_frequency_std(table4):
    for row in table4["rows"][1:]:
        sim, pap = row["sim_pct"], row["paper"]
        assert abs(sim["distance_pu"] - pap["distance_pct"]) < 6.0, row["label"]
        assert abs(sim["freq_std_hz"] - pap["std_pct"]) < 3.0, row["label"]


def test_table4_std_change_as_the_paper(table4):
    """Every filter raises the frequency std by the paper's change from 100 % within 10 %
    (measured: 0.92-1.07 times it). Without the filter's effect the change would be 0, where
    the 3-point bound above still holds for the linear filters of 1 and 2 s (paper +1.0, +2.8)."""
    sim, pap = _pct(table4["rows"][1:], "freq_std_hz", "std_pct")
    for row, s, p in zip(table4["rows"][1:], sim, pap):
        assert p > 100.0
        assert s - 100.0 == pytest.approx(p - 100.0, rel=0.10), row["label"]


def test_table4_every_filter_shortens_the_distance(table4):
    """As in the paper; the 6-point bound above alone would hold for the linear filters
    (paper -0.7 to -3.5 points) without any filter."""
    sim, pap = _pct(table4["rows"][1:], "distance_pu", "distance_pct")
    assert max(pap) < 100.0 and max(sim) < 100.0


def test_table4_movement_amount_order_as_the_paper(table4):
    """The filters' movement amounts (rows 2-10) come in the paper's order: floating dead zone
    2x0.05 % fewest, then 2x0.02 %, dead zone +-0.05 %, floating 2x0.01 %, Tf 3, 2, 1 s, dead
    zone +-0.02 %, +-0.01 % most. Their sizes are not compared: they depend on the input between
    the samples (between the change points dead zone +-0.01 % moves 100.2 % against the
    paper's 98.3 %; README)."""
    sim, pap = _pct(table4["rows"][1:], "movements", "movements_pct")
    assert list(np.argsort(sim)) == list(np.argsort(pap))


def test_table4_dead_zones_raise_the_mean_offset_as_the_paper(table4):
    """A dead zone raises 50 - mean, the more the wider it is, as in the paper (156.9 < 211.4 <
    385.5 %). Its size is not reproduced (121-233 %; README): it depends on the record's own
    mean and asymmetry. The floating dead zones' column is not compared (paper 101.9, 98.8,
    91.1 %; here 98.2, 93.5, 102.7 %) for the same reason, nor the linear filters' (paper
    100.02-100.09 %): within 0.1 % of 100 in both, a change too small to tell from none."""
    dz = [r for r in table4["rows"] if r["label"].startswith("Dead zone")]
    sim, pap = _pct(dz, "freq_mean_offset_hz", "mean_offset_pct")
    assert len(dz) == 3
    assert 100.0 < pap[0] < pap[1] < pap[2]
    assert 100.0 < sim[0] < sim[1] < sim[2]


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
