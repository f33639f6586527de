"""govjax report (quick) and govjax data inspect, through the command line."""

import json
import re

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


def test_report_html_is_one_self_contained_page(gap_csv, tmp_path, capsys):
    out = tmp_path / "r"
    pareto = tmp_path / "front.json"
    pareto.write_text(json.dumps({"front": [dict(distance_pu=d, freq_std_hz=s, label=lab)
                                            for d, s, lab in ((10, 0.05, "a"), (8, 0.052, "b"),
                                                              (5, 0.06, "c"))]}))
    assert cli.main(["report", "--data", str(gap_csv), "--out", str(out), "--quick",
                     "--pareto", str(pareto), "--json", "--no-progress"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["files"] == [str(out / "report.html")]
    assert sorted(p.name for p in out.iterdir()) == ["report.html"]
    page = (out / "report.html").read_text()
    for head in ("1. The data", "2. Tables 3 and 4", "3. Spectrum", "4. Hour-long traces",
                 "5. Pareto front"):
        assert head in page
    imgs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert len(imgs) == 6 and all(s.startswith("data:image/png;base64,") for s in imgs)
    assert "http" not in page.replace("http-equiv", "")
    assert "segments" in page and "(split)" in page
    assert res["summary"]["segments"] == 2 and res["pareto"]["points"] == 3
    assert set(res["tables"]) == {"3", "4"}


def test_report_markdown_with_pngs_on_the_synthetic_record(tmp_path, capsys):
    out = tmp_path / "m"
    assert cli.main(["report", "--days", "0.1", "--quick", "--out", str(out), "--format-out",
                     "md", "--no-progress"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert "report.md" in names and "report_table3.png" in names and \
        "report_trace_fdz.png" in names
    md = (out / "report.md").read_text()
    assert "![Table 4](report_table4.png)" in md
    # the tuner is installed: the report traces a (quick) front itself
    assert "no tuner" not in md and "the tuner's front of this record" in md
    assert "synthetic" in md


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
    assert cli.main(["data", "inspect", str(gap_csv), "--unit", "mhz-deviation"]) == 0
    assert "warning: unit given as 'mhz-deviation', but the values look like 'hz'" in \
        capsys.readouterr().out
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
