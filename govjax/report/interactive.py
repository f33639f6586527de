"""The report's interactive charts: plotly figures drawn by the plotly.js library that the page
carries inline (it works offline and asks the network for nothing).

Each chart is an HTML fragment: a ``div`` and a script that draws it. The Pareto front answers a
hover with a point's settings and a click with its settings, figures and FCR verdict in the
panel below the chart (``#pareto-details``).
"""

from __future__ import annotations

import html
import json
from typing import Optional

from .text import settings_text

_CONFIG = dict(displaylogo=False, responsive=True, showLink=False, showSendToCloud=False,
               modeBarButtonsToRemove=["sendDataToCloud"])


def plotly_js() -> str:
    """The plotly.js library (minified) as a string, to embed in the page's head."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def _verdict(p: dict) -> str:
    f = p.get("fcr")
    if not f:
        return "FCR not checked"
    failed = sorted({r["id"] for r in f["requirements"] if r["basis"] == f["basis"]
                     and not r["passed"]})
    return (f"{f['product'].upper()} ({f['basis']} checks): "
            + ("passes" if f["passed"] else "fails " + ", ".join(failed)))


def point_details(p: dict, name: str) -> str:
    """HTML of one point for the details panel: settings, figures, FCR verdict."""
    rows = [("settings", settings_text(p["settings"], digits=4) if p.get("settings") else "-"),
            ("GV movement distance", f"{p['distance_pu']:.3f} strokes"
             + (f" ({p['distance_pct']:.1f} % of the default)" if "distance_pct" in p else "")),
            ("GV movement amount", f"{p['movements']:.0f} movements" if "movements" in p else "-"),
            ("frequency std", f"{p['freq_std_hz'] * 1000:.3f} mHz"
             + (f" ({p['freq_std_pct']:.2f} % of the default)" if "freq_std_pct" in p else "")),
            ("FCR", _verdict(p))]
    return (f"<b>{html.escape(name)}</b><table>" + "".join(
        f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td></tr>" for a, b in rows)
        + "</table>")


def _hover(p: dict, name: str) -> str:
    s = settings_text(p["settings"], digits=4) if p.get("settings") else "settings not given"
    return (f"{html.escape(name)}<br>{html.escape(s)}<br>distance {p['distance_pu']:.3f} "
            f"strokes, std {p['freq_std_hz'] * 1000:.3f} mHz<br>{html.escape(_verdict(p))}")


def _trace(points, names, **kw) -> dict:
    return dict(type="scatter", x=[p["distance_pu"] for p in points],
                y=[p["freq_std_hz"] * 1000 for p in points],
                text=[_hover(p, n) for p, n in zip(points, names)],
                customdata=[point_details(p, n) for p, n in zip(points, names)],
                hovertemplate="%{text}<extra></extra>", **kw)


def front_figure(front: dict, recommended: Optional[dict], basis_text: str) -> dict:
    """The plotly figure (data and layout) of the front, the paper's settings, the default and
    the recommended setting; GV distance [strokes] against the closed-loop frequency std [mHz]."""
    pts = sorted(front["points"], key=lambda p: p["distance_pu"])
    data = [_trace(pts, [f"front point {p.get('label') or i + 1}" for i, p in enumerate(pts)],
                   mode="lines+markers+text", name=f"tuner's front ({len(pts)} points)",
                   textposition="top right", line=dict(color="#1f77b4", width=2),
                   marker=dict(size=10, color="#1f77b4"))]
    data[0]["texttemplate"] = [str(p.get("label") or i + 1) for i, p in enumerate(pts)]
    for table, symbol, color in ((3, "square", "#d62728"), (4, "triangle-up", "#ff7f0e")):
        q = [p for p in front.get("paper", []) if p.get("table") == table
             and p.get("short") != "default"]
        if q:
            data.append(_trace(q, [f"paper Table {table}: {p['short']}" for p in q],
                               mode="markers", name=f"paper's Table {table} settings "
                               "(hollow: fails FCR-N)",
                               marker=dict(size=10, symbol=[symbol if p.get("fcr", {}).get(
                                   "passed") else symbol + "-open" for p in q], color=color,
                                   line=dict(width=2, color=color))))
    d = [p for p in front.get("paper", []) if p.get("short") == "default"]
    if d:
        data.append(_trace(d, ["default settings (Table 1)"], mode="markers",
                           name="default (Table 1)",
                           marker=dict(size=16, symbol="star", color="black")))
    if recommended and "settings" in recommended:
        data.append(_trace([recommended], ["recommended (the tuner's)"], mode="markers",
                           name="recommended: least travel at the default's std",
                           marker=dict(size=22, symbol="circle-open", color="#2ca02c",
                                       line=dict(width=3, color="#2ca02c"))))
    layout = dict(
        title=dict(text="Pareto front: guide-vane travel against frequency quality<br><sup>"
                   f"computed on {html.escape(basis_text)}</sup>", font=dict(size=14)),
        xaxis=dict(title=dict(text="GV movement distance [strokes]")),
        yaxis=dict(title=dict(text="closed-loop frequency standard deviation [mHz]")),
        legend=dict(orientation="h", yanchor="top", y=-0.18, x=0),
        hovermode="closest", height=560, margin=dict(l=70, r=20, t=70, b=110))
    return dict(data=data, layout=layout)


def histogram_bins(blocks: dict, signal: str) -> tuple:
    """(bin labels [% of the range unit], {name: counts}) of the rainflow range histograms of
    several settings, the empty bins at both ends left out."""
    names = list(blocks)
    e = blocks[names[0]][signal]["range_histogram"]["edges_pu"]
    counts = {n: list(blocks[n][signal]["range_histogram"]["counts"]) for n in names}
    used = [k for k in range(len(e) - 1) if any(counts[n][k] for n in names)]
    lo, hi = (used[0], used[-1] + 1) if used else (0, len(e) - 1)
    labels = [f"{e[k] * 100:.2g}-{e[k + 1] * 100:.2g}" for k in range(lo, hi)]
    return labels, {n: c[lo:hi] for n, c in counts.items()}


def histogram_figure(blocks: dict, signal: str, title: str, unit: str) -> dict:
    """Rainflow range histograms of several settings (``blocks``: name -> wear block with
    ``range_histogram`` {edges_pu, counts}) as grouped bars, counts on a log axis."""
    labels, counts = histogram_bins(blocks, signal)
    data = [dict(type="bar", x=labels, y=c, name=name,
                 hovertemplate="range %{x} " + unit + ": %{y} cycles<extra>"
                 + html.escape(name) + "</extra>") for name, c in counts.items()]
    return dict(data=data, layout=dict(
        title=dict(text=title, font=dict(size=13)), barmode="group", height=380,
        xaxis=dict(title=dict(text=f"cycle range [{unit}]"), type="category"),
        # one label per decade: plotly would label the 2x and 5x minor ticks as values too
        yaxis=dict(title=dict(text="cycles (half cycles count 0.5)"), type="log", dtick=1,
                   exponentformat="none"),
        legend=dict(orientation="h", yanchor="top", y=-0.25, x=0),
        margin=dict(l=70, r=20, t=50, b=110)))


def chart(fig: dict, div_id: str, details: bool = False, static: str = "") -> str:
    """One chart as HTML: its div and the script that draws it (``details``: a click fills the
    panel ``#<div_id>-details`` with the point's description); once drawn it hides the static
    picture ``#<static or div_id>-static``."""
    spec = json.dumps(fig).replace("</", "<\\/")
    js = (f"var el=document.getElementById('{div_id}');var fig={spec};"
          f"Plotly.newPlot(el,fig.data,fig.layout,{json.dumps(_CONFIG)}).then(function(){{"
          f"el.setAttribute('data-rendered','1');"
          f"var s=document.getElementById('{static or div_id}-static');"
          "if(s){s.style.display='none';}});")
    if details:
        js += (f"el.on('plotly_click',function(ev){{var p=ev.points[0];"
               f"document.getElementById('{div_id}-details').innerHTML=p.customdata;}});")
    panel = (f"<div id='{div_id}-details' class='details'>Click a point for its settings, "
             "figures and FCR verdict.</div>" if details else "")
    return f"<div id='{div_id}' class='chart'></div>{panel}<script>{js}</script>"
