"""The one body of the scan (stacked or apart governors, ring delay buffers) over the static
cases that change its layout: against the independent plain loop, and its two arrangements
against each other."""

from dataclasses import replace

import numpy as np
import pytest

import govjax  # noqa: F401
import jax
from govjax import GovernorParams, GridParams, Mechanics, Numerics
from govjax.sim import engine as sm
from govjax.sim.drivers import simulate_traced

from helpers import random_frequency, simulate
from reference import simulate_reference


@pytest.fixture(scope="module")
def record():
    return random_frequency(900, seed=5)


CASES = [
    dict(),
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
]


def _reference(df, params=GovernorParams(), mech=Mechanics(), grid=GridParams(), reference=None,
               numerics=Numerics(), closed_loop=True):
    return simulate_reference(df, **params._asdict(), ty=mech.ty, by=mech.by, td=mech.td,
                              K=grid.k, Tw=grid.tw, M=grid.m, D=grid.d, tp=grid.tp,
                              reference=None if reference is None else reference._asdict(),
                              dt=numerics.dt, output_step=numerics.output_step,
                              interp=numerics.input_interp, threshold=numerics.threshold,
                              closed_loop=closed_loop)


@pytest.mark.parametrize("kw", CASES)
def test_every_layout_of_the_one_body_equals_the_plain_loop(record, kw):
    """The static cases that change the scan's layout (ring lengths, delay taps, buffers, the
    loops present, the reading), on 5 minutes, against the independent plain loop."""
    df = record[:301]
    nu = kw.get("numerics", Numerics())
    nu = nu if nu.input_interp in ("hold", "linear") else replace(nu, input_interp="linear")
    kw = dict(kw, numerics=nu)
    params = kw.pop("params", GovernorParams())
    got = simulate(df, params, **kw)
    ref = _reference(df, params, **kw)
    for k in ("distance_pu",) + (("freq_std_hz", "freq_mean_offset_hz")
                                  if kw.get("closed_loop", True) else ()):
        assert getattr(got, k) == pytest.approx(ref[k], rel=1e-9), k
    assert got.movements == ref["movements"]


@pytest.mark.parametrize("kw", [
    dict(mode="exact", temperature=0.0, params=GovernorParams(kp=3.0, floating_dead_zone=3e-4)),
    dict(mode="smooth", temperature=1e-6,
         params=GovernorParams(kp=2.0, dead_zone=1e-4, floating_dead_zone=2e-4, tf=1.0)),
    dict(mode="smooth", temperature=1e-5, closed_loop=False),
    dict(mode="smooth", temperature=1e-6, open_loop=False, numerics=Numerics(dt=0.04)),
])
def test_stacked_and_apart_governors_agree(record, kw):
    """The body's two arrangements of the governors (stacked into one vector step for one
    setting; apart, for a vmap over settings) give the same indicators."""
    nu = kw.get("numerics", Numerics(input_interp="linear"))
    nu = replace(nu, input_interp="linear")
    cfg = sm.make_config(1.0, nu, kw["mode"], kw.get("open_loop", True),
                         kw.get("closed_loop", True))
    p = kw.get("params", GovernorParams())
    a, b = (jax.jit(lambda q, st=st: simulate_traced(q, record, cfg, kw["temperature"],
                                                     chunk_intervals=300, stacked=st))(p)
            for st in (True, False))
    for k in ("distance_pu", "raw_distance_pu", "freq_std_hz", "freq_mean_offset_hz",
              "movements"):
        x, y = float(getattr(a, k)), float(getattr(b, k))
        if np.isnan(y):
            assert np.isnan(x)
        else:
            assert x == pytest.approx(y, rel=1e-12, abs=1e-15), k


def test_state_between_chunks_is_the_plain_layout(record):
    """Chunk boundaries hand over the oldest-first buffers: stacked and apart agree state by
    state, chunk by chunk."""
    cfg = sm.make_config(1.0, Numerics(dt=0.04, input_interp="linear"))
    ri = sm.run_inputs(GovernorParams(kp=2.0), cfg)
    nxt, valid = sm.chunk_record(record, 300)
    s_a = s_b = sm.initial_state(cfg, record[0], ri)
    for i in range(nxt.shape[0]):
        xs = (nxt[i], valid[i])
        s_a = sm.run_chunk(ri, cfg, s_a, xs, stacked=True)[0]
        s_b = sm.run_chunk(ri, cfg, s_b, xs, stacked=False)[0]
        for a, b in zip(jax.tree_util.tree_leaves(s_a), jax.tree_util.tree_leaves(s_b)):
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-12, atol=1e-18)


def test_flag_known_to_miscompile_is_warned_about(monkeypatch):
    from govjax import _xla

    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_copy_insertion_use_region_analysis=true")
    with pytest.warns(RuntimeWarning, match="miscompiled"):
        _xla.configure()
