"""Startup of the command line: help without JAX, help as fast as importing numpy, the
parser's vocabularies equal to the library's, and the compilation cache's folder."""

import importlib
import os
import subprocess
import sys
import time

import pytest

from govjax import defaults
from govjax.cli.app import COMMANDS
from govjax.cli.cache import cache_dir

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HEAVY = ("jax", "jaxlib", "optax", "matplotlib", "pandas", "scipy")


def _env():
    return dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
                GOVJAX_CACHE_DIR="off")


def _best_of(argv, n=3) -> float:
    best = float("inf")
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run(argv, env=_env(), check=True, stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t)
    return best


def test_parser_builds_without_heavy_imports():
    code = ("import sys, govjax.cli.app as a; a.build_parser(); "
            f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], env=_env(), check=True,
                         capture_output=True, text=True).stdout.strip()
    assert out == "", f"building the parser imported {out}"


def _command_names():
    names = []
    for mod in COMMANDS:
        n = mod.__name__.rsplit(".", 1)[1]
        names.append({"data": ["data", "inspect"], "plant": ["plant", "show"]}.get(n, [n]))
    return names


def _help_ratios(commands):
    """--help time of each command over 'import numpy' (best of 3 each, side by side)."""
    numpy_s = _best_of([sys.executable, "-c", "import numpy"])
    slow = {}
    for words in commands:
        argv = [sys.executable, "-m", "govjax.cli", *words, "--help"]
        t = _best_of(argv)
        numpy_now = _best_of([sys.executable, "-c", "import numpy"])   # side by side
        ref = min(numpy_s, numpy_now)
        if t > 3 * ref:
            slow[" ".join(words) or "(none)"] = round(t / ref, 2)
    return numpy_s, slow


def test_help_costs_at_most_three_numpy_imports():
    """govjax --help and three commands' (the parser is one: every command's is built)."""
    numpy_s, slow = _help_ratios([[], ["simulate"], ["fcr"], ["data", "inspect"]])
    assert not slow, f"--help slower than 3x 'import numpy' ({numpy_s:.3f} s): {slow}"


@pytest.mark.slow
def test_help_of_every_command_costs_at_most_three_numpy_imports():
    numpy_s, slow = _help_ratios([[]] + _command_names())
    assert not slow, f"--help slower than 3x 'import numpy' ({numpy_s:.3f} s): {slow}"


def _parsed(*argv):
    from govjax.cli.app import build_parser

    return build_parser().parse_args(list(argv))


def test_parser_defaults_are_the_library_defaults():
    """What --help shows as a default is what the library itself defaults to: the parser reads
    every default from govjax.defaults, and the library's signatures use the same values."""
    import inspect

    from govjax.analysis.calibrate import FitOptions
    from govjax.analysis.pareto import pareto
    from govjax.analysis.tuning import DEFAULT_BOUNDS, Proxy, tune
    from govjax.data.readers import read_frequency
    from govjax.model.governor import GovernorParams, Mechanics
    from govjax.model.numerics import Numerics
    from govjax.sim.study import Study

    def default(fn, name):
        return inspect.signature(fn).parameters[name].default

    sim = _parsed("simulate")
    assert (sim.dt, sim.output_step) == (Numerics().dt, Numerics().output_step)
    assert sim.max_gap == default(read_frequency, "max_gap_s")
    assert sim.min_segment == default(Study, "min_segment_s")
    tn = _parsed("tune", "--max-freq-std", "default")
    assert tn.iterations == default(tune, "iterations")
    assert (tn.proxy_dt, float(tn.proxy_days)) == (Proxy().dt, Proxy().days)
    pa = _parsed("pareto")
    assert (pa.points, pa.iterations) == (default(pareto, "n_points"),
                                          default(pareto, "iterations"))
    cal = _parsed("calibrate", "g.csv")
    assert (cal.starts, cal.iterations) == (FitOptions().starts, FitOptions().iterations)
    fc = _parsed("fcr")
    assert fc.dt == Numerics().dt
    assert choices_of("tune", "--fcr") == tuple(sorted(__import__(
        "govjax.analysis.fcr", fromlist=["PRODUCTS"]).PRODUCTS))
    assert DEFAULT_BOUNDS is defaults.DEFAULT_BOUNDS
    assert GovernorParams()._asdict() == defaults.TABLE1_SETTINGS
    assert Mechanics()._asdict() == defaults.TABLE1_ACTUATOR


def choices_of(command, flag):
    from govjax.cli.app import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command").choices[command]
    return tuple(next(a for a in sub._actions if flag in a.option_strings).choices)


def test_cache_folder_from_the_environment(tmp_path):
    assert cache_dir({"GOVJAX_CACHE_DIR": str(tmp_path)}) == str(tmp_path)
    for off in ("off", "", "OFF", "none"):
        assert cache_dir({"GOVJAX_CACHE_DIR": off}) is None
    assert cache_dir({"XDG_CACHE_HOME": "/x/cache"}) == os.path.join("/x/cache", "govjax", "jax")
    home = os.path.join(os.path.expanduser("~"), ".cache", "govjax", "jax")
    assert cache_dir({}) == home


@pytest.mark.slow
def test_cache_is_written_where_the_variable_says(tmp_path, capsys):
    """A simulating command run in a fresh process fills the folder GOVJAX_CACHE_DIR names,
    and --no-cache leaves another folder empty."""
    import pandas as pd

    csv = tmp_path / "f.csv"
    t = pd.date_range("2020-01-01", periods=121, freq="1s", tz="UTC")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%d %H:%M:%S"),
                  "frequency_hz": 50 + 0.02 * ((t.second % 20) - 10) / 10}).to_csv(csv, index=False)
    argv = [sys.executable, "-m", "govjax.cli", "simulate", "--data", str(csv), "--dt", "0.05",
            "--json"]
    on, off = tmp_path / "cache", tmp_path / "unused"
    subprocess.run(argv, env=dict(_env(), GOVJAX_CACHE_DIR=str(on)), check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run(argv + ["--no-cache"], env=dict(_env(), GOVJAX_CACHE_DIR=str(off)),
                   check=True, stdout=subprocess.DEVNULL)
    assert on.is_dir() and any(on.iterdir())
    assert not off.exists() or not any(off.iterdir())
