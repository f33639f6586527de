"""Tables 3 and 4 as Markdown: this run's simulated columns next to the paper's printed ones.

Works on the dict of :func:`govjax.paper.reproduce.reproduce_table` (with ``data`` and
``numerics`` as the commands add them); percentages are of each table's default row, as
docs/model.md advises (the paper's month is not the record simulated).
"""

from __future__ import annotations

from typing import Optional

from .text import cell, settings_text

_HEAD = {3: ["No.", "Kp", "Ki", "D_y-2 (16)", "paper", "T_r (17)", "paper"],
         4: ["Filter", "setting", "(10)-(12)", "paper", "(13)/(15)", "paper"]}
_SIM_HEAD = ["distance", "paper", "amount", "paper", "50-mean", "paper", "std", "paper"]


def _row_cells(table: int, i: int, r: dict) -> list:
    s, sp, pp = r["settings"], r["sim_pct"], r["paper"]
    if table == 3:
        cells = [str(i + 1), f"{s['kp']:.1f}", f"{s['ki']:.3f}",
                 cell(r["formula_pct"], ".2f", " %"), cell(pp["formula_pct"], ".2f", " %"),
                 cell(r["response_time_pct"], ".2f", " %"),
                 cell(pp["response_time_pct"], ".2f", " %")]
    else:
        cells = [r["label"], settings_text(s, table4=True), cell(r["formula_pct"], ".2f", " %"),
                 cell(pp["formula_pct"], ".2f", " %"), cell(r["formula_df_pct"], ".2f", " %"),
                 cell(pp["formula_df_pct"], ".2f", " %")]
    for k, pk in (("distance_pu", "distance_pct"), ("movements", "movements_pct"),
                  ("freq_mean_offset_hz", "mean_offset_pct"), ("freq_std_hz", "std_pct")):
        cells += [cell(sp[k], ".1f", " %"), cell(pp[pk], ".1f", " %")]
    return cells


def markdown(res: dict, title: Optional[str] = None) -> str:
    """The table as Markdown: simulated (this run) next to the paper, relative to the default
    row, then the default row's absolute values, the numerics, the data and the findings."""
    t = res["table"]
    head = _HEAD[t] + _SIM_HEAD
    lines = [f"### {title or f'Table {t}'}", "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_row_cells(t, i, r)) + " |" for i, r in enumerate(res["rows"])]
    b = res["rows"][0]
    lines += ["", f"Default row, absolute: formula {b['formula_distance_pu']:.1f} strokes; simulated "
              f"{b['sim']['distance_pu']:.2f} strokes, {b['sim']['movements']:.0f} movements, "
              f"50 - mean {b['sim']['freq_mean_offset_hz']:.3e} Hz, std {b['sim']['freq_std_hz']:.4f} Hz "
              f"(paper, one month: 245.8 strokes, 73710, 1.552e-04 Hz, 0.0429 Hz)."]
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
