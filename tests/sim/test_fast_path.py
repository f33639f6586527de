"""The fast path of the scan (stacked governors, ring delay buffers) against the
plain arrangement of the same steps, over the static cases that change its layout."""

from dataclasses import replace

import numpy as np
import pytest

import govjax  # noqa: F401
import jax
from govjax import GovernorParams, GridParams, Mechanics, Numerics
from govjax.sim import engine as sm
from govjax.sim import drivers as drv

from helpers import random_frequency


@pytest.fixture(scope="module")
def record():
    return random_frequency(900, seed=5)


def _both(monkeypatch, df, **kw):
    fast = drv.simulate(df, **kw)
    make = drv.make_config
    monkeypatch.setattr(drv, "make_config", lambda *a, **k: replace(make(*a, **k), fast=False))
    plain = drv.simulate(df, **kw)
    monkeypatch.undo()
    return fast, plain


@pytest.mark.parametrize("kw", [
    dict(),
    dict(open_loop=False),
    dict(closed_loop=False),
    dict(params=GovernorParams(kp=3.0, floating_dead_zone=0.0003, tf=1.0),
         numerics=Numerics(input_interp="hold", threshold=1e-4)),
    dict(params=GovernorParams(dead_zone=1e-4), numerics=Numerics(dt=0.04)),  # ring of 3, 25 steps
    dict(mech=Mechanics(td=0.004)),                                          # no whole-step delay
    dict(mech=Mechanics(td=0.02), numerics=Numerics(output_step=0.1)),       # delay of 2 steps
    dict(mech=Mechanics(td=0.0)),                                            # no delay at all
    dict(mech=Mechanics(td=1.0)),                                    # the buffer's largest delay
    dict(mech=Mechanics(ty=0.6, by=0.002, td=0.456), grid=GridParams(k=0.7, tw=2.2, m=6.0,
                                                                      d=1.1, tp=0.3),
         reference=GovernorParams(kp=2.0, ki=0.3, bp=0.06, tf=0.5, dead_zone=1e-4)),
    dict(mech=Mechanics(td=2.5), numerics=Numerics(max_delay=3.0)),          # a longer buffer
    dict(mode="smooth", temperature=1e-6,
         params=GovernorParams(kp=2.0, dead_zone=1e-4, floating_dead_zone=2e-4, tf=1.0)),
    dict(mode="smooth", temperature=1e-5, closed_loop=False),
    dict(mode="smooth", temperature=1e-6, open_loop=False, numerics=Numerics(dt=0.04)),
])
def test_fast_path_equals_plain_arrangement(monkeypatch, record, kw):
    fast, plain = _both(monkeypatch, record, **kw)
    for k in ("distance_pu", "raw_distance_pu", "freq_std_hz", "freq_mean_offset_hz"):
        a, b = getattr(fast, k), getattr(plain, k)
        if np.isnan(b):
            assert np.isnan(a)
        else:
            assert a == pytest.approx(b, rel=1e-12, abs=1e-15), k
    if np.isnan(plain.movements):
        assert np.isnan(fast.movements)
    elif kw.get("mode") == "smooth":     # the smooth count is a real number
        assert fast.movements == pytest.approx(plain.movements, rel=1e-12)
    else:
        assert fast.movements == plain.movements


@pytest.mark.parametrize("batched", [False, True])
def test_state_between_chunks_is_the_plain_layout(record, batched):
    """Chunk boundaries hand over the oldest-first buffers: the states agree chunk by chunk."""
    cfg = sm.make_config(1.0, Numerics(dt=0.04))
    plain_cfg = replace(cfg, fast=False)
    assert sm._body(cfg) is not sm._interval and sm._body(plain_cfg) is sm._interval
    ri = sm.run_inputs(GovernorParams(kp=2.0), cfg)
    nxt, valid = sm.chunk_record(record, 300)
    s_fast = sm.initial_state(cfg, record[0], GridParams())
    s_plain = s_fast
    run = sm.run_chunk_batched if batched else sm.run_chunk
    for i in range(nxt.shape[0]):
        xs = (nxt[i], valid[i])
        s_fast = run(ri, cfg, s_fast, xs)
        s_plain = sm.run_chunk(ri, plain_cfg, s_plain, xs)
        for a, b in zip(jax.tree_util.tree_leaves(s_fast), jax.tree_util.tree_leaves(s_plain)):
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-12, atol=1e-18)


def test_flag_known_to_miscompile_is_warned_about(monkeypatch):
    from govjax import _xla

    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_copy_insertion_use_region_analysis=true")
    with pytest.warns(RuntimeWarning, match="miscompiled"):
        _xla.configure()
