"""A month of Fingrid 0.1 s data (26.8 million rows) is read within 2 GiB and a minute.

Slow (writes ~0.8 GB of daily CSV files first): deselected by default, run with
``pytest -m slow tests/test_month_benchmark.py``. Measured (2 shared cores, load ~5):
read 22.8 s, peak RSS 1.11 GiB (folder); 23.1 s, 1.12 GiB (zip).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
@pytest.mark.parametrize("as_zip", [False, True])
def test_month_of_tenth_seconds_within_two_gib_and_a_minute(tmp_path, as_zip):
    cmd = [sys.executable, str(REPO / "benchmarks" / "read_month.py"), "--dir",
           str(tmp_path / "2015-10")] + (["--zip"] if as_zip else [])
    out = subprocess.run(cmd, env=dict(os.environ, PYTHONPATH=str(REPO)), check=True,
                         capture_output=True, text=True).stdout
    res = json.loads(out.strip().splitlines()[-1])
    assert res["rows"] == 26_820_000 and res["samples"] == 2_682_000
    assert res["segments"] == 1 and res["gaps"] == 0 and res["repeated_hours"] == 1
    assert res["peak_rss_mib"] < 2048, res
    assert res["read_s"] < 60, res
