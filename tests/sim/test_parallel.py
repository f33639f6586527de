"""Time-parallel runs against the sequential scan; sharded runs against unsharded ones."""

import json
import os
import subprocess
import sys
import textwrap

import pytest

from govjax import GovernorParams, Numerics
from govjax.sim.parallel import chunk_layout, simulate_time_parallel

from helpers import random_frequency, simulate

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def record():
    return random_frequency(3 * 3600, seed=4)


def test_one_chunk_is_the_sequential_run(record):
    x = record[:1801]
    a = simulate(x, GovernorParams(kp=2.0))
    b = simulate_time_parallel(x, GovernorParams(kp=2.0), n_chunks=1, warmup_s=100)
    for k in ("distance_pu", "freq_std_hz", "freq_mean_offset_hz", "measured_std_hz"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-12), k
    assert b.movements == a.movements


@pytest.mark.parametrize("params", [GovernorParams(), GovernorParams(kp=3.0, ki=10 / 12),
                                    GovernorParams(floating_dead_zone=0.0002)])
def test_stitched_chunks_match_the_sequential_run(record, params):
    a = simulate(record, params)
    b = simulate_time_parallel(record, params, n_chunks=6, warmup_s=1200)
    assert b.distance_pu == pytest.approx(a.distance_pu, rel=1e-6)
    assert b.freq_std_hz == pytest.approx(a.freq_std_hz, rel=1e-6)
    assert abs(b.freq_mean_offset_hz - a.freq_mean_offset_hz) < 1e-8
    assert abs(b.movements - a.movements) <= 2
    assert b.measured_std_hz == pytest.approx(a.measured_std_hz, rel=1e-12)


def test_threshold_and_hold_input(record):
    num = Numerics(input_interp="hold", threshold=1e-4)
    a = simulate(record, numerics=num, closed_loop=False)
    b = simulate_time_parallel(record, numerics=num, closed_loop=False, n_chunks=5,
                               warmup_s=1200)
    assert b.distance_pu == pytest.approx(a.distance_pu, rel=1e-6)
    assert abs(b.movements - a.movements) <= 2


def test_chunk_layout_has_no_empty_chunk():
    for n, k in [(5, 4), (10, 4), (604799, 64), (3, 10)]:
        kk, ln = chunk_layout(n, k)
        assert (kk - 1) * ln < n <= kk * ln and kk <= k


SHARDED = textwrap.dedent("""
    import json, sys
    import numpy as np
    import govjax, jax
    from govjax import GovernorParams as P
    from govjax.sim.batch import simulate_batch
    from govjax.sim.parallel import simulate_time_parallel
    assert len(jax.devices()) == 2, jax.devices()
    rng = np.random.default_rng(0)
    t = np.arange(1801.0)
    x = 0.0004 * np.sin(2 * np.pi * t / 60) + 0.0002 * np.cumsum(rng.standard_normal(t.size)) / 30
    x = x / max(1.0, np.abs(x).max() / 0.005)
    sets = [P(kp=1 + 0.5 * i, floating_dead_zone=1e-4 * (i % 3)) for i in range(5)]
    out = {}
    for name, devs in (("sharded", None), ("single", jax.devices()[:1])):
        r = simulate_batch(x, sets, batch_size=4, devices=devs)
        t = simulate_time_parallel(x, P(kp=2.0), n_chunks=3, warmup_s=300, devices=devs)
        out[name] = dict(batch={k: np.asarray(getattr(r, k)).tolist() for k in
                                ("distance_pu", "movements", "freq_std_hz")},
                         time={k: float(getattr(t, k)) for k in
                               ("distance_pu", "movements", "freq_std_hz")})
    print("RESULT" + json.dumps(out))
""")


def test_sharded_over_two_devices_equals_unsharded():
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=2",
               PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, "-c", SHARDED], env=env, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT")][-1]
    out = json.loads(line[len("RESULT"):])
    # the counts agree exactly; the real indicators to the last bits (XLA may order the sums
    # of the sharded program differently, the plant's constants being inputs of both)
    for part in ("batch", "time"):
        for k, v in out["single"][part].items():
            assert out["sharded"][part][k] == (v if k == "movements" else pytest.approx(
                v, rel=1e-13)), (part, k)
