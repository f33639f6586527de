"""govjax report (quick) and govjax data inspect, through the command line."""

import base64
import json
import re
import struct

import numpy as np
import pandas as pd
import pytest

from govjax import cli
from govjax.data import synthetic_nordic

T0 = pd.Timestamp("2015-03-01", tz="UTC")


@pytest.fixture(scope="module")
def gap_csv(tmp_path_factory):
    """Three hours at 1 s with a 10-minute hole (two segments)."""
    hz = synthetic_nordic(days=0.15, seed=5).hz[:10800]
    t = pd.date_range(T0, periods=hz.size, freq="1s")
    keep = np.r_[0:5000, 5600:hz.size]
    p = tmp_path_factory.mktemp("rep") / "f.csv"
    p.write_text("time_utc,frequency_hz\n" + "".join(
        f"{a:%Y-%m-%d %H:%M:%S},{b:.4f}\n" for a, b in zip(t[keep], hz[keep])))
    return p


@pytest.fixture
def kept_figures(monkeypatch):
    """Figures stay open (pyplot.close does nothing) so that a test can read back what they
    draw; returns a function listing them. They are closed afterwards."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    close = plt.close
    monkeypatch.setattr(plt, "close", lambda *a, **k: None)
    yield lambda: [plt.figure(n) for n in plt.get_fignums()]
    close("all")


def _png_size(data_uri: str) -> tuple:
    """(width, height) in pixels of a base64 PNG data URI, from its IHDR chunk."""
    png = base64.b64decode(data_uri.split(",", 1)[1])
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR"
    return struct.unpack(">II", png[16:24])


def _titled(figs, start):
    """The one figure whose suptitle or first axes' title starts with ``start``."""
    got = [f for f in figs if (f._suptitle is not None and f._suptitle.get_text().startswith(start))
           or f.axes[0].get_title().startswith(start)]
    assert len(got) == 1, [f.axes[0].get_title() for f in figs]
    return got[0]


def test_report_html_is_one_self_contained_page(gap_csv, tmp_path, capsys, kept_figures):
    out = tmp_path / "r"
    pareto = tmp_path / "front.json"
    pareto.write_text(json.dumps({"front": [dict(distance_pu=d, freq_std_hz=s, label=lab)
                                            for d, s, lab in ((10, 0.05, "a"), (8, 0.052, "b"),
                                                              (5, 0.06, "c"))]}))
    assert cli.main(["report", "--data", str(gap_csv), "--out", str(out), "--quick",
                     "--pareto", str(pareto), "--no-tune", "--json", "--no-progress"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["files"] == [str(out / "report.html")]
    assert sorted(p.name for p in out.iterdir()) == ["report.html"]
    page = (out / "report.html").read_text()
    for head in ("1. The data", "2. Recommended setting", "3. Pareto front", "4. Wear",
                 "5. Tables 3 and 4", "6. Spectrum", "7. Hour-long traces"):
        assert head in page
    imgs = re.findall(r"<img [^>]*src=[\"']([^\"']+)[\"']", page)
    assert len(imgs) == 7 and all(s.startswith("data:image/png;base64,") for s in imgs)
    # the Pareto front's static picture (13 x 6.5 in at 120 dpi); the wear histograms
    # (13 x 4.6 in), Tables 3 and 4 (13 x 8 in), spectrum (13 x 4.8 in), two traces (11 x 8 in)
    # at 110 dpi
    assert [_png_size(s) for s in imgs] == [(1560, 780), (1430, 506), (1430, 880), (1430, 880),
                                            (1430, 528), (1210, 880), (1210, 880)]
    # nothing outside the inline scripts (plotly.js) names a web address
    assert "http" not in re.sub(r"<script>.*?</script>", "", page, flags=re.S)
    # the header: the command line that made it and the period
    assert "govjax report --out" in page and "--quick" in page and "2015-03-01 00:00" in page
    # a 3-hour record: the paper's formula columns (its month's amplitudes) are left out
    assert "D_y-2 (16)" not in page and "do not apply to this 0.12-day record" in page
    assert "segments" in page and "(split)" in page
    assert res["summary"]["segments"] == 2 and res["pareto"]["points"] == 3
    assert set(res["tables"]) == {"3", "4"}
    _figures_draw_the_results(kept_figures(), res)


def _figures_draw_the_results(figs, res):
    """The report's figures drawn from its results: read back from their artists."""
    assert len(figs) == 7
    # the front of the JSON file, joined in order of distance and labelled with its labels
    ax = _titled(figs, "Pareto front").axes[0]
    assert ax.lines[0].get_xydata().ravel().tolist() == pytest.approx([5, 60, 8, 52, 10, 50])
    assert sorted(t.get_text() for t in ax.texts) == ["a", "b", "c"]
    # Table 3: simulated and printed distance (% of the default row), bar by bar
    rows = res["tables"]["3"]["rows"]
    bars = [b.get_y() + b.get_height() for b in _titled(figs, "Table 3").axes[0].patches]
    assert bars == pytest.approx([r["sim_pct"]["distance_pu"] for r in rows]
                                 + [r["paper"]["distance_pct"] for r in rows])
    # the hour-long trace: its GVO line is the GVO whose std the JSON reports
    tr = res["traces"]["trace_default"]
    gvo = _titled(figs, tr["label"]).axes[1].lines[1].get_ydata()
    assert len(gvo) >= 3600 and np.std(gvo) == pytest.approx(tr["gvo_std_pct"], rel=1e-9)
    # the wear histogram: one bar per bin from the first to the last non-empty one, the counts
    counts = res["wear"]["default"]["gvo"]["range_histogram"]["counts"]
    used = [k for k, c in enumerate(counts) if c]
    bars = [b.get_height() for b in _titled(figs, "Rainflow cycle ranges").axes[0].patches]
    assert bars == counts[used[0]:used[-1] + 1]
    # the spectrum marks the dominant period
    spec = _titled(figs, "Single-sided amplitude spectrum").axes[1]
    assert spec.texts[0].get_text().startswith(f"dominant {res['dominant_period_s']:.1f} s")


def test_report_markdown_with_pngs_on_the_synthetic_record(tmp_path, capsys):
    out = tmp_path / "m"
    assert cli.main(["report", "--days", "0.1", "--quick", "--out", str(out), "--format-out",
                     "md", "--no-tune", "--no-progress"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert "report.md" in names and "report_table3.png" in names and \
        "report_trace_fdz.png" in names
    md = (out / "report.md").read_text()
    assert "![Table 4](report_table4.png)" in md
    assert "synthetic" in md and "--no-tune" in md
    assert "the tuner was left out (--no-tune)" in md


def test_report_with_the_tuner_states_its_basis(tmp_path, capsys):
    """The quick report traces a front and recommends a setting on a stated proxy (43 minutes
    of the synthetic record: about half a minute on 2 cores)."""
    out = tmp_path / "t"
    assert cli.main(["report", "--days", "0.03", "--quick", "--out", str(out), "--format-out",
                     "md", "--json", "--no-progress"]) == 0
    res = json.loads(capsys.readouterr().out)
    md = (out / "report.md").read_text()
    basis = "a proxy of the record: 0.7 h from time 0, dt 0.05 s"
    assert f"traced by the tuner on {basis}" in md and f"computed on {basis}" in md
    rec = res["recommended"]
    # the recommended setting keeps the default's std (the tuner's bound) and is FCR-checked
    assert rec["freq_std_hz"] <= rec["default"]["freq_std_hz"] * (1 + 1e-9)
    assert f"| {rec['default']['distance_pu']:.3f} | {rec['distance_pu']:.3f} |" in md
    assert {r["basis"] for r in rec["fcr"]["requirements"]} == {"simulated", "linear"}
    assert "FCR-N checks of the recommended setting" in md


def test_data_inspect_json_keys(gap_csv, capsys):
    assert cli.main(["data", "inspect", str(gap_csv), "--max-gap", "120", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for k in ("span_s", "sampling_s", "effective_resolution_s", "gaps", "mean_offset_hz",
              "std_hz", "minutes_outside_49_9_50_1", "dominant_period_s", "unit"):
        assert k in s
    assert s["span_s"] == 10800 and s["segments"] == 2
    assert s["gaps"] == [dict(start=str(T0 + pd.Timedelta(seconds=5000)), length_s=600.0,
                              action="split")]
    assert s["unit"] == "hz" and s["unit_how"] == "detected"
    assert cli.main(["data", "inspect", str(gap_csv), "--unit", "hz"]) == 0
    text = capsys.readouterr().out
    assert "unit: hz (given)" in text and "(split)" in text
    # Hz values given as a deviation in mHz would read as a near-perfect 50 Hz: refused
    assert cli.main(["data", "inspect", str(gap_csv), "--unit", "mhz-deviation"]) == 2
    assert "absolute frequency in Hz" in capsys.readouterr().err
    assert cli.main(["data", "inspect", str(gap_csv), "--unit", "hz-deviation"]) == 2
    assert "plausible band" in capsys.readouterr().err


def test_column_and_unit_on_simulate(tmp_path, capsys):
    hz = synthetic_nordic(days=0.02).hz
    t = pd.date_range(T0, periods=hz.size, freq="1s")
    p = tmp_path / "wide.csv"
    p.write_text("time,fi_mhz,se_mhz\n" + "".join(
        f"{a:%Y-%m-%d %H:%M:%S},{(b - 50) * 1000:.2f},{(b - 50) * 900:.2f}\n"
        for a, b in zip(t, hz)))
    assert cli.main(["simulate", "--data", str(p), "--column", "fi_mhz", "--unit",
                     "mhz-deviation", "--json", "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["data"]["report"]["columns"]["frequency"] == "fi_mhz"
    assert out["data"]["report"]["unit"] == {"unit": "mhz-deviation", "how": "given"}
    assert cli.main(["simulate", "--data", str(p), "--no-progress"]) == 2
    assert "--column" in capsys.readouterr().err
