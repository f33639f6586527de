"""The report's sections on the tuner and wear, as Markdown lines: the header (command line,
version, data, numerics, plant), the recommended setting with its FCR checks, the Pareto front's
points, the wear of the default and the recommended settings.

Interactive charts stand as ``@@html:name@@`` lines: the HTML page puts the chart there, the
Markdown page its static picture (``@@name@@``).
"""

from __future__ import annotations

from .text import cell, period_text, settings_text


def header(s: dict, *, command: str, version: str, numerics, used: str, plant, quick: bool,
           full: dict | None) -> list:
    """Rows of the header table: how the report was made and from what."""
    period = period_text(s.get("start"), s["span_s"])
    rows = [("command", f"`{command}`" if command else "-"),
            ("govjax", version),
            ("data file", s["source"]),
            ("period reported on", period + (" (quick: the first day of the record)"
                                             if quick and full and full["span_s"] > s["span_s"]
                                             else "")),
            ("numerics", f"integration step dt {numerics.dt} s; input between samples: {used}; "
                         f"GV opening counted at {numerics.output_step} s (threshold "
                         f"{numerics.threshold} pu)"),
            ("plant", _plant_text(plant))]
    return ["| | |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows] + [""]


def _plant_text(plant) -> str:
    a, g = plant.actuator, plant.grid
    name = plant.unit.name or "unnamed unit"
    return (f"{name} ({plant.source}): settings in service {settings_text(plant.settings)}; "
            f"servo T_y {a.ty:g} s, backlash B_y {a.by:g} pu, delay T_d {a.td:g} s; turbine "
            f"T_w {g.tw:g} s, K {g.k:g} pu; grid M {g.m:g} s, D {g.d:g} pu")


def _change(rec: dict, key: str) -> str:
    return cell(rec.get("change_pct", {}).get(key), "+.1f", " %")


def recommended(rec: dict | None, basis_text: str, wear: dict | None) -> list:
    """The recommended setting, its change against the default and its FCR checks."""
    L = ["## 2. Recommended setting", ""]
    if not rec:
        return L + ["*Not computed (a front from a file was given, or the tuner was not run).*",
                    ""]
    if "error" in rec:
        return L + [f"*The tuner found no setting: {rec['error']}*", ""]
    d = rec["default"]
    L += [f"The tuner's setting with the least guide-vane travel at the default's frequency "
          f"standard deviation or better, computed on {basis_text}:", "",
          f"**{settings_text(rec['settings'], digits=4)}**", "",
          "| figure | default | recommended | change |", "|---|---|---|---|",
          f"| GV movement distance (travel) [strokes] | {d['distance_pu']:.3f} | "
          f"{rec['distance_pu']:.3f} | {_change(rec, 'distance')} |",
          f"| GV movement amount [movements] | {d['movements']:.0f} | {rec['movements']:.0f} | "
          f"{_change(rec, 'movements')} |",
          f"| frequency standard deviation [mHz] | {d['freq_std_hz'] * 1000:.3f} | "
          f"{rec['freq_std_hz'] * 1000:.3f} | {_change(rec, 'freq_std')} |"]
    m0, m1 = d.get("freq_minutes_outside_band"), rec.get("freq_minutes_outside_band")
    if m0 is not None and m1 is not None:
        L.append(f"| closed-loop frequency outside 50 Hz +- 100 mHz [min] | {m0:.1f} | {m1:.1f} "
                 f"| {cell(100 * (m1 / m0 - 1) if m0 else None, '+.1f', ' %')} |")
    L += _damage_rows(wear) + [""]
    L += ["- **default**: the settings in service (Table 1 unless a plant file says otherwise); "
          "**recommended**: the tuner's; **change**: recommended against default, in % of the "
          "default."]
    if wear is None:
        L += ["- Damage sums: not available from this installation's simulator."]
    L += ["", _fcr_table(rec["fcr"]), ""]
    return L


def _damage_rows(wear: dict | None) -> list:
    if not wear or "default" not in wear or "recommended" not in wear:
        return []
    out = []
    for m, v0 in wear["default"]["gvo"]["damage_sum"].items():
        v1 = wear["recommended"]["gvo"]["damage_sum"][m]
        out.append(f"| GV damage sum, m = {m} (sum n r^m, r in pu of stroke) | {v0:.4g} | "
                   f"{v1:.4g} | {cell(100 * (v1 / v0 - 1) if v0 else None, '+.1f', ' %')} |")
    return out


def _fcr_table(f: dict) -> str:
    """The FCR checks as a Markdown table with a legend."""
    rows = ["| requirement | basis | value | limit | margin | verdict |", "|---|---|---|---|---|---|"]
    for r in f["requirements"]:
        lim = (f"{r['limit'][0]:.3g} to {r['limit'][1]:.3g}" if isinstance(r["limit"], (list, tuple))
               else f"{r['relation']} {r['limit']:.3g}")
        name = r["name"].replace("|", "\\|")
        rows.append(f"| {r['id']} {name} | {r['basis']} | {r['value']:.4g} {r['unit']} | "
                    f"{lim} | {r['margin']:+.3g} | {'pass' if r['passed'] else 'FAIL'} |")
    return "\n".join([f"**{f['product'].upper()} checks of the recommended setting: "
                      f"{'passed' if f['passed'] else 'not passed'}** (simulated prequalification"
                      " tests and the linear frequency response; the requirements of the Nordic "
                      "FCR technical requirements).", ""] + rows + [
        "", "- **basis**: simulated (time-domain tests of the unit model) or linear (the "
            "analytic frequency response); **margin**: distance to the limit, >= 0 passes."])


def front_points(front: dict) -> list:
    """The front's points as a table: settings and figures, absolute and in % of the default."""
    L = ["| # | settings | distance [strokes] | % of default | movements | std [mHz] | "
         "% of default | FCR-N |", "|---|---|---|---|---|---|---|---|"]
    for i, p in enumerate(sorted(front["points"], key=lambda p: p["distance_pu"])):
        f = p.get("fcr")
        L.append(f"| {p.get('label') or i + 1} | "
                 f"{settings_text(p['settings'], digits=4) if p.get('settings') else '-'} | "
                 f"{p['distance_pu']:.3f} | {cell(p.get('distance_pct'), '.1f')} | "
                 f"{cell(p.get('movements'), '.0f')} | {p['freq_std_hz'] * 1000:.3f} | "
                 f"{cell(p.get('freq_std_pct'), '.2f')} | "
                 f"{'-' if not f else ('pass' if f['passed'] else 'fail')} |")
    return L + ["", "- **#**: the point's label on the chart; **settings**: what the tuner chose; "
                "**distance**, **movements**: the GV's travel and number of movements with the "
                "measured frequency; **std**: standard deviation of the closed-loop frequency; "
                "**%**: of the default settings on the same basis; **FCR-N**: the linear checks "
                "(the analytic frequency response) of the FCR-N requirements.", ""]


def wear_section(wear: dict | None, basis_text: str, picture: str) -> list:
    """Rainflow cycles and damage sums of the default and the recommended settings."""
    L = ["## 4. Wear: rainflow cycles of the guide vanes and the power", ""]
    if not wear:
        return L + ["*Not available: this installation's simulator does not count rainflow "
                    "cycles.*", ""]
    first = next(iter(wear.values()))
    ms = list(first["gvo"]["damage_sum"])
    L += [f"Rainflow cycles (ASTM E1049-85) of the GV opening and of the unit's power, computed "
          f"on {basis_text}" + ("" if "recommended" in wear else
                                " (the default settings only: no setting was recommended)")
          + ".", "",
          "| setting | signal | cycles | " + " | ".join(f"damage sum m = {m}" for m in ms)
          + " |", "|---|---|---|" + "---|" * len(ms)]
    for name, w in wear.items():
        for sig, short in (("gvo", "GV opening"), ("power", "power")):
            if sig in w:
                L.append(f"| {name} | {short} | {w[sig]['cycles']:.1f} | "
                         + " | ".join(f"{w[sig]['damage_sum'][m]:.4g}" for m in ms) + " |")
    L += [""] + [f"- **{short}**: {first[sig]['signal']}; reversals below "
                 f"{first[sig]['threshold_pu']:g} pu ignored." for sig, short in
                 (("gvo", "GV opening"), ("power", "power")) if sig in first]
    L += ["- **cycles**: full cycles (a half cycle counts 0.5); **damage sum m**: the sum "
          "over cycles of n r^m, r the cycle's range in pu (with m = 1 it is half the distance "
          "travelled; a larger m weighs large cycles more, as fatigue of the linkages does).", ""]
    return L + [picture, ""]
