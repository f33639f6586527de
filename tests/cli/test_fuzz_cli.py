"""A fuzz test of the command line: option values and small generated files (a few minutes
of frequency, some with gaps, NaN or text) give no traceback, an exit status of 0, 2 or 3,
and finite results in --json when the status is 0."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from govjax.cli import main

NUMBERS = st.one_of(st.sampled_from(["0", "-1", "nan", "inf", "1e9", "abc", "0.5", "2"]),
                    st.floats(-10, 10, allow_nan=False).map(lambda v: f"{v:g}"))
OPTIONS = st.fixed_dictionaries({}, optional={
    "--kp": NUMBERS, "--ki": NUMBERS, "--bp": st.sampled_from(["0.04", "0", "-0.1", "nan"]),
    "--tf": NUMBERS, "--dead-zone": st.sampled_from(["0", "0.0001", "-1", "5"]),
    "--floating-dead-zone": st.sampled_from(["0", "0.0002", "-0.1"]),
    "--dt": st.sampled_from(["0.05", "0", "-0.01", "0.3", "nan"]),
    "--output-step": st.sampled_from(["0.2", "0", "0.07", "-1"]),
    "--threshold": st.sampled_from(["0", "1e-4", "-1", "nan"]),
    "--input-interp": st.sampled_from(["auto", "hold", "linear", "change-point"]),
    "--td": st.sampled_from(["0.097", "0", "-1", "1e6"]),
    "--ty": st.sampled_from(["0.25", "0", "100"]),
    "--max-gap": st.sampled_from(["300", "0", "-5", "5"]),
})
FILES = st.fixed_dictionaries({
    "seconds": st.integers(0, 240),
    "gap": st.sampled_from([None, (20, 40), (10, 200)]),
    "bad": st.sampled_from([None, "nan", "text", "constant"]),
    "std": st.sampled_from([0.0, 0.02, 0.2]),
})


def _write(path, spec):
    n = spec["seconds"]
    rng = np.random.default_rng(n)
    f = 50 + spec["std"] * rng.standard_normal(n)
    vals = [f"{v:.4f}" for v in f]
    if spec["bad"] == "nan" and n > 5:
        vals[3] = "nan"
    if spec["bad"] == "text" and n > 5:
        vals[4] = "n/a"
    if spec["bad"] == "constant":
        vals = ["50.000"] * n
    t = pd.date_range("2015-01-01", periods=n, freq="1s", tz="UTC")
    keep = np.ones(n, bool)
    if spec["gap"]:
        keep[spec["gap"][0]:spec["gap"][1]] = False
    pd.DataFrame({"time_utc": t[keep].strftime("%Y-%m-%dT%H:%M:%SZ"),
                  "frequency_hz": np.array(vals, dtype=object)[keep]}).to_csv(path, index=False)


def _finite(x):
    if isinstance(x, dict):
        return all(_finite(v) for k, v in x.items() if k not in ("data", "plant"))
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    return not isinstance(x, float) or math.isfinite(x)


def _check(capsys, tmp_path, spec, opts, command="simulate"):
    path = tmp_path / "f.csv"
    _write(path, spec)
    argv = [command, "--data", str(path), "--json", "--no-progress"]
    for k, v in opts.items():
        argv.append(f"{k}={v}")
    try:
        rc = main(argv)
    except SystemExit as e:               # argparse: a value it cannot parse
        rc = e.code
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    assert rc in (0, 2, 3), (argv, rc, err)
    if rc == 0:
        res = json.loads(out)
        keys = (("distance_pu", "movements", "freq_std_hz", "freq_mean_offset_hz", "duration_s")
                if command == "simulate" else ("window", "settings"))
        assert all(res[k] is not None for k in keys), (argv, res)
        assert _finite({k: res[k] for k in keys}), (argv, res)
    else:
        assert err.strip(), argv


FAST = settings(max_examples=25, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@FAST
@given(spec=FILES, opts=OPTIONS)
def test_fuzz_simulate(capsys, tmp_path, spec, opts):
    _check(capsys, tmp_path, spec, opts)


@pytest.mark.slow
@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(spec=FILES, opts=OPTIONS, command=st.sampled_from(["simulate", "trace"]))
def test_fuzz_simulate_and_trace_more(capsys, tmp_path, spec, opts, command):
    _check(capsys, tmp_path, spec, opts, command)
