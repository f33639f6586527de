"""Text formatting of settings and results (one settings formatter for every command)."""

from __future__ import annotations

import math
from typing import Optional

from ..model.governor import DEFAULT_SETTINGS


_FILTERS = (("tf", "Tf", "s"), ("dead_zone", "dead zone", "pu"),
            ("floating_dead_zone", "floating dead zone", "pu"))


def settings_text(s, *, digits: Optional[int] = None, table4: bool = False) -> str:
    """Governor settings in words, from a :class:`~govjax.model.governor.GovernorParams` or
    its dict (``settings`` in the JSON), for every command's text and figure titles.

    ``digits=None`` (titles): "Kp 5, Ki 0.417, bp 0.04" (K_p and b_p as ``:g``, K_i to the
    three decimals Table 3 prints) and the filters present (T_f [s], dead zone [pu],
    floating dead zone [pu]). ``digits=n`` (tune and pareto text): K_p and K_i [1/s] to n
    significant digits, the filters to n - 1, b_p only where it is not Table 1's.
    ``table4=True``: only the filter, as Table 4's "setting" column prints it in % of stroke
    ("+-0.01 %", "2x0.01 %", "Tf 1.0 s", "-" for none); docs/model.md."""
    get = s.get if isinstance(s, dict) else (lambda k: getattr(s, k))

    def v(k):
        x = get(k)
        return None if x is None else float(x)

    if table4:
        if v("dead_zone"):
            return f"+-{v('dead_zone') * 100:.2f} %"
        if v("floating_dead_zone"):
            return f"2x{v('floating_dead_zone') * 50:.2f} %"
        return f"Tf {v('tf'):.1f} s" if v("tf") else "-"
    if digits is None:
        parts = [f"Kp {v('kp'):g}", f"Ki {v('ki'):.3f}", f"bp {v('bp'):g}"]
        spec = "g"
    else:
        parts = [f"Kp {v('kp'):.{digits}g}", f"Ki {v('ki'):.{digits}g} 1/s"]
        spec = f".{digits - 1}g"
    parts += [f"{name} {v(k):{spec}} {unit}" for k, name, unit in _FILTERS if v(k)]
    bp = v("bp")
    if digits is not None and bp is not None and abs(bp - DEFAULT_SETTINGS.bp) > 1e-12:
        parts.append(f"bp {bp:.{digits}g}")
    return ", ".join(parts)


def cell(v, spec: str, suffix: str = "") -> str:
    """``v`` formatted by ``spec`` with ``suffix``, or "-" where there is no (finite) value."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, spec) + suffix


def format_front(res: dict) -> str:
    """The text of ``govjax pareto``: the front, the dropped points, the chosen one, the
    paper's settings against the front, its cost and hypervolumes."""
    d = res["default"]
    key = res.get("objective", {}).get("figure", "distance_pu")
    wear = key != "distance_pu"

    def wear_col(p):
        return f" {p[key]:>11.4g} {100 * p[key] / d[key]:>6.1f}" if wear else ""

    lines = [f"Pareto front ({len(res['points'])} points; std range "
             f"{res['std_range_pct'][0]:.1f}-{res['std_range_pct'][1]:.1f} % of the default's "
             f"{d['freq_std_hz']:.5f} Hz; default distance {d['distance_pu']:.3f} strokes, "
             f"{d['movements']:.0f} movements"
             + (f"; wear minimised: {res['objective']['objective']} ({key}), default "
                f"{d[key]:.4g}" if wear else "") + "):",
             f"{'#':>2} {'distance':>10} {'%':>6} {'movements':>9}"
             + (f" {key:>11} {'%':>6}" if wear else "") + f" {'std Hz':>8} {'%':>6} "
             f"{'T_r s':>6}  settings"]
    for i, p in enumerate(res["points"]):
        lines.append(f"{i + 1:>2} {p['distance_pu']:>10.3f} {p['distance_pct']:>6.1f} "
                     f"{p['movements']:>9.0f}{wear_col(p)} {p['freq_std_hz']:>8.5f} "
                     f"{p['freq_std_pct']:>6.1f} "
                     f"{p['response_time_s']:>6.1f}  {settings_text(p['settings'], digits=4)}"
                     + (f"; {res['fcr']} ok" if res.get("fcr") and p["constraints"].get(
                         "fcr", {}).get("passed") else ""))
    for p in res.get("dropped", []):
        lines.append(f"   dropped ({p['dropped_because']}): distance {p['distance_pu']:.3f}, "
                     f"std {p['freq_std_hz']:.5f}: {settings_text(p['settings'], digits=4)}")
    c = res.get("chosen")
    if c:
        lines.append(f"chosen (least {key if wear else 'travel'} at the default's std or "
                     f"better): {settings_text(c['settings'], digits=4)}: distance "
                     f"{c['distance_pct'] - 100:+.1f} %, "
                     + (f"{key} {100 * c[key] / d[key] - 100:+.1f} %, " if wear else "") +
                     f"std {c['freq_std_pct'] - 100:+.2f} %")
    lines.append("paper settings:")
    for q, cmp_ in zip(res["paper"], res["paper_comparison"]):
        status = ("dominated by point(s) " + ",".join(str(i + 1) for i in cmp_["dominated_by"])
                  if cmp_["dominated"] else "not dominated: " + cmp_["why_not_dominated"])
        lines.append(f"  {q['short']:<18} distance {q['distance_pu']:8.3f} ({q['distance_pct']:6.1f} %)"
                     + (f" {key} {q[key]:.4g} ({100 * q[key] / d[key]:6.1f} %)" if wear else "")
                     + f" std {q['freq_std_hz']:.5f} ({q['freq_std_pct']:6.1f} %)"
                     + (f" {res['fcr']} {'pass' if q.get('fcr_passed') else 'fail'}"
                        if res.get("fcr") else "") + f"  {status}")
    cost, fc = res["cost"], res.get("front_cost", res["cost"])
    lines.append(f"cost of the front: {fc['exact_simulations']} exact full simulations + "
                 f"{fc['proxy_gradients']} proxy gradients ({fc['proxy_values']} values) = "
                 f"{fc['full_simulation_equivalents']:.1f} full-simulation equivalents; "
                 f"{res['time_s']['front']:.0f} s (paper points {res['time_s']['paper_points']:.0f} s)")
    lines.append(f"cost of the whole run: {cost['full_simulation_equivalents']:.1f} "
                 "full-simulation equivalents (estimated before running: "
                 f"{cost.get('estimated_full_simulation_equivalents', float('nan')):.1f})")
    hv = res.get("hypervolume")
    if hv:
        lines.append("hypervolume (relative units, reference " +
                     ", ".join(f"{v:.3f}" for v in hv["reference_point_rel"]) + "): " +
                     ", ".join(f"{k} {v:.4f}" for k, v in hv["values"].items()))
        for k, b in (res.get("baselines") or {}).items():
            lines.append(f"  {b['method']}: {b['simulations']} full simulations "
                         f"(budget {b['budget']}), {len(b['front'])} non-dominated, "
                         f"{b['time_s']:.0f} s")
    return "\n".join(lines)


def format_tune(res: dict) -> str:
    """The text of ``govjax tune``: the tuned settings, their indicators against the default's,
    the constraints, the held-out check and the cost."""
    d = res["default"]
    lines = [f"tuned ({'min distance' if res['objective'] == 'distance_pu' else 'min freq std'}"
             f" s.t. " + (f"freq std <= {res['bound']['freq_std_hz']:.5f} Hz"
                          if res["bound"]["freq_std_hz"] else
                          f"distance <= {res['bound']['distance_pu']:.3f} strokes") + "):",
             f"  {settings_text(res['settings'], digits=4)}",
             f"  distance {res['distance_pu']:.3f} strokes ({res['change_pct']['distance']:+.1f} %), "
             f"{res['movements']:.0f} movements, freq std {res['freq_std_hz']:.5f} Hz "
             f"({res['change_pct']['freq_std']:+.2f} %), response time {res['response_time_s']:.1f} s",
             f"default: distance {d['distance_pu']:.3f} strokes, {d['movements']:.0f} movements, "
             f"freq std {d['freq_std_hz']:.5f} Hz"]
    c = res["constraints"]
    lines.append(f"stable (linearised): {c['stability']['stable']} (spectral radius "
                 f"{c['stability']['spectral_radius']:.6f})"
                 + (f"; {c['fcr']['product']} passed: {c['fcr']['passed']}" if "fcr" in c else ""))
    if "holdout" in res:
        h = res["holdout"]
        lines.append(f"held out ({h['duration_s'] / 86400:.3g} days, never tuned on): tuned "
                     f"distance {h['tuned']['distance_pu']:.3f} vs default "
                     f"{h['default']['distance_pu']:.3f} strokes "
                     f"({h['tuned']['distance_pct'] - 100:+.1f} %), freq std "
                     f"{h['tuned']['freq_std_hz']:.5f} vs {h['default']['freq_std_hz']:.5f} Hz "
                     f"({h['tuned']['freq_std_pct'] - 100:+.2f} %)")
    cost = res["cost"]
    lines.append(f"cost: {cost['exact_simulations']} exact full simulations, "
                 f"{cost['proxy_gradients']} proxy gradients; "
                 f"{cost['full_simulation_equivalents']:.1f} full-simulation equivalents "
                 f"(estimated before running: "
                 f"{cost.get('estimated_full_simulation_equivalents', float('nan')):.1f}); "
                 f"{res['time_s']:.0f} s")
    return "\n".join(lines)


def period_text(start, duration_s: float) -> str:
    """The data period a figure used, for its title: "2015-01-01 00:00 to 2015-01-07 23:59
    (7.00 days)" from a start (datetime or its text; None: no clock time, "0-3600 s") and a
    duration [s]."""
    import pandas as pd

    span = (f"{duration_s / 86400:.2f} days" if duration_s >= 2 * 86400 else
            f"{duration_s / 3600:.2f} h" if duration_s >= 3600 else f"{duration_s:.0f} s")
    if start is None or start == "":
        return f"0-{duration_s:.0f} s, no clock time ({span})"
    t0 = pd.Timestamp(start)
    t1 = t0 + pd.Timedelta(seconds=float(duration_s))
    fmt = "%Y-%m-%d %H:%M:%S" if duration_s < 600 else "%Y-%m-%d %H:%M"
    return f"{t0.strftime(fmt)} to {t1.strftime(fmt)}{' ' + t0.tzname() if t0.tzname() else ''} ({span})"
