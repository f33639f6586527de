"""README.md's figures come from experiments/results/ through experiments/make_results.py.

Every block between ``<!-- results:NAME -->`` markers must be what the committed result files
render to (nobody edits a figure by hand), every renderer must have its block, and the script
itself must run end to end on two hours of the measured week.
"""

import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _make_results():
    spec = importlib.util.spec_from_file_location("make_results",
                                                  ROOT / "experiments" / "make_results.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MR = _make_results()


def test_readme_blocks_are_what_the_result_files_render_to():
    blocks = MR.readme_blocks((ROOT / "README.md").read_text())
    assert set(blocks) == set(MR.RENDERERS), (
        "README.md's result blocks and make_results.RENDERERS differ: "
        f"{sorted(set(blocks) ^ set(MR.RENDERERS))}")
    for name, body in blocks.items():
        assert body == MR.render(name), (
            f"README.md's block {name!r} is not what experiments/results/ renders to: run "
            "`python experiments/make_results.py --render-only` (or regenerate the results)")


def test_every_committed_result_is_finite_json():
    files = sorted((ROOT / "experiments" / "results").glob("*.json"))
    assert files
    for f in files:
        data = json.loads(f.read_text())        # json's own reader refuses NaN only on request

        def walk(v, where):
            if isinstance(v, float):
                assert math.isfinite(v), f"{f.name}: {where} is {v}"
            elif isinstance(v, dict):
                for k, x in v.items():
                    walk(x, f"{where}.{k}")
            elif isinstance(v, list):
                for i, x in enumerate(v):
                    walk(x, f"{where}[{i}]")
        walk(data, "$")


def test_block_marker_parsing_round_trips(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("intro\n<!-- results:table4 -->\nstale text\n<!-- /results:table4 -->\n"
                      "outro\n")
    assert MR.render_readme(readme=readme) == ["table4"]
    text = readme.read_text()
    assert "stale text" not in text and text.startswith("intro\n") and text.endswith("outro\n")
    assert MR.readme_blocks(text) == {"table4": MR.render("table4")}


def test_make_results_runs_quick(tmp_path, shared_week_path):
    out = tmp_path / "results"
    readme_before = (ROOT / "README.md").read_text()
    proc = subprocess.run([sys.executable, str(ROOT / "experiments" / "make_results.py"),
                           "--quick", str(out)], capture_output=True, text=True, timeout=900,
                          env={**os.environ, "GOVJAX_CACHE_DIR": "off"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (ROOT / "README.md").read_text() == readme_before, "--quick must not touch README.md"
    for name in MR.RENDERERS:
        assert MR.render(name, out)               # renders from what the quick run wrote
    res = json.loads((out / "table3_change-point.json").read_text())
    assert res["data"]["duration_s"] == pytest.approx(2 * 3600 - 1, abs=1)
