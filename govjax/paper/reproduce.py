"""Tables 3 and 4 of the paper, recomputed side by side with the printed values.

Each row: the formula columns (eq. (16) with (6) and (10)-(15); (17) for Table 3), the four
simulated figures in exact mode (movement distance and amount of the governor driven by the
measured frequency; 50 - mean and standard deviation of the closed-loop Nordic frequency), the
same as % of the default row, and the paper's printed values.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from ..model.governor import GovernorParams
from ..defaults import PAPER_THRESHOLD_PU
from ..model.numerics import Numerics
from ..sim.batch import NUMERIC_FIELDS
from ..sim.study import Study, UnstableSettings
from . import formulas
from . import tables as paper

SIM_KEYS = ("distance_pu", "movements", "freq_mean_offset_hz", "freq_std_hz")
# Numerics with which the paper's amounts were matched best (docs/model.md): output at 0.2 s,
# threshold 1e-4 pu.
REPRODUCE_NUMERICS = Numerics(threshold=PAPER_THRESHOLD_PU)


def settings_dict(p: GovernorParams) -> dict:
    """The settings as a dict of floats (the ``settings`` of every JSON result). ``p``: a
    ``GovernorParams``; the keys are its fields, in order."""
    return {k: float(v) for k, v in p._asdict().items()}


def _formula_columns(table: int, p: GovernorParams) -> dict:
    if table == 3:
        d = formulas.distance(p.kp, p.ki, p.bp, amplitude=formulas.AMPLITUDE_TABLE3)
        d0 = formulas.distance(amplitude=formulas.AMPLITUDE_TABLE3)
        tr, tr0 = formulas.response_time(p.kp, p.ki, p.bp), formulas.response_time()
        # the paper's percentages come from distances rounded to 0.01 stroke (docs/model.md)
        return dict(formula_distance_pu=float(d),
                    formula_pct=round(d, 2) / round(d0, 2) * 100.0,
                    formula_df_pct=None, response_time_s=float(tr),
                    response_time_pct=float(tr / tr0 * 100.0))
    g1, g2 = formulas.filter_gains(p.dead_zone, p.floating_dead_zone, p.tf,
                                   amplitude=formulas.AMPLITUDE_TABLE4)
    has_df = p.tf == 0.0  # (13)/(15) are describing functions of the non-linear filters
    d = formulas.distance(p.kp, p.ki, p.bp, gf=g1, amplitude=formulas.AMPLITUDE_TABLE4)
    return dict(formula_distance_pu=float(d), formula_pct=g1 * 100.0,
                formula_df_pct=g2 * 100.0 if has_df else None,
                response_time_s=float(formulas.response_time(p.kp, p.ki, p.bp)),
                response_time_pct=None)


def reproduce_table(table: int, study: Study, *, progress: bool = False,
                    unstable: Sequence[str] = ()) -> dict:
    """Simulate every row of Table ``table`` (3 or 4) on ``study`` and compare to the paper.

    The rows are one batch (``Study.simulate_batch``: one compiled program, every device),
    on the study's record, reading, plant (its actuator, turbine, grid and in-service settings,
    the grid inverse's reference governor) and numerics; a record split by long gaps is
    simulated segment by segment and summed. ``unstable``: labels of rows whose closed loop is
    unstable on the plant (marked ``"stable": false``; see ``unstable_rows``).
    ``progress``: show a progress bar over the batch's chunks."""
    if table not in paper.TABLES:
        raise ValueError(f"table must be 3 or 4, got {table!r}")
    rows_in = paper.TABLES[table]
    if not isinstance(study, Study):
        raise TypeError(f"reproduce_table takes a govjax Study, got {type(study).__name__}")
    batch = study.simulate_batch([r.settings for r in rows_in], progress=progress)
    sims = []
    for i in range(len(rows_in)):
        one = batch._replace(**{k: float(np.asarray(getattr(batch, k))[i])
                                for k in NUMERIC_FIELDS}, segments=(), skipped=())
        d = one.as_dict()
        if study.segmented:
            d["segments"] = dict(simulated=len(study.simulated),
                                 skipped=len(study.segments) - len(study.simulated))
        sims.append(d)
    base = sims[0]
    rows = []
    for r, sim in zip(rows_in, sims):
        row = dict(label=r.label, settings=settings_dict(r.settings))
        row.update(_formula_columns(table, r.settings))
        row["sim"] = {k: sim[k] for k in SIM_KEYS}
        row["sim_extra"] = {k: sim[k] for k in sim if k not in SIM_KEYS and k != "segments"}
        if "segments" in sim:
            row["segments"] = sim["segments"]
        row["sim_pct"] = {k: _pct(sim[k], base[k]) for k in SIM_KEYS}
        row["paper"] = dict(formula_pct=r.formula_pct, formula_df_pct=r.formula_df_pct,
                            response_time_pct=r.response_time_pct,
                            distance_pct=r.distance_pct, movements_pct=r.movements_pct,
                            mean_offset_pct=r.mean_offset_pct, std_pct=r.std_pct)
        row["stable"] = r.label not in set(unstable)
        rows.append(row)
    return dict(table=table, rows=rows, numerics=study.numerics_info(),
                paper_default_abs=paper.DEFAULT_ABS, findings=findings(table, rows))


TABLE_FIX = ("the paper's settings are fixed, so check the plant's constants (the plant file, "
             "the actuator's and the grid's): on the paper's plant every row is stable")


def unstable_rows(table: int, study: Study) -> list:
    """The rows of Table ``table`` whose linearised closed loop is unstable on the study's
    plant at its step: each a dict with ``row``, ``slowest_mode`` and ``message``."""
    out = []
    for row in paper.TABLES[table]:
        try:
            study.require_stable(row.settings, f"the settings of Table {table}'s row "
                                               f"{row.label!r}")
        except UnstableSettings as e:
            out.append(dict(row=row.label, slowest_mode=e.stability["slowest_mode"],
                            message=f"{e}; {TABLE_FIX}"))
    return out


def _pct(v, base) -> Optional[float]:
    if base == 0 or not math.isfinite(base) or not math.isfinite(v):
        return None
    return float(v / base * 100.0)


def findings(table: int, rows: list) -> dict:
    """The paper's qualitative findings, checked on the simulated rows (True = holds).

    ``table``: 3 (distance against Kp and Ki; row 5's movements) or 4 (floating dead zone
    against dead zone; the linear filter); ``rows``: the rows of ``reproduce_table`` (their
    ``label``, ``settings``, ``sim_pct`` and ``paper`` entries)."""
    nan = float("nan")   # a row without a percentage (a diverged or zero default) holds nothing
    pct = [{k: nan if v is None else v for k, v in r["sim_pct"].items()} for r in rows]
    if table == 3:
        d = [p["distance_pu"] for p in pct]
        m = [p["movements"] for p in pct]
        kk = [(r["settings"]["kp"], r["settings"]["ki"]) for r in rows]
        paper_d = [r["paper"]["distance_pct"] for r in rows]
        # The paper: "larger values of Kp and Ki lead to longer movement distance". Its own
        # rows 2 and 6 (Ki 0.833, Kp 2 vs 1) go the other way by 0.6 %, so the check is the
        # part that the paper's table bears out: a larger Ki at the same Kp, or Kp and Ki
        # larger together, gives a longer distance.
        pairs = [(i, j) for i in range(len(kk)) for j in range(len(kk))
                 if (kk[i][0] == kk[j][0] and kk[i][1] < kk[j][1])
                 or (kk[i][0] < kk[j][0] and kk[i][1] < kk[j][1])]
        return {
            "larger_kp_ki_longer_distance": all(d[i] < d[j] for i, j in pairs),
            "distance_order_as_paper": list(np.argsort(d)) == list(np.argsort(paper_d)),
            "row5_most_movements": int(np.argmax(m)) == 4,
            "row5_not_longest_distance": int(np.argmax(d)) != 4,
        }
    lab = [r["label"] for r in rows]
    dz = [i for i, s in enumerate(lab) if s.startswith("Dead zone")]
    fdz = [i for i, s in enumerate(lab) if s.startswith("Floating")]
    lin = [i for i, s in enumerate(lab) if s.startswith("Linear")]
    change = [abs(p["distance_pu"] - 100.0) for p in pct]
    return {
        "fdz_fewer_movements_than_dz": all(pct[f]["movements"] < pct[z]["movements"]
                                           for z, f in zip(dz, fdz)),
        "fdz_better_freq_std_than_dz": all(pct[f]["freq_std_hz"] < pct[z]["freq_std_hz"]
                                           for z, f in zip(dz, fdz)),
        "linear_filter_changes_distance_least": max(change[i] for i in lin)
        < min(change[i] for i in dz + fdz),
    }
