"""``govjax report``: one page a person can read about a frequency record and the paper's tables.

:func:`build_report` writes either one self-contained HTML file (``report.html``, figures
embedded) or Markdown with PNG files beside it (``report.md``), holding

1. the data summary (:func:`govjax.data.readers.summary`: span, sampling, effective resolution,
   unit, gaps and segments, cleaning, frequency statistics);
2. Tables 3 and 4 recomputed on the record next to the paper's values, with their figures;
3. the amplitude spectrum (paper Figure 9);
4. hour-long traces (paper Figures 4 and 8): the hour with the largest frequency variation,
   with the default settings and with the floating dead zone of Table 4;
5. the Pareto front of the tuner, when there is one: ``pareto=`` a JSON file (a list of
   points, or a dict with ``front`` / ``points``, each point with ``distance_pu`` and
   ``freq_std_hz`` and optionally ``settings``), or, otherwise the tuner's front of the record
   (:func:`govjax.analysis.pareto.report_front`).

``quick=True`` uses the first day only (for tests and a first look). A week takes a few
minutes (Tables 3 and 4 are ~16 simulations of the whole record); a progress bar follows.
"""

from __future__ import annotations

from .._json import jsonable

import base64
import datetime as _dt
import html
import json
import math
import os
import time
from pathlib import Path
from typing import Optional

import numpy as np

from ..data.records import DataError

QUICK_S = 86400.0
FDZ_SETTING = 0.0002
"""Floating dead zone of the hour-long trace: Table 4's 2 x 0.01 % (docs/model.md)."""


def _step(bar, what):
    if bar is not None:
        bar.set_description(what)


def _done(bar):
    if bar is not None:
        bar.update(1)


def _busiest_hour(rec, hour_s: float = 3600.0) -> tuple:
    """(segment, start [s] within it) of the hour with the largest frequency std (whole
    hours from each segment's start; the first hour is skipped when there is another, so
    that the start from steady state has settled)."""
    best = None
    for s in rec.segments:
        n_h = int((s.n - 1) * s.interval_s // hour_s)
        per = int(round(hour_s / s.interval_s))
        for h in range(n_h):
            if h == 0 and n_h > 1:
                continue
            sd = float(np.std(s.hz[h * per:(h + 1) * per]))
            if best is None or sd > best[0]:
                best = (sd, s, h * hour_s)
    if best is None:
        return None, None
    return best[1], best[2]


def _pareto_points(pareto, rec, quick):
    if pareto:
        with open(pareto) as fh:
            pts = json.load(fh)
        return (pts.get("front") or pts.get("points") or []) if isinstance(pts, dict) else pts, \
            f"from {pareto}"
    from ..analysis.pareto import report_front

    return report_front(rec, quick=quick), "the tuner's front of this record"


def _plot_pareto(points, path, title=""):
    from .figures import pyplot, save

    plt = pyplot()
    d = np.array([float(p["distance_pu"]) for p in points])
    s = np.array([float(p["freq_std_hz"]) for p in points])
    o = np.argsort(d)
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(d[o], s[o] * 1000, "o-", color="#1f77b4", ms=4)
    for p in points:
        if p.get("label"):
            ax.annotate(p["label"], (p["distance_pu"], p["freq_std_hz"] * 1000), fontsize=7,
                        xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel("GV movement distance [strokes]")
    ax.set_ylabel("closed-loop frequency std [mHz]")
    ax.grid(alpha=0.3)
    ax.set_title("Pareto front: guide-vane wear against frequency quality" +
                 (f"\n{title}" if title else ""), fontsize=10)
    return save(fig, path)


def build_report(rec, out_dir, *, fmt: str = "html", quick: bool = False,
                 progress: bool = False, interp: str = "auto", pareto: Optional[str] = None,
                 numerics=None, tables=(3, 4)) -> dict:
    """Write the report for ``rec`` (FrequencyRecord or SegmentedRecord) into ``out_dir``.
    Returns a dict with the files written, the summary and the tables (JSON-serialisable)."""
    from dataclasses import replace

    from ..data import records as _data
    from . import figures as plots
    from ..data import readers
    from ..paper import reproduce
    from ..sim import scan as simulator
    from ..model.governor import GovernorParams
    from ..sim.segments import inputs_for_scan, segments_of

    if fmt not in ("html", "md"):
        raise DataError(f"fmt={fmt!r}: use 'html' or 'md'")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_begin = time.perf_counter()
    bar = None
    n_steps = 4 + len(tables)
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_steps, desc="report", unit="step")
    full_summary = None
    if quick:
        full_summary = readers.summary(rec)
        if full_summary["span_s"] > QUICK_S:
            rec = rec.slice(0, QUICK_S)
    figs: dict[str, str] = {}
    import tempfile

    tmp = tempfile.TemporaryDirectory(prefix="govjax-report-") if fmt == "html" else None
    fig_dir = Path(tmp.name) if tmp is not None else out

    def fig_path(name):
        return str(fig_dir / (f"{name}.png" if tmp is not None else f"report_{name}.png"))

    # 1. summary
    _step(bar, "data summary")
    summ = readers.summary(rec)
    _done(bar)
    # inputs
    nu = replace(numerics or reproduce.REPRODUCE_NUMERICS)
    segs = segments_of(rec)
    dfs, scan_interp, used = inputs_for_scan(rec, interp)
    nu = replace(nu, input_interp=scan_interp)
    df_arg = dfs if len(dfs) > 1 else dfs[0]
    # 2. tables
    table_res = {}
    for t in tables:
        _step(bar, f"Table {t} ({len(segs)} segment(s), {rec.duration_s / 3600:.1f} h)")
        res = reproduce.reproduce_table(t, df_arg, interval_s=rec.interval_s, numerics=nu,
                                        progress=progress)
        res["data"] = dict(source=rec.source, input_interp_used=used)
        res["numerics"] = dict(res["numerics"], input_interp=used.split(" ")[0])
        table_res[t] = res
        figs[f"table{t}"] = plots.table_chart(res, fig_path(f"table{t}"),
                                           title=f"Table {t}: govjax on this record vs the paper")
        _done(bar)
    # 3. spectrum
    _step(bar, "spectrum")
    longest = max(segs, key=lambda s: s.n)
    df_l, _, _ = _data.input_for_scan(longest, interp)
    try:
        f, a = _data.amplitude_spectrum(df_l * 50.0, longest.interval_s)
        period = _data.dominant_period_s(df_l * 50.0, longest.interval_s)
        figs["spectrum"] = plots.spectrum(f, a, period, fig_path("spectrum"),
                                          title=longest.source)
        peaks = [dict(period_s=1 / fi, amplitude_mhz=ai * 1000)
                 for fi, ai in _data.spectrum_peaks(f, a, n=5)]
    except DataError as e:
        period, peaks = None, []
        figs["spectrum_error"] = str(e)
    _done(bar)
    # 4. traces
    _step(bar, "hour-long traces")
    seg, at = _busiest_hour(rec)
    traces = {}
    if seg is not None:
        df_s, si, used_s = _data.input_for_scan(seg, interp)
        tnu = replace(simulator.Numerics(), input_interp=si)
        for key, p, lab in (("trace_default", GovernorParams(), "default settings (Table 1)"),
                            ("trace_fdz", GovernorParams(floating_dead_zone=FDZ_SETTING),
                             "floating dead zone 2 x 0.01 % (Table 4)")):
            tr = simulator.trace(df_s, p, start_s=at, duration_s=3600.0,
                                 interval_s=seg.interval_s, numerics=tnu)
            when = (str(seg.start + _dt.timedelta(seconds=at)) if seg.start is not None
                    else f"{at:.0f} s")
            figs[key] = plots.trace(tr, fig_path(key), title=f"{lab}; hour from {when} "
                                    f"(largest frequency std); input {used_s.split(' ')[0]}")
            yo = tr["y_open"]
            traces[key] = dict(label=lab, start=when, distance_pu=float(np.abs(np.diff(yo)).sum()),
                               gvo_std_pct=float(yo.std() * 100))
    _done(bar)
    # 5. Pareto
    _step(bar, "Pareto front")
    pts, pareto_note = _pareto_points(pareto, rec, quick)
    if pts:
        figs["pareto"] = _plot_pareto(pts, fig_path("pareto"), pareto_note)
    _done(bar)
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - t_begin

    md = _markdown(rec, summ, full_summary, table_res, period, peaks, traces, pts, pareto_note,
                   figs, quick, used, nu, elapsed, fmt)
    if fmt == "html":
        path = out / "report.html"
        path.write_text(_html_page(md, figs))
        tmp.cleanup()
    else:
        path = out / "report.md"
        path.write_text(md)
    files = [str(path)] + ([] if fmt == "html" else [v for k, v in figs.items()
                                                      if not k.endswith("_error")])
    return jsonable(dict(files=files, summary=summ, elapsed_s=elapsed, quick=quick,
                          tables={str(k): dict(rows=v["rows"], findings=v["findings"])
                                  for k, v in table_res.items()},
                          dominant_period_s=period, traces=traces,
                          pareto=dict(points=len(pts) if pts else 0, note=pareto_note)))


def _fmt(v, spec):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, spec)


def _markdown(rec, s, full, tables, period, peaks, traces, pts, pareto_note, figs, quick,
              used, nu, elapsed, fmt):
    from ..paper.reproduce import markdown as table_md

    def img(key, alt):
        if key not in figs:
            return f"*({figs.get(key + '_error', 'figure not available')})*"
        return f"![{alt}]({os.path.basename(figs[key]) if fmt == 'md' else '@@' + key + '@@'})"

    L = ["# govjax report", "",
         f"Record: **{s['source']}**. Written {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M} "
         f"UTC in {elapsed:.0f} s" + (" (quick: the first day only)." if quick else "."), ""]
    L += ["## 1. The data", ""]
    if quick and full is not None and full["span_s"] > QUICK_S:
        L += [f"The whole record spans {full['span_s'] / 86400:.2f} days in "
              f"{full['segments']} segment(s); this quick report uses its first day.", ""]
    rows = [("span", f"{s['span_s']:.0f} s ({s['span_s'] / 86400:.2f} days), from "
                     f"{s['start'] or 'time 0'}"),
            ("layout", str(s.get("format") or ("synthetic" if rec.report.get("synthetic")
                                                else "-"))),
            ("sampling", f"{s['sampling_s']:g} s"
             + (f", resampled to {s['resampled']['to_s']:g} s ({s['resampled']['method']})"
                if s.get("resampled") else "")),
            ("effective resolution", f"{_fmt(s['effective_resolution_s'], 'g')} s (median time "
                                     "between value changes)"),
            ("unit", f"{s['unit']} ({s['unit_how']}"
             + (f": {s['unit_why']}" if s.get("unit_why") else "") + ")"),
            ("time zone", str(s.get("time_zone") or ("none (synthetic)" if rec.report.get(
                "synthetic") else "-"))),
            ("segments", f"{s['segments']} (gaps longer than the limit split the record; each "
                         "segment is simulated from steady state and the results summed)"),
            ("gaps", f"{len(s['gaps'])}" + ("" if not s["gaps"] else ": " + "; ".join(
                f"{g['start']} {g['length_s']:g} s ({g['action']})" for g in s["gaps"][:8])
                + (" ..." if len(s["gaps"]) > 8 else ""))),
            ("duplicates", _dup_text(s)),
            ("spikes", "-" if not s.get("spikes") else
             f"{s['spikes'].get('count', 0)} outside {s['spikes'].get('band_hz')} Hz, taken "
             "out"),
            ("50 - mean", f"{s['mean_offset_hz']:+.3e} Hz"),
            ("standard deviation", f"{s['std_hz']:.4f} Hz"),
            ("outside 49.9-50.1 Hz", f"{s['minutes_outside_49_9_50_1']:.1f} min"),
            ("dominant period (10-200 s)", f"{_fmt(s['dominant_period_s'], '.1f')} s"),
            ("input to the simulator", used)]
    L += ["| | |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows] + [""]
    L += ["## 2. Tables 3 and 4 against the paper", "",
          "Relative columns (% of the default row), as docs/model.md advises: the paper's month "
          "(Finland, December 2012) is not this record. Simulated in exact mode with dt "
          f"{nu.dt} s, GVO counted at {nu.output_step} s, threshold {nu.threshold} pu.", ""]
    for t, res in tables.items():
        L += [table_md(res, title=f"Table {t}"), "", img(f"table{t}", f"Table {t}"), ""]
    L += ["## 3. Spectrum", "", img("spectrum", "amplitude spectrum"), ""]
    if peaks:
        L += ["Highest peaks: " + ", ".join(f"{p['period_s']:.1f} s ({p['amplitude_mhz']:.2f} "
                                            "mHz)" for p in peaks) + ".", ""]
    L += ["## 4. Hour-long traces", ""]
    if not traces:
        L += ["*(the record is shorter than an hour)*", ""]
    for key, tr in traces.items():
        L += [f"**{tr['label']}**, hour from {tr['start']}: GVO moved "
              f"{tr['distance_pu']:.3f} strokes (std {tr['gvo_std_pct']:.3f} % stroke).", "",
              img(key, tr["label"]), ""]
    L += ["## 5. Pareto front", ""]
    if pts:
        L += [f"{len(pts)} points ({pareto_note}).", "", img("pareto", "Pareto front"), ""]
    else:
        L += [f"*Not shown: {pareto_note}.*", ""]
    return "\n".join(L) + "\n"


def _dup_text(s):
    d = s.get("duplicates") or {}
    b = s.get("backwards") or {}
    return (f"{d.get('identical_dropped', 0)} identical dropped, {d.get('differing', 0)} "
            f"differing (rule {d.get('rule', 'refuse')}); times jumping back: "
            f"{b.get('count', 0)}")


_CSS = """body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1200px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
table{border-collapse:collapse;margin:0.5em 0;font-size:0.85em}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}
td:first-child,th:first-child{text-align:left}
th{background:#f2f2f2}img{max-width:100%;border:1px solid #eee;margin:0.3em 0}
h1{border-bottom:2px solid #1f77b4}h2{border-bottom:1px solid #ddd;margin-top:1.6em}"""


def _inline(text: str) -> str:
    import re

    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<i>\1</i>", t)
    return t


def _html_page(md: str, figs: dict) -> str:
    """Markdown (the subset _markdown writes) to one HTML page with embedded PNGs."""
    import re

    out, lines, i = [], md.splitlines(), 0
    while i < len(lines):
        ln = lines[i]
        if ln.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(lines[i])
                i += 1
            cells = [[c.strip() for c in r.strip().strip("|").split("|")] for r in rows]
            head, body = cells[0], [c for c in cells[2:]]
            out.append("<table>")
            if any(h for h in head):
                out.append("<tr>" + "".join(f"<th>{_inline(h)}</th>" for h in head) + "</tr>")
            for r in body:
                out.append("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>")
            out.append("</table>")
            continue
        m = re.match(r"^(#{1,4}) (.*)$", ln)
        if m:
            k = len(m.group(1))
            out.append(f"<h{k}>{_inline(m.group(2))}</h{k}>")
        else:
            m = re.match(r"^!\[(.*)\]\(@@(.+)@@\)$", ln)
            if m:
                with open(figs[m.group(2)], "rb") as fh:
                    b64 = base64.b64encode(fh.read()).decode()
                out.append(f'<img alt="{html.escape(m.group(1))}" '
                           f'src="data:image/png;base64,{b64}">')
            elif ln.strip():
                out.append(f"<p>{_inline(ln)}</p>")
        i += 1
    body = "\n".join(out)
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>govjax report</title>"
            f"<style>{_CSS}</style></head><body>\n{body}\n</body></html>\n")


# ============================================================================ CLI


