"""Tables 3 and 4 as Markdown: this run's simulated columns next to the paper's printed ones.

Works on the dict of :func:`govjax.paper.reproduce.reproduce_table` (with ``data`` and
``numerics`` as the commands add them); percentages are of each table's default row, as
docs/model.md advises (the paper's month is not the record simulated).
"""

from __future__ import annotations

from typing import Optional

from .text import cell, settings_text

_HEAD = {3: ["No.", "Kp", "Ki"], 4: ["Filter", "setting"]}
_FORMULA_HEAD = {3: ["D_y-2 (16)", "paper"], 4: ["(10)-(12)", "paper", "(13)/(15)", "paper"]}
_TR_HEAD = ["T_r (17)", "paper"]
_SIM_HEAD = ["distance", "paper", "amount", "paper", "50-mean", "paper", "std", "paper"]
_ABS_HEAD = ["distance [strokes]", "movements", "50-mean [mHz]", "std [mHz]"]
_SIM = (("distance_pu", "distance_pct"), ("movements", "movements_pct"),
        ("freq_mean_offset_hz", "mean_offset_pct"), ("freq_std_hz", "std_pct"))

LEGEND = {
    3: [("No., Kp, Ki", "the row of the paper's Table 3: proportional gain K_p, integral gain "
         "K_i [1/s]")],
    4: [("Filter, setting", "the row of the paper's Table 4: the filter and its width in % of "
         "stroke (dead zone +-w, floating dead zone 2 x w) or its time constant T_f")],
    "formula3": [("D_y-2 (16)", "GV distance by the paper's formula (16), % of the default "
                  "row; 'paper' beside it: the paper's printed value")],
    "formula4": [("(10)-(12), (13)/(15)", "the filter's gain on the GV distance by the paper's "
                  "formulas, % of the unfiltered row; 'paper': printed")],
    "tr": [("T_r (17)", "response time by the paper's formula (17), % of the default row "
            "(depends on the settings only)")],
    "sim": [("distance, amount, 50-mean, std", "simulated on this record, % of this record's "
             "default row: GV movement distance, number of GV movements, 50 Hz minus the mean "
             "closed-loop frequency, its standard deviation; 'paper' beside each: the paper's "
             "printed % (its month of Finnish data, December 2012)"),
            ("[strokes], movements, [mHz]", "the same simulated figures in absolute units")],
}


def _row_cells(table: int, i: int, r: dict, formulas: bool) -> list:
    s, sp, pp, sim = r["settings"], r["sim_pct"], r["paper"], r["sim"]
    if table == 3:
        cells = [str(i + 1), f"{s['kp']:.1f}", f"{s['ki']:.3f}"]
        if formulas:
            cells += [cell(r["formula_pct"], ".2f", " %"), cell(pp["formula_pct"], ".2f", " %")]
        cells += [cell(r["response_time_pct"], ".2f", " %"),
                  cell(pp["response_time_pct"], ".2f", " %")]
    else:
        cells = [r["label"], settings_text(s, table4=True)]
        if formulas:
            cells += [cell(r["formula_pct"], ".2f", " %"), cell(pp["formula_pct"], ".2f", " %"),
                      cell(r["formula_df_pct"], ".2f", " %"),
                      cell(pp["formula_df_pct"], ".2f", " %")]
    for k, pk in _SIM:
        cells += [cell(sp[k], ".1f", " %"), cell(pp[pk], ".1f", " %")]
    mhz = [None if sim.get(k) is None else sim[k] * 1000 for k in
           ("freq_mean_offset_hz", "freq_std_hz")]
    cells += [cell(sim["distance_pu"], ".2f"), cell(sim["movements"], ".0f"),
              cell(mhz[0], ".4f"), cell(mhz[1], ".3f")]
    return cells


def legend(table: int, formulas: bool) -> list:
    """(column, meaning) of every column of the table as :func:`markdown` writes it."""
    return (LEGEND[table] + (LEGEND[f"formula{table}"] if formulas else [])
            + (LEGEND["tr"] if table == 3 else []) + LEGEND["sim"])


def markdown(res: dict, title: Optional[str] = None, formulas: bool = True) -> str:
    """The table as Markdown: simulated (this run) next to the paper, relative to the default
    row, with the absolute simulated figures beside, a legend of every column, the numerics,
    the data and the findings. ``formulas=False`` leaves out the columns of the paper's
    formulas (16), (10)-(15), which hold for the paper's data set (its amplitudes)."""
    t = res["table"]
    head = (_HEAD[t] + (_FORMULA_HEAD[t] if formulas else []) + (_TR_HEAD if t == 3 else [])
            + _SIM_HEAD + _ABS_HEAD)
    lines = [f"### {title or f'Table {t}'}", "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_row_cells(t, i, r, formulas)) + " |"
              for i, r in enumerate(res["rows"])]
    lines += [""] + [f"- **{a}**: {b}." for a, b in legend(t, formulas)] + [""]
    b = res["rows"][0]
    lines += [(f"Formula (16) on the paper's data: {b['formula_distance_pu']:.1f} strokes for "
               "the default row. " if formulas else "")
              + "Paper, one month, default row: 245.8 strokes, 73710 movements, 50 - mean "
              "0.1552 mHz, std 42.9 mHz."]
    n = res["numerics"]
    data = res.get("data", {})
    lines.append(
        f"Numerics: dt {n['dt_s']} s, input {data.get('input_interp_used') or n['input_interp']}, "
        f"GVO counted at {n['output_step_s']} s, threshold {n['threshold_pu']} pu; frequency "
        "statistics at the input samples.")
    if data.get("source"):
        lines.append(f"Data: {data['source']}.")
    f = res.get("findings", {})
    if f:
        lines.append("Paper's findings on this run: " + ", ".join(
            f"{k.replace('_', ' ')}: {'yes' if v else 'NO'}" for k, v in f.items()) + ".")
    return "\n".join(lines) + "\n"
