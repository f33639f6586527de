"""Text formatting of settings and results (one settings formatter for every command)."""

from __future__ import annotations


def _settings_text(p) -> str:
    s = f"Kp {p.kp:g}, Ki {p.ki:.3f}, bp {p.bp:g}"
    if p.dead_zone:
        s += f", dead zone {p.dead_zone:g} pu"
    if p.floating_dead_zone:
        s += f", floating dead zone {p.floating_dead_zone:g} pu"
    if p.tf:
        s += f", Tf {p.tf:g} s"
    return s


def format_front(res: dict) -> str:

    d = res["default"]
    lines = [f"Pareto front ({len(res['points'])} points; std range "
             f"{res['std_range_pct'][0]:.1f}-{res['std_range_pct'][1]:.1f} % of the default's "
             f"{d['freq_std_hz']:.5f} Hz; default distance {d['distance_pu']:.3f} strokes, "
             f"{d['movements']:.0f} movements):",
             f"{'#':>2} {'distance':>10} {'%':>6} {'movements':>9} {'std Hz':>8} {'%':>6} "
             f"{'T_r s':>6}  settings"]
    for i, p in enumerate(res["points"]):
        lines.append(f"{i + 1:>2} {p['distance_pu']:>10.3f} {p['distance_pct']:>6.1f} "
                     f"{p['movements']:>9.0f} {p['freq_std_hz']:>8.5f} {p['freq_std_pct']:>6.1f} "
                     f"{p['response_time_s']:>6.1f}  {_fmt_settings(p['settings'])}"
                     + (f"; {res['fcr']} ok" if res.get("fcr") and p["constraints"].get(
                         "fcr", {}).get("passed") else ""))
    for p in res.get("dropped", []):
        lines.append(f"   dropped ({p['dropped_because']}): distance {p['distance_pu']:.3f}, "
                     f"std {p['freq_std_hz']:.5f}: {_fmt_settings(p['settings'])}")
    c = res.get("chosen")
    if c:
        lines.append(f"chosen (least travel at the default's std or better): "
                     f"{_fmt_settings(c['settings'])}: distance {c['distance_pct'] - 100:+.1f} %, "
                     f"std {c['freq_std_pct'] - 100:+.2f} %")
    lines.append("paper settings:")
    for q, cmp_ in zip(res["paper"], res["paper_comparison"]):
        status = ("dominated by point(s) " + ",".join(str(i + 1) for i in cmp_["dominated_by"])
                  if cmp_["dominated"] else "not dominated: " + cmp_["why_not_dominated"])
        lines.append(f"  {q['short']:<18} distance {q['distance_pu']:8.3f} ({q['distance_pct']:6.1f} %)"
                     f" std {q['freq_std_hz']:.5f} ({q['freq_std_pct']:6.1f} %)"
                     + (f" {res['fcr']} {'pass' if q.get('fcr_passed') else 'fail'}"
                        if res.get("fcr") else "") + f"  {status}")
    cost = res["cost"]
    lines.append(f"cost of the front: {cost['exact_simulations']} exact full simulations + "
                 f"{cost['proxy_gradients']} proxy gradients ({cost['proxy_values']} values) = "
                 f"{cost['full_simulation_equivalents']:.1f} full-simulation equivalents; "
                 f"{res['time_s']['front']:.0f} s (paper points {res['time_s']['paper_points']:.0f} s)")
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


def _fmt_settings(s: dict) -> str:
    parts = [f"Kp {s['kp']:.4g}", f"Ki {s['ki']:.4g} 1/s"]
    if s.get("tf"):
        parts.append(f"Tf {s['tf']:.3g} s")
    if s.get("dead_zone"):
        parts.append(f"dead zone {s['dead_zone']:.3g} pu")
    if s.get("floating_dead_zone"):
        parts.append(f"floating dead zone {s['floating_dead_zone']:.3g} pu")
    if s.get("bp") is not None and abs(s["bp"] - 0.04) > 1e-12:
        parts.append(f"bp {s['bp']:.4g}")
    return ", ".join(parts)


def format_tune(res: dict) -> str:
    d = res["default"]
    lines = [f"tuned ({'min distance' if res['objective'] == 'distance_pu' else 'min freq std'}"
             f" s.t. " + (f"freq std <= {res['bound']['freq_std_hz']:.5f} Hz"
                          if res["bound"]["freq_std_hz"] else
                          f"distance <= {res['bound']['distance_pu']:.3f} strokes") + "):",
             f"  {_fmt_settings(res['settings'])}",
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
                 f"{cost['full_simulation_equivalents']:.1f} full-simulation equivalents; "
                 f"{res['time_s']:.0f} s")
    return "\n".join(lines)
