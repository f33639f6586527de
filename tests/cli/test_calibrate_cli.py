"""``govjax calibrate``: JSON keys, the calibrated plant file read back by ``--plant``, the
figure, and one-line refusals (flat GVO, a frequency file as GVO, clocks that do not overlap)."""

import json

import numpy as np
import pandas as pd
import pytest

from govjax.cli.app import main
from govjax.model.plant import read_plant

from analysis.test_calibrate import HIDDEN, T0, make_logs, write_logs


def _run(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    return write_logs(tmp_path_factory.mktemp("logs"), 1500, gvo_start_s=120.0)


def test_calibrate_json_plant_file_and_plot(logs, tmp_path, capsys):
    gp, fp = logs
    out_toml, png = tmp_path / "unit.toml", tmp_path / "cal.png"
    rc, out, err = _run(capsys, ["calibrate", str(gp), "--data", str(fp), "--fit", "ty,by,td",
                                 "--settle", "120", "--starts", "2", "--iterations", "25",
                                 "--json", "--out", str(out_toml), "--plot", str(png)])
    assert rc == 0, err
    res = json.loads(out)
    for k in ("fitted", "ci95", "correlation", "rms_residual_pu", "rms_before_pu", "plant",
              "numerics", "cost", "notes"):
        assert k in res
    assert set(res["cost"]) >= {"simulations", "seconds"}
    assert res["correlation"]["names"] == ["ty", "by", "td"]
    # the GVO starts 120 s after the frequency: the governor settles on the frequency before
    assert res["data"]["simulation_start"].startswith("2024-03-01 08:00:00")
    assert res["data"]["fitted_from"].startswith("2024-03-01 08:02:00")
    fit = res["fitted"]
    assert fit["by"] == pytest.approx(HIDDEN["by"], rel=0.10)
    assert fit["ty"] + fit["td"] == pytest.approx(HIDDEN["ty"] + HIDDEN["td"], rel=0.05)
    assert res["plant"]["actuator"]["backlash_pu"] == pytest.approx(fit["by"])
    p = read_plant(out_toml)
    assert (p.actuator.ty, p.actuator.by, p.actuator.td) == pytest.approx(
        (fit["ty"], fit["by"], fit["td"]), rel=1e-12)
    assert png.stat().st_size > 10_000
    # the calibrated plant file is accepted by the other commands' --plant
    rc, out, err = _run(capsys, ["plant", "show", "--plant", str(out_toml), "--json"])
    assert rc == 0, err
    assert json.loads(out)["actuator"]["delay_s"] == pytest.approx(fit["td"])


def _one_line_error(capsys, argv, pattern):
    rc, out, err = _run(capsys, argv)
    assert rc == 2
    line = err.strip()
    assert "\n" not in line and pattern in line, line
    return line


def test_refuses_a_flat_gvo(tmp_path, capsys):
    hz, _ = make_logs(1200)
    fp, gp = tmp_path / "f.csv", tmp_path / "g.csv"
    pd.DataFrame({"time": (T0 + pd.to_timedelta(np.arange(hz.size), unit="s")).strftime(
        "%Y-%m-%dT%H:%M:%SZ"), "frequency_hz": hz}).to_csv(fp, index=False)
    t = T0 + pd.to_timedelta(np.arange(6000) * 0.2, unit="s")
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%M:%S.%fZ"), "gvo": 55.5}).to_csv(
        gp, index=False)
    _one_line_error(capsys, ["calibrate", str(gp), "--data", str(fp), "--settle", "120"],
                    "does not move")


def test_refuses_a_frequency_file_as_gvo(logs, capsys):
    _, fp = logs
    _one_line_error(capsys, ["calibrate", str(fp), "--data", str(fp)],
                    "looks like a frequency record")


def test_refuses_clocks_that_do_not_overlap(logs, tmp_path, capsys):
    gp, fp = logs
    d = pd.read_csv(gp)
    d["time"] = (pd.to_datetime(d["time"]) + pd.Timedelta(days=1)).dt.strftime(
        "%Y-%m-%dT%H:%M:%S.%fZ")
    late = tmp_path / "late.csv"
    d.to_csv(late, index=False)
    line = _one_line_error(capsys, ["calibrate", str(late), "--data", str(fp)],
                           "do not overlap")
    assert "2024-03-02" in line and "2024-03-01" in line


def test_refuses_an_unknown_fit_name(logs, capsys):
    gp, fp = logs
    _one_line_error(capsys, ["calibrate", str(gp), "--data", str(fp), "--fit", "ty,lag"],
                    "--fit")
