"""``govjax report``: one page a person can read about a frequency record and a governor.

:func:`build_report` writes either one self-contained HTML file (``report.html``: figures
embedded, interactive charts drawn by plotly.js carried inline, nothing asked of the network)
or Markdown with PNG files beside it (``report.md``), holding

- a header: the command line, the version, the data file and period, the numerics, the plant;
1. the data summary (:func:`govjax.data.inspect.summary`);
2. the recommended setting (the tuner's least travel at the default's std, :mod:`.tuned`)
   against the default, with its FCR-N checks;
3. the Pareto front: the tuner's (:func:`.tuned.front_of`) or ``pareto=`` a JSON file (the
   output of ``govjax pareto --json``, a dict with ``front``, or a list of points, each with
   ``distance_pu`` and ``freq_std_hz`` and optionally ``label``, ``settings``, ``movements``),
   each point with its FCR-N verdict, the paper's settings marked;
4. the wear: rainflow cycles and damage sums of the default and the recommended settings;
5. Tables 3 and 4 recomputed on the record next to the paper's values, with their figures;
6. the amplitude spectrum (paper Figure 9);
7. hour-long traces (paper Figures 4 and 8) of the hour with the largest frequency variation.

``quick=True`` uses the first day only, and the front, the recommended setting and the wear on
its first 6 h at dt 0.05 s (the page says so). A week takes many minutes without it (Tables 3
and 4 are ~16 simulations of the whole record); a progress bar follows.
"""

from __future__ import annotations

import datetime as _dt
import os
import tempfile
import time
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np

from .._json import jsonable
from ..data.inspect import summary as data_summary
from ..data.records import DataError
from ..model.governor import GovernorParams
from ..model.plant import plant_dict
from ..paper import reproduce
from ..sim.study import Study
from . import figures as plots
from . import interactive, sections, tuned
from .html_page import html_page
from .tables import markdown as table_md
from .text import cell, period_text

QUICK_S = 86400.0
FDZ_SETTING = 0.0002
"""Floating dead zone of the hour-long trace: Table 4's 2 x 0.01 % (docs/model.md)."""


class Contents(NamedTuple):
    """What the report shows, gathered before it is written."""
    summary: dict                 # readers.summary of the record reported on
    full_summary: Optional[dict]  # of the whole record, when quick cut it to a day
    tables: dict                  # {3: reproduce_table result, 4: ...}
    period: Optional[float]       # dominant period [s], None where the spectrum failed
    peaks: list                   # highest spectrum peaks (period_s, amplitude_mhz)
    traces: dict                  # hour-long traces: label, start, distance [strokes], GVO std
    pareto: Optional[dict]        # front for figures.pareto_front, None when there is none
    pareto_note: str              # where the front comes from
    recommended: Optional[dict]   # the tuner's setting (tuned.recommend), None when not run
    wear: Optional[dict]          # name -> wear block (tuned.wear_of), None when not counted
    basis: tuned.Basis            # what the front, the recommended setting and the wear are on
    quick: bool
    used: str                     # input to the simulator, in words
    numerics: object              # the tables' numerics (model.numerics.Numerics)
    elapsed_s: float


class _Progress:
    """A tqdm bar over the report's steps, or nothing."""

    def __init__(self, total: int, on: bool):
        self.bar = None
        if on:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, desc="report", unit="step")

    def step(self, what: str) -> None:
        if self.bar is not None:
            self.bar.set_description(what)

    def done(self) -> None:
        if self.bar is not None:
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _busiest_hour(study: Study, hour_s: float = 3600.0) -> Optional[float]:
    """The start [s from the record's first sample, gaps counted] of the hour with the largest
    frequency std (whole hours from each segment's start; the first hour is skipped when there
    is another, so that the start from steady state has settled); None without a whole hour."""
    best = None
    t0 = study.record.start
    for seg in study.segments:
        s = seg.record
        off = 0.0 if t0 is None or s.start is None else (s.start - t0).total_seconds()
        n_h = int(s.duration_s // hour_s)
        per = int(round(hour_s / s.interval_s))
        for h in range(n_h):
            if h == 0 and n_h > 1:
                continue
            sd = float(np.std(s.hz[h * per:(h + 1) * per]))
            if best is None or sd > best[0]:
                best = (sd, off + h * hour_s)
    return None if best is None else best[1]


def _tuner_section(study: Study, c_args, fig_path, figs, charts) -> tuple:
    """(front, where it comes from, recommended setting, wear, basis); the front's chart and
    static picture into ``charts``/``figs``."""
    quick, pareto, recommend, progress = c_args
    plant = study.plant
    basis = tuned.basis_of(study, quick)
    problem = None
    if pareto:
        front, note = tuned.load_front(pareto), f"from the file {os.path.basename(pareto)}"
    elif not recommend:
        front, note = None, "the tuner was left out (--no-tune) and no front file was given"
    else:
        problem = tuned.problem_of(basis, quick, progress)
        note = f"traced by the tuner on {basis.text}"
    best = tuned.recommend(basis, problem or tuned.problem_of(basis, quick, progress),
                           quick) if recommend else None
    if problem is not None:
        front = tuned.front_of(basis, quick, problem, best)
    wear = {"default": tuned.wear_of(basis, plant.settings._asdict())}
    if best and "settings" in best:
        wear["recommended"] = tuned.wear_of(basis, best["settings"])
    if front:
        front["points"] = sorted(front["points"], key=lambda p: p["distance_pu"])
        for i, p in enumerate(front["points"]):
            p.setdefault("label", str(i + 1))
        tuned.add_fcr_verdicts(front, plant)
        front["chosen"] = None if not best or "settings" not in best else dict(
            distance_pu=best["distance_pu"], freq_std_hz=best["freq_std_hz"],
            distance_pct=100 + best["change_pct"]["distance"])
        figs["pareto"] = plots.pareto_front(front, fig_path("pareto"), title=(
            "Pareto front: guide-vane travel against frequency quality\n" + note), unit="mHz")
        charts["pareto"] = interactive.chart(interactive.front_figure(
            front, best, note if pareto else basis.text), "pareto", details=True)
    if wear:
        charts["wear"] = "".join(interactive.chart(interactive.histogram_figure(
            wear, sig, f"{what}: rainflow cycle ranges", unit), f"wear_{sig}", static="wear")
            for sig, what, unit in (("gvo", "GV opening", "% of stroke"),
                                    ("power", "unit's power", "% of rating")))
        figs["wear"] = plots.wear_histograms(wear, fig_path("wear"), title=(
            f"Rainflow cycle ranges of the settings (each its own colour)\non {basis.text}"))
    return front, note, best, wear, basis


def _table_section(t, study: Study, progress, fig_path) -> tuple:
    """(Table ``t`` on the study with data and numerics as shown, its figure's path)."""
    unstable = [u["row"] for u in reproduce.unstable_rows(t, study)]
    res = reproduce.reproduce_table(t, study, progress=progress, unstable=unstable)
    res["data"] = dict(source=study.record.source, input_interp_used=study.reading.why)
    return res, plots.table_chart(res, fig_path(f"table{t}"),
                                  title=f"Table {t}: govjax on this record vs the paper",
                                  period=period_text(study.record.start, study.duration_s))


def _spectrum_section(study: Study, fig_path, figs) -> tuple:
    """(dominant period [s], highest peaks) of the longest segment; its figure into ``figs``
    (or the reason there is none)."""
    try:
        sp = study.spectrum()
        seg = sp["segment"]
        figs["spectrum"] = plots.spectrum(
            sp["frequency_hz"], sp["amplitude_hz"], sp["dominant_period_s"],
            fig_path("spectrum"), title=study.record.source,
            period=period_text(seg["start"], seg["duration_s"])
            + (" (the longest segment)" if study.segmented else ""))
        return sp["dominant_period_s"], [dict(period_s=pk["period_s"],
                                              amplitude_mhz=pk["amplitude_hz"] * 1000,
                                              artefact=plots.artefact_period(pk["period_s"]))
                                         for pk in sp["peaks"]]
    except DataError as e:
        figs["spectrum_error"] = str(e)
        return None, []


def _trace_section(study: Study, fig_path, figs) -> dict:
    """The busiest hour traced with the default settings and with the floating dead zone;
    figures into ``figs``."""
    at = _busiest_hour(study)
    traces = {}
    if at is None:
        return traces
    for key, p, lab in (("trace_default", GovernorParams(), "default settings (Table 1)"),
                        ("trace_fdz", GovernorParams(floating_dead_zone=FDZ_SETTING),
                         "floating dead zone 2 x 0.01 % (Table 4)")):
        tr = study.trace(p, start_s=at, duration_s=3600.0)
        when = str(tr["start"]) if tr["start"] is not None else f"{at:.0f} s"
        figs[key] = plots.trace(tr, fig_path(key), title=f"{lab}; hour from {when} "
                                f"(largest frequency std); input {study.reading.used}",
                                start=study.record.start)
        yo = tr["y_open"]
        traces[key] = dict(label=lab, start=when, distance_pu=float(np.abs(np.diff(yo)).sum()),
                           gvo_std_pct=float(yo.std() * 100))
    return traces


def _contents(study: Study, fig_path, figs, charts, *, quick, progress, pareto, tables,
              recommend) -> Contents:
    """Every section's results, the figures drawn into ``figs`` (name -> path)."""
    t_begin = time.perf_counter()
    bar = _Progress(4 + len(tables), progress)
    full_summary = None
    if quick:
        full_summary = data_summary(study.record)
        if full_summary["span_s"] > QUICK_S:
            study = study.slice(0, QUICK_S)
    bar.step("data summary")
    summ = data_summary(study.record)
    bar.done()
    table_res = {}
    paper_study = study.with_numerics(threshold=reproduce.REPRODUCE_NUMERICS.threshold)
    for t in tables:
        bar.step(f"Table {t} ({len(study.segments)} segment(s), "
                 f"{study.duration_s / 3600:.1f} h)")
        table_res[t], figs[f"table{t}"] = _table_section(t, paper_study, progress, fig_path)
        bar.done()
    bar.step("spectrum")
    period, peaks = _spectrum_section(study, fig_path, figs)
    bar.done()
    bar.step("hour-long traces")
    traces = _trace_section(study, fig_path, figs)
    bar.done()
    bar.step("Pareto front, recommended setting, wear")
    front, note, best, wear, basis = _tuner_section(
        study, (quick, pareto, recommend, progress), fig_path, figs, charts)
    bar.done()
    bar.close()
    return Contents(summ, full_summary, table_res, period, peaks, traces, front, note, best,
                    wear, basis, quick, study.reading.why, paper_study.numerics,
                    time.perf_counter() - t_begin)


def build_report(study: Study, out_dir, *, fmt: str = "html", quick: bool = False,
                 progress: bool = False, pareto: Optional[str] = None, tables=(3, 4),
                 recommend: bool = True, command: str = "") -> dict:
    """Write the report of ``study`` (its record, reading, plant and numerics: the tables use
    them, the tuner its longest segment) into ``out_dir``. ``recommend``: run the tuner for the
    recommended setting; ``pareto``: a front's JSON file to show instead of tracing one;
    ``command``: the command line, printed in the header. Returns a dict with the files
    written, the summary, the tables, the recommended setting (JSON-serialisable)."""
    if fmt not in ("html", "md"):
        raise DataError(f"fmt={fmt!r}: use 'html' or 'md'")
    if not isinstance(study, Study):
        raise TypeError(f"build_report takes a govjax Study, got {type(study).__name__}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs: dict[str, str] = {}
    charts: dict[str, str] = {}
    with tempfile.TemporaryDirectory(prefix="govjax-report-") as tmp:
        def fig_path(name):  # embedded from a temporary folder, or PNG files beside report.md
            return str(Path(tmp) / f"{name}.png" if fmt == "html" else out / f"report_{name}.png")

        c = _contents(study, fig_path, figs, charts, quick=quick, progress=progress,
                      pareto=pareto, tables=tables, recommend=recommend)
        md = _markdown(study.record, c, figs, fmt, dict(command=command, plant=study.plant))
        path = out / f"report.{fmt}"
        path.write_text(html_page(md, figs, charts) if fmt == "html" else md)
    files = [str(path)] + ([] if fmt == "html" else [v for k, v in figs.items()
                                                      if not k.endswith("_error")])
    n_points = len(c.pareto["points"]) if c.pareto else 0
    return jsonable(dict(files=files, summary=c.summary, elapsed_s=c.elapsed_s, quick=quick,
                         input_interp_used=study.reading.why,
                         tables={str(k): dict(rows=v["rows"], findings=v["findings"])
                                 for k, v in c.tables.items()},
                         dominant_period_s=c.period, traces=c.traces,
                         pareto=dict(points=n_points, note=c.pareto_note),
                         recommended=c.recommended, wear=c.wear, basis=c.basis.text,
                         plant=plant_dict(study.plant)))


def _data_rows(rec, s, used) -> list:
    """(name, value) rows of the data summary table."""
    synthetic = rec.report.get("synthetic")
    return [("span", f"{s['span_s']:.0f} s ({s['span_s'] / 86400:.2f} days), from "
                     f"{s['start'] or 'time 0'}"),
            ("layout", str(s.get("format") or ("synthetic" if synthetic else "-"))),
            ("sampling", f"{s['sampling_s']:g} s"
             + (f", resampled to {s['resampled']['to_s']:g} s ({s['resampled']['method']})"
                if s.get("resampled") else "")),
            ("effective resolution", f"{cell(s['effective_resolution_s'], 'g')} s (median time "
                                     "between value changes)"),
            ("unit", f"{s['unit']} ({s['unit_how']}"
             + (f": {s['unit_why']}" if s.get("unit_why") else "") + ")"),
            ("time zone", str(s.get("time_zone") or ("none (synthetic)" if synthetic else "-"))),
            ("segments", f"{s['segments']} (gaps longer than the limit split the record; each "
                         "segment is simulated from steady state and the results summed)"),
            ("gaps", _gaps_text(s)),
            ("duplicates", _dup_text(s)),
            ("spikes", "-" if not s.get("spikes") else
             f"{s['spikes'].get('count', 0)} outside {s['spikes'].get('band_hz')} Hz, taken "
             "out"),
            ("50 Hz - mean", f"{s['mean_offset_hz'] * 1000:+.4f} mHz"),
            ("standard deviation", f"{s['std_hz'] * 1000:.2f} mHz"),
            ("outside 50 +- 100 mHz", f"{s['minutes_outside_49_9_50_1']:.1f} min (the Nordic "
                                     "frequency-quality indicator)"),
            ("dominant period (10-200 s)", f"{cell(s['dominant_period_s'], '.1f')} s"),
            ("input to the simulator", used)]


def _version() -> str:
    """govjax's version as installed (the package metadata)."""
    from importlib import metadata

    try:
        return metadata.version("govjax")
    except metadata.PackageNotFoundError:
        return "not installed (run from a source tree)"


def _markdown(rec, c: Contents, figs: dict, fmt: str, how: dict) -> str:
    """The report as Markdown; figures as ``@@name@@`` placeholders for the HTML page, or
    as the PNG files' names beside report.md; interactive charts as ``@@html:name@@``."""
    def img(key, alt):
        if key not in figs:
            return f"*({figs.get(key + '_error', 'figure not available')})*"
        return f"![{alt}]({os.path.basename(figs[key]) if fmt == 'md' else '@@' + key + '@@'})"

    s, full, nu = c.summary, c.full_summary, c.numerics
    L = ["# govjax report", "",
         f"Written {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M} UTC in "
         f"{c.elapsed_s:.0f} s" + (" (quick: the first day only)." if c.quick else "."), ""]
    L += sections.header(s, command=how["command"], version=_version(), numerics=nu,
                         used=c.used, plant=how["plant"], quick=c.quick, full=full)
    L += ["## 1. The data", ""]
    if c.quick and full is not None and full["span_s"] > QUICK_S:
        L += [f"The whole record spans {full['span_s'] / 86400:.2f} days in "
              f"{full['segments']} segment(s); this quick report uses its first day.", ""]
    L += ["| | |", "|---|---|"] + [f"| {a} | {b} |" for a, b in _data_rows(rec, s, c.used)] + [""]
    L += sections.recommended(c.recommended, c.basis.text, c.wear)
    L += ["## 3. Pareto front", ""]
    if c.pareto:
        L += [f"{len(c.pareto['points'])} points, {c.pareto_note}. Hover over a point for its "
              "settings, click it for its figures and FCR verdict; the paper's settings and the "
              "default are marked, the recommended setting is ringed.", "",
              "@@html:pareto@@" if fmt == "html" else img("pareto", "Pareto front"), ""]
        L += sections.front_points(c.pareto)
    else:
        L += [f"*Not shown: no point ({c.pareto_note}).*", ""]
    L += sections.wear_section(c.wear, c.basis.text, "@@html:wear@@" if fmt == "html" else
                               img("wear", "rainflow histograms"))
    L += _tables_md(c, rec, img)
    L += ["## 6. Spectrum", "", img("spectrum", "amplitude spectrum"), ""]
    if c.peaks:
        L += ["Highest peaks: " + ", ".join(
            f"{p['period_s']:.1f} s ({p['amplitude_mhz']:.2f} mHz"
            + (", possibly a sampling artefact of the publisher" if p["artefact"] else "") + ")"
            for p in c.peaks) + ".", ""]
    L += ["## 7. Hour-long traces", ""]
    if not c.traces:
        L += ["*(the record is shorter than an hour)*", ""]
    for key, tr in c.traces.items():
        L += [f"**{tr['label']}**, hour from {tr['start']}: GV moved "
              f"{tr['distance_pu']:.3f} strokes (std {tr['gvo_std_pct']:.3f} % of stroke).", "",
              img(key, tr["label"]), ""]
    return "\n".join(L) + "\n"


FORMULA_MIN_DAYS = 28.0
"""The paper's formula columns (its eq. (16) and (10)-(15) with the amplitudes of its month of
data) are shown only for a record at least this long [days]: on a shorter one they describe the
paper's data set, not the record."""


def _tables_md(c: Contents, rec, img) -> list:
    """Section 5: Tables 3 and 4 on the record, beside the paper."""
    nu = c.numerics
    formulas = c.summary["span_s"] >= FORMULA_MIN_DAYS * 86400
    L = ["## 5. Tables 3 and 4 against the paper", "",
         "Relative columns (% of the default row), as docs/model.md advises: the paper's month "
         "(Finland, December 2012) is not this record. Simulated in exact mode on the whole "
         f"record reported on, dt {nu.dt} s, GV opening counted at {nu.output_step} s, "
         f"threshold {nu.threshold} pu.", ""]
    if not formulas:
        L += [f"The paper's formula columns (eq. (16), (10)-(15)) are left out: they use the "
              f"amplitudes of the paper's month of data and do not apply to this "
              f"{c.summary['span_s'] / 86400:.2f}-day record.", ""]
    if not c.tables:
        L += ["*Not computed in this report.*", ""]
    for t, res in c.tables.items():
        L += [table_md(res, title=f"Table {t}", formulas=formulas), "",
              img(f"table{t}", f"Table {t}"), ""]
    return L


def _gaps_text(s) -> str:
    """The gaps within the period reported on (a quick report's first day: the reader lists
    those of the whole file)."""
    import pandas as pd

    gaps = s["gaps"]
    if s.get("start") and gaps:
        t0 = pd.Timestamp(s["start"])
        t1 = t0 + pd.Timedelta(seconds=s["span_s"])
        gaps = [g for g in gaps if g.get("start") is None or t0 <= pd.Timestamp(g["start"]) < t1]
    return f"{len(gaps)}" + ("" if not gaps else ": " + "; ".join(
        f"{g['start']} {g['length_s']:g} s ({g['action']})" for g in gaps[:8])
        + (" ..." if len(gaps) > 8 else ""))


def _dup_text(s):
    d = s.get("duplicates") or {}
    b = s.get("backwards") or {}
    return (f"{d.get('identical_dropped', 0)} identical dropped, {d.get('differing', 0)} "
            f"differing (rule {d.get('rule', 'refuse')}); times jumping back: "
            f"{b.get('count', 0)}")
