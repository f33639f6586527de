"""Batched settings (govjax.batch) against the sequential scan, setting by setting."""

import jax
import numpy as np
import pytest

from govjax import GovernorParams, Numerics
from govjax.model.plant import PlantConstants
from govjax.sim import batch as bt
from govjax.sim import engine as sm

from helpers import random_frequency, simulate

SETTINGS = [
    GovernorParams(),
    GovernorParams(kp=3.0, ki=10 / 12),
    GovernorParams(floating_dead_zone=0.0002),
    GovernorParams(dead_zone=0.0001, tf=2.0),
    GovernorParams(kp=0.5, bp=0.06, tf=0.5),
]
FIELDS = ("distance_pu", "raw_distance_pu", "freq_mean_offset_hz", "freq_std_hz",
          "measured_std_hz")


@pytest.fixture(scope="module")
def record():
    return random_frequency(1200, seed=3)


def _check(r, df, settings, **kw):
    for i, p in enumerate(settings):
        a = simulate(df, p, **kw)
        for k in FIELDS:
            want = getattr(a, k)
            if np.isnan(want):
                assert np.isnan(getattr(r, k)[i]), k
            else:
                assert getattr(r, k)[i] == pytest.approx(want, rel=1e-12, abs=1e-16), (i, k)
        if np.isnan(a.movements):
            continue
        if kw.get("mode") == "smooth":
            # a real number: the smooth sign is dy / (0.01 T), so a rounding of 1e-18 pu in a
            # GVO step (the batch adds in another order) moves it by 1e-10 at T = 1e-6
            assert r.movements[i] == pytest.approx(a.movements, rel=1e-10), i
        else:
            assert r.movements[i] == a.movements, i


@pytest.mark.parametrize("kw", [
    dict(),
    dict(numerics=Numerics(input_interp="hold", threshold=1e-4)),
    dict(open_loop=False),
    dict(closed_loop=False),
])
def test_batch_equals_simulate_setting_by_setting(record, kw):
    r = bt.simulate_batch(record, SETTINGS, batch_size=2, **kw)   # 3 batches, last padded
    assert r.distance_pu.shape == (len(SETTINGS),)
    _check(r, record, SETTINGS, **kw)


def test_smooth_mode_batch_equals_simulate(record):
    kw = dict(mode="smooth", temperature=1e-6)
    r = bt.simulate_batch(record[:301], SETTINGS[:3], **kw)
    _check(r, record[:301], SETTINGS[:3], **kw)


def test_settings_forms_agree(record):
    rows = [p._asdict() for p in SETTINGS[:3]]
    stacked = bt.stack_settings(SETTINGS[:3])
    cols = {"kp": [1.0, 3.0, 1.0], "ki": [5 / 12, 10 / 12, 5 / 12],
            "floating_dead_zone": [0.0, 0.0, 0.0002]}
    x = record[:301]
    ref = bt.simulate_batch(x, SETTINGS[:3]).distance_pu
    for form in (rows, stacked, cols):
        np.testing.assert_array_equal(bt.simulate_batch(x, form).distance_pu, ref)
    # a scalar field broadcasts against the others
    r = bt.simulate_batch(x, GovernorParams(kp=np.array([1.0, 3.0])))
    assert r.distance_pu.shape == (2,)


def test_reference_governor_stays_unbatched():
    cfg = sm.make_config(1.0, Numerics(input_interp="linear"))
    init, chunk, _ = bt._compiled(cfg, None)
    p = bt.stack_settings(SETTINGS[:4])
    consts = PlantConstants()
    s = jax.eval_shape(init, p, 0.0, 0.0, consts)
    xs = (jax.ShapeDtypeStruct((10,), np.float64), jax.ShapeDtypeStruct((10,), bool))
    out = jax.eval_shape(chunk, p, 0.0, s, xs, consts)
    assert out.loop.ref.x.shape == () and out.loop.w_f.shape == ()
    assert out.loop.gov.x.shape == (4,) and out.open.buf.shape == (4, cfg.step.buffer_len)


def test_bad_settings_name_their_index(record):
    with pytest.raises(ValueError, match="setting 1:.*bp"):
        bt.simulate_batch(record[:100], [GovernorParams(), GovernorParams(bp=0.0)])
    with pytest.raises(ValueError, match="unknown settings"):
        bt.simulate_batch(record[:100], {"kpp": [1.0]})
