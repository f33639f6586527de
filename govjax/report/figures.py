"""Figures a person would rather look at than read: spectra and hour-long traces."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (files only, no screen needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, dpi: int = 110):
    """Lay out, write and close a figure; returns the path."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


ARTEFACT_PERIODS_S = (60.0, 180.0, 300.0)
"""Periods [s] at which a peak may come from the publisher's sampling (whole minutes of
resampling or averaging) rather than from the grid."""


def artefact_period(period_s: float, rel: float = 0.01) -> Optional[float]:
    """The period of ``ARTEFACT_PERIODS_S`` within ``rel`` of ``period_s``, else None."""
    for p in ARTEFACT_PERIODS_S:
        if abs(period_s - p) <= rel * p:
            return p
    return None


def _flag_artefacts(ax, f, a) -> list:
    """Mark the spectrum's peaks at exactly 60, 180, 300 s (a local maximum within 1 % of the
    period standing out of its neighbourhood) with dotted lines, one legend entry for them all,
    as possible sampling artefacts of the publisher; returns their periods [s]."""
    got = []
    for p in ARTEFACT_PERIODS_S:
        near = np.abs(1.0 / f - p) <= 0.01 * p
        ring = (f > 0.8 / p) & (f < 1.25 / p)
        if near.any() and ring.sum() > near.sum() + 4 and \
                a[near].max() > 3.0 * np.median(a[ring & ~near]):
            got.append(p)
    for k, p in enumerate(got):
        ax.axvline(1.0 / p, color="#7f7f7f", ls=":", lw=1.2, label=(
            ", ".join(f"{q:.0f}" for q in got) + " s: possible sampling artefacts of the "
            "publisher") if k == 0 else None)
    return got


def spectrum(freq_hz, amplitude, dominant_period_s, path, title="", band_s=(10.0, 200.0),
             period: str = ""):
    """Single-sided amplitude spectrum (paper Figure 9): the whole spectrum on log axes, and
    the band where the dominant period is sought, with the peak marked; peaks at exactly 60,
    180, 300 s flagged as possible sampling artefacts of the publisher. ``period``: the data
    period used, for the title."""
    plt = pyplot()
    fig, (ax, az) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw=dict(width_ratios=[1.3, 1]))
    keep = freq_hz > 0
    f, a = freq_hz[keep], amplitude[keep] * 1000.0
    f_dom = 1.0 / dominant_period_s
    lo, hi = 1.0 / band_s[1], 1.0 / band_s[0]
    ax.loglog(f, a, lw=0.5, color="#1f77b4")
    ax.axvspan(lo, hi, color="#ffdd99", alpha=0.4, label=f"band {band_s[0]:g}-{band_s[1]:g} s")
    ax.axvline(f_dom, color="#d62728", ls="--", lw=1, label=f"dominant {dominant_period_s:.1f} s")
    _flag_artefacts(ax, f, a)
    ax.set_xlabel("frequency of the variation [Hz]")
    ax.set_ylabel("amplitude [mHz]")
    ax.set_title("whole record", fontsize=10)
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3, which="both")
    inb = (f >= lo * 0.8) & (f <= hi * 1.2)
    az.semilogx(f[inb], a[inb], lw=0.6, color="#1f77b4")
    k = int(np.argmin(np.abs(f - f_dom)))
    az.plot([f[k]], [a[k]], "o", color="#d62728", ms=7, mfc="none", mew=1.5)
    az.axvline(f_dom, color="#d62728", ls="--", lw=1)
    az.set_ylim(0, max(a[inb].max(), a[k]) * 1.25)
    right = np.log(f_dom / f[inb].min()) > 0.6 * np.log(f[inb].max() / f[inb].min())
    flagged = _flag_artefacts(az, f[inb], a[inb])
    az.annotate(f"dominant {dominant_period_s:.1f} s ({f_dom:.4f} Hz)"
                + ("\npossibly a sampling artefact" if artefact_period(dominant_period_s)
                   in flagged else ""), xy=(f[k], a[k]),
                xytext=(-8 if right else 8, 6), textcoords="offset points", color="#d62728",
                ha="right" if right else "left", va="bottom")
    if flagged:
        az.legend(fontsize=8, loc="upper right")
    az.set_xlabel("frequency of the variation [Hz]")
    az.set_ylabel("amplitude [mHz]")
    az.set_title(f"periods {band_s[0]:g}-{band_s[1]:g} s", fontsize=10)
    az.grid(alpha=0.3)
    import textwrap

    head = "Single-sided amplitude spectrum of the grid frequency" + (f": {title}" if title else "")
    fig.suptitle(textwrap.shorten(head, 170, placeholder=" ...")
                 + (f"\ndata: {period}" if period else ""), fontsize=10)
    return save(fig, path)


def _legend_above(ax, ncol: int = 3):
    """A legend above the axes, clear of the data."""
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=ncol, fontsize=8, frameon=False,
              borderaxespad=0.2)


TRACE_COLUMNS = ("t_s", "f_meas_hz", "y_open", "y_ref", "y_cl", "f_cl_hz", "dpl")
"""The time series of a trace (``Study.trace``), as its CSV has them."""


def write_csv(tr: dict, path) -> None:
    """A trace's time series as a CSV file, one column each (``TRACE_COLUMNS``)."""
    import pandas as pd

    pd.DataFrame({k: tr[k] for k in TRACE_COLUMNS}).to_csv(path, index=False)


def trace(tr: dict, path, title="", start=None):
    """Frequency deviation (measured and closed loop) [mHz], GVO [% of stroke] and load
    disturbance [pu] over a window; on clock time where ``start`` (the record's first sample,
    a datetime) is given, else in minutes or seconds from the window's start."""
    plt = pyplot()
    t = np.asarray(tr["t_s"], float)
    if start is not None:
        import pandas as pd

        t0 = pd.Timestamp(start)
        tz = t0.tzname() or ""
        x = pd.DatetimeIndex(t0 + pd.to_timedelta(t, unit="s"))
        x = (x.tz_localize(None) if x.tz is not None else x).to_pydatetime()
        xlabel = f"clock time{' [' + tz + ']' if tz else ''}"
    else:
        t = t - t[0]
        unit, scale = ("min", 60.0) if t[-1] > 600 else ("s", 1.0)
        x, xlabel = t / scale, f"time from {tr['t_s'][0]:.0f} s [{unit}]"
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    ax = axes[0]
    ax.plot(x, (np.asarray(tr["f_meas_hz"]) - 50) * 1000, lw=0.8, color="#555555",
            label="measured (input)")
    ax.plot(x, (np.asarray(tr["f_cl_hz"]) - 50) * 1000, lw=0.8, color="#1f77b4",
            label="closed loop, these settings")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("frequency - 50 Hz [mHz]")
    _legend_above(ax)
    ax = axes[1]
    ax.plot(x, tr["y_ref"] * 100, lw=0.8, color="#999999", label="defaults (Table 1)")
    ax.plot(x, tr["y_open"] * 100, lw=0.8, color="#d62728", label="these settings")
    ax.set_ylabel("GVO deviation [% of stroke]")
    _legend_above(ax)
    ax = axes[2]
    ax.plot(x, tr["dpl"], lw=0.6, color="#2ca02c")
    ax.set_ylabel("load disturbance dP_L [pu]")
    ax.set_xlabel(xlabel)
    for a in axes:
        a.grid(alpha=0.3)
    if start is not None:
        fig.autofmt_xdate()
    fig.suptitle(title, fontsize=10)
    return save(fig, path)


def pareto_front(result, path: str, title: Optional[str] = None, unit: str = "Hz") -> str:
    """The Pareto front: GV movement distance [strokes] against closed-loop frequency std [Hz].

    ``result`` is the dict of :func:`govjax.analysis.pareto.pareto` (front, baselines, the
    paper's settings, the chosen point, the default's lines) or just a list of points (each
    with ``distance_pu``, ``freq_std_hz`` and optionally ``label``, as
    the report gives); whatever is absent is not drawn.
    Points are annotated with their ``label``, else their number, the labels placed clear of
    each other and of the markers. ``unit``: of the std axis, "Hz" or "mHz". Returns ``path``."""
    if not isinstance(result, dict):
        result = dict(points=list(result))
    plt = pyplot()
    k = dict(Hz=1.0, mHz=1e3)[unit]
    key = (result.get("objective") or {}).get("figure", "distance_pu")
    fig, ax = plt.subplots(figsize=(13, 6.5))
    for name, b in (result.get("baselines") or {}).items():
        allp = np.array([[e[key], e["freq_std_hz"] * k]
                         for e in b["all_points"] if key in e]).reshape(-1, 2)
        fr = np.array(sorted([[p[key], p["freq_std_hz"] * k]
                              for p in b["front"]])).reshape(-1, 2)
        color = "tab:gray" if "random" in name else "tab:purple"
        ax.scatter(allp[:, 0], allp[:, 1], s=6, color=color, alpha=0.25, zorder=1)
        if len(fr):
            ax.step(fr[:, 0], fr[:, 1], where="post", color=color, lw=1.2, alpha=0.9, zorder=2,
                    label=f"{b['method']}: front of {b['simulations']} full simulations "
                          f"(HV {b['hypervolume']:.3f})")
    pts = result["points"]
    fr = np.array([[float(p[key]), float(p["freq_std_hz"]) * k]
                   for p in pts]).reshape(-1, 2)
    hv = result.get("hypervolume", {}).get("values", {}).get("gradient")
    lab = f"gradient front ({len(pts)} points)"
    if hv is not None:
        lab += f" (HV {hv:.3f})"
    o = np.argsort(fr[:, 0], kind="stable")
    ax.plot(fr[o, 0], fr[o, 1], "-o", color="tab:blue", ms=6, lw=2, zorder=4, label=lab)
    fcr_name = result.get("fcr")
    paper_labels = [(x, y, str(p.get("label") or i + 1), "tab:blue")
                    for i, (p, (x, y)) in enumerate(zip(pts, fr))]
    for q in result.get("paper", []):
        x, y = q[key], q["freq_std_hz"] * k
        marker = "*" if q["short"] == "default" else ("s" if q["table"] == 3 else "^")
        color = "black" if q["short"] == "default" else ("tab:red" if q["table"] == 3 else
                                                         "tab:orange")
        filled = q.get("fcr_passed", True)
        ax.scatter([x], [y], marker=marker, s=160 if marker == "*" else 55, zorder=6,
                   facecolors=color if filled else "white", edgecolors=color, linewidths=1.5)
        txt = q["short"] + (f" ({fcr_name} ok)" if fcr_name and q.get("fcr_passed") else "")
        paper_labels.append((x, y, txt, color))
    d = result.get("default")
    pick = result.get("chosen")
    if pick:
        ax.scatter([pick[key]], [pick["freq_std_hz"] * k], s=380, facecolors="none",
                   edgecolors="tab:green", linewidths=2.5, zorder=7,
                   label=f"recommended: least wear at the default's std or better "
                         f"({100 * pick[key] / d[key] - 100 if d else pick['distance_pct'] - 100:+.1f} "
                         f"% {'distance' if key == 'distance_pu' else key})")
    if d:
        ax.axhline(d["freq_std_hz"] * k, color="black", lw=0.7, ls=":", zorder=0)
        ax.axvline(d[key], color="black", lw=0.7, ls=":", zorder=0)
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    extra = [Line2D([], [], marker="*", color="black", ls="", ms=12, label="default (Table 1)"),
             Line2D([], [], marker="s", color="tab:red", ls="", label="Table 3 (PI settings)"),
             Line2D([], [], marker="^", color="tab:orange", ls="", label="Table 4 (filters)")
             ] if result.get("paper") else []
    if fcr_name:
        extra.append(Line2D([], [], marker="s", color="tab:red", mfc="white", ls="",
                            label=f"hollow: fails {fcr_name} (simulated tests)"))
    ax.legend(handles + extra, labels + [e.get_label() for e in extra], fontsize=8,
              loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    ax.set_xlabel(("GV movement distance [strokes]" if key == "distance_pu" else
                   f"GVO rainflow damage sum {key} [pu^M]" if key.startswith("damage")
                   else "GV movements [count]")
                  + "  (governor driven by the measured frequency)")
    ax.set_ylabel(f"frequency standard deviation [{unit}]  (closed-loop Nordic model)")
    nu = result.get("numerics")
    ttl = title or "Pareto front: guide-vane travel against frequency quality"
    if nu:
        ttl += (f"\nexact mode, dt {nu.get('dt_s', '?')} s, input "
                f"{nu.get('input_interp', '?')}, GVO at {nu.get('output_step_s', '?')} s; "
                f"tuned: {', '.join(result.get('params', []))}")
    ax.set_title(ttl, fontsize=10)
    # keep the view on the front and the paper points (baselines' outliers clipped)
    xs = np.concatenate([fr[:, 0], [q[key] for q in result.get("paper", [])]])
    ys = np.concatenate([fr[:, 1], [q["freq_std_hz"] * k for q in result.get("paper", [])]])
    if len(xs):
        dx, dy = xs.max() - xs.min(), ys.max() - ys.min()
        ax.set_xlim(max(0.0, xs.min() - 0.08 * dx), xs.max() + 0.08 * dx)
        ax.set_ylim(ys.min() - 0.06 * dy, ys.max() + 0.06 * dy)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _place_labels(ax, paper_labels, fr)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _place_labels(ax, labels, front_xy) -> None:
    """Annotate points greedily at the candidate offset farthest from the markers and the labels
    already placed (display coordinates), with a thin leader line when pushed away."""
    fig = ax.figure
    fig.canvas.draw()
    tr = ax.transData
    obstacles = [tuple(tr.transform((x, y))) for x, y, _, _ in labels]
    obstacles += [tuple(tr.transform(tuple(p))) for p in np.asarray(front_xy).reshape(-1, 2)]
    placed = []
    cands = [(8, -12), (8, 6), (-8, 6), (-8, -12), (14, -2), (-14, -2), (0, 14), (0, -20),
             (22, -22), (22, 16), (-22, 16), (-22, -22), (34, 0), (-34, 0)]
    for i in range(len(labels)):
        x, y, txt, color = labels[i]
        px, py = tr.transform((x, y))
        w = 5.5 * len(txt)
        best, best_score = cands[0], -np.inf
        for dx, dy in cands:
            cx = px + dx + (w / 2 if dx >= 0 else -w / 2)
            cy = py + dy + 4
            d_obs = min([math.hypot((cx - ox) / (w / 2 + 6), (cy - oy) / 10)
                         for ox, oy in obstacles if (ox, oy) != (px, py)] + [9.0])
            d_lab = min([math.hypot((cx - lx) / ((w + lw) / 2 + 4), (cy - ly) / 12)
                         for lx, ly, lw in placed] + [9.0])
            score = min(d_obs, d_lab) - 0.02 * math.hypot(dx, dy)
            if score > best_score:
                best, best_score = (dx, dy), score
        dx, dy = best
        far = math.hypot(dx, dy) > 13
        ax.annotate(txt, (x, y), xytext=(dx, dy), textcoords="offset points", fontsize=7.5,
                    color=color, zorder=6, ha="left" if dx >= 0 else "right",
                    arrowprops=dict(arrowstyle="-", color=color, lw=0.5, alpha=0.6)
                    if far else None)
        placed.append((px + dx + (w / 2 if dx >= 0 else -w / 2), py + dy + 4, w))


def plot_sweep(summary: dict, path, title: str = "") -> str:
    from ..analysis.gvo import PAPER_THRESHOLD

    """Movement distance and amount against the threshold (paper Figure 5)."""
    plt = pyplot()
    sw = summary["sweep"]
    th = np.asarray(sw["threshold_pu"], float)
    pos = th > 0
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, lab, col in ((a1, "distance_pu", "movement distance [strokes]", "#1f77b4"),
                              (a2, "amount", "movement amount", "#d62728")):
        v = np.asarray(sw[key], float)
        ax.semilogx(th[pos], v[pos], "o-", ms=3, color=col)
        if (~pos).any():
            ax.axhline(v[~pos][0], color=col, ls=":", lw=1, label="threshold 0")
        ax.axvline(PAPER_THRESHOLD, color="k", ls="--", lw=0.8, label="1e-4 pu (paper)")
        ax.set_xlabel("threshold [pu of stroke]")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle((title or summary.get("source", "")) + f"\nmeasured GVO, counted at "
                 f"{summary['sampling_s']:g} s over {summary['duration_s'] / 3600:.1f} h",
                 fontsize=10)
    return save(fig, path)


def plot_compare(cmp: dict, path, title: str = "") -> str:
    """Measured and simulated GVO over the same interval (paper Figure 4)."""
    plt = pyplot()
    tr = cmp["traces"]
    t = np.asarray(tr["t_s"], float)
    unit, sc = ("min", 60.0) if t[-1] > 600 else ("s", 1.0)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True,
                                 gridspec_kw=dict(height_ratios=[1, 1.4]))
    a1.plot(t / sc, tr["f_hz"], lw=0.8, color="#555555")
    a1.axhline(50, color="k", lw=0.5)
    a1.set_ylabel("measured frequency [Hz]")
    a2.plot(t / sc, np.asarray(tr["y_measured"]) * 100, lw=0.9, color="#2ca02c",
            label=f"measured (movements {cmp['measured']['amount']}, "
                  f"{cmp['measured']['distance_pu']:.3f} strokes)")
    a2.plot(t / sc, np.asarray(tr["y_simulated"]) * 100, lw=0.9, color="#d62728",
            label=f"simulated (movements {cmp['simulated']['amount']}, "
                  f"{cmp['simulated']['distance_pu']:.3f} strokes)")
    a2.set_ylabel("GVO deviation from its mean [% of stroke]")
    a2.set_xlabel(f"time from {cmp['start'] or 'the start'} [{unit}]")
    _legend_above(a2, ncol=2)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    from .text import period_text, settings_text

    fig.suptitle((title + "\n" if title else "") + "settings: "
                 + (settings_text(cmp["settings"]) if cmp.get("settings") else "-") + "; data: "
                 + period_text(cmp.get("start"), cmp.get("duration_s", t[-1])) + "\nRMS difference "
                 f"{cmp['rms_difference_pu'] * 100:.3f} % stroke, correlation "
                 f"{cmp['correlation']:.2f}; threshold {cmp['threshold_pu']:g} pu, counted at "
                 f"{cmp['sampling_s']:g} s", fontsize=10)
    return save(fig, path)


def _zoom(ax, values) -> None:
    """The y axis on the values' range (with 100 %) and a margin: differences of a few % show."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)] + [100.0])
    lo, hi = v.min(), v.max()
    pad = max(0.15 * (hi - lo), 0.5)
    ax.set_ylim(lo - pad, hi + pad)


def table_chart(res: dict, path: str, title: Optional[str] = None, period: str = "") -> str:
    """Grouped bars: simulated % of the default row against the paper's, for each indicator;
    each panel's axis zoomed to its values (not from 0), the legend above the panels.
    ``period``: the data period used, for the title."""

    plt = pyplot()

    rows = res["rows"]
    names = ([f"{i + 1}: Kp {r['settings']['kp']:g}\nKi {r['settings']['ki']:.3f}"
              for i, r in enumerate(rows)] if res["table"] == 3 else
             [r["label"].replace("Floating dead zone", "FDZ").replace("Dead zone", "DZ")
              .replace("Linear filter ", "") for r in rows])
    panels = [("distance_pu", "distance_pct", "GV movement distance"),
              ("movements", "movements_pct", "GV movement amount"),
              ("freq_mean_offset_hz", "mean_offset_pct", "50 Hz - mean frequency"),
              ("freq_std_hz", "std_pct", "frequency standard deviation")]
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), sharex=True)
    x = np.arange(len(rows))
    for ax, (k, pk, label) in zip(axes.flat, panels):
        sim = [r["sim_pct"][k] if r["sim_pct"][k] is not None else np.nan for r in rows]
        pap = [r["paper"][pk] for r in rows]
        bottom = min([v for v in sim + pap if np.isfinite(v)] + [100.0]) - 1e3
        ax.bar(x - 0.2, np.asarray(sim) - bottom, 0.4, bottom=bottom, label="govjax (this run)",
               color="#1f77b4")
        ax.bar(x + 0.2, np.asarray(pap, float) - bottom, 0.4, bottom=bottom, label="paper",
               color="#bbbbbb", edgecolor="#555555")
        ax.axhline(100, color="k", lw=0.8, ls=":")
        _zoom(ax, sim + pap)
        ax.set_title(label, fontsize=10)
        ax.set_ylabel("% of the default row (axis not from 0)")
        ax.grid(axis="y", alpha=0.3)
    for ax in axes[1]:
        ax.set_xticks(x)
        ax.set_xticklabels(names, rotation=45 if res["table"] == 4 else 0, ha="right"
                           if res["table"] == 4 else "center", fontsize=8)
    h, lab = axes[0, 0].get_legend_handles_labels()
    n = res["numerics"]
    fig.suptitle((title or f"Table {res['table']}") + (f"; data: {period}" if period else "")
                 + f"\n(dt {n['dt_s']} s, input "
                 f"{str(res.get('data', {}).get('input_interp_used', n['input_interp'])).split(' ')[0]}, output "
                 f"{n['output_step_s']} s, threshold {n['threshold_pu']} pu)", fontsize=10)
    fig.legend(h + [plt.Line2D([], [], color="k", lw=0.8, ls=":")], lab + ["default row (100 %)"],
               loc="upper center", bbox_to_anchor=(0.5, 0.935), ncol=3, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def wear_histograms(blocks: dict, path, title: str = "") -> str:
    """Rainflow range histograms of the GV opening and of the power for several settings
    (``blocks``: name -> {"gvo": wear block, "power": wear block}), grouped bars, counts on a
    log axis, the legend above the panels."""
    from .interactive import histogram_bins

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    for ax, (sig, what, unit) in zip(axes, (("gvo", "GV opening", "% of stroke"),
                                            ("power", "unit's power", "% of rating"))):
        labels, counts = histogram_bins(blocks, sig)
        x = np.arange(len(labels))
        w = 0.8 / max(1, len(counts))
        for j, (name, c) in enumerate(counts.items()):
            ax.bar(x + (j - (len(counts) - 1) / 2) * w, c, w, label=name)
        ax.set_yscale("log")
        ax.set_xticks(x, labels, rotation=35, ha="right", fontsize=8)
        ax.set_xlabel(f"cycle range [{unit}]")
        ax.set_ylabel("cycles (half cycles count 0.5)")
        ax.set_title(what, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    h, lab = axes[0].get_legend_handles_labels()
    fig.suptitle(title, fontsize=10)
    fig.legend(h, lab, loc="upper center", bbox_to_anchor=(0.5, 0.92), ncol=len(lab),
               frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.86))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
