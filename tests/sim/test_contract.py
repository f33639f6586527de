"""Every public driver held to one contract, against the independent plain loop of
tests/sim/reference.py (as optax holds every optimiser to one table):

- on a record that starts 0.04 Hz off 50 Hz, with a plant whose actuator, grid and settings in
  service are not the paper's, each driver's indicators equal the plain loop's (1e-9 relative,
  movements exactly);
- each refuses the same bad inputs: a NaN, a record of one sample, a non-positive sampling
  interval, frequency given in Hz instead of a deviation.
"""

import jax
import numpy as np
import pytest

import govjax
from govjax import GovernorParams, GridParams, Mechanics, Numerics, Study
from govjax.data import FrequencyRecord, SegmentedRecord
from govjax.model.plant import Plant, constants_of
from govjax.sim import parallel
from govjax.sim.drivers import simulate_traced

from helpers import random_frequency
from reference import simulate_reference

MECH = Mechanics(ty=0.35, by=0.0004, td=0.15)
GRID = GridParams(k=0.5, tw=1.8, m=10.0, d=0.7, tp=0.1)
IN_SERVICE = GovernorParams(kp=1.5, ki=0.5, bp=0.05)
PLANT = Plant(settings=IN_SERVICE, actuator=MECH, grid=GRID)
SETTINGS = GovernorParams(kp=3.0, ki=0.8, tf=0.5, floating_dead_zone=0.0001)
LINEAR = Numerics(input_interp="linear")
KEYS = ("distance_pu", "freq_mean_offset_hz", "freq_std_hz")


@pytest.fixture(scope="module")
def record():
    """15 minutes 0.04 Hz below 50 Hz: a start off 50 Hz, where the steady state matters."""
    return random_frequency(900, seed=7) - 0.04 / 50.0


@pytest.fixture(scope="module")
def expected(record):
    return simulate_reference(record, **SETTINGS._asdict(), ty=MECH.ty, by=MECH.by, td=MECH.td,
                              K=GRID.k, Tw=GRID.tw, M=GRID.m, D=GRID.d, tp=GRID.tp,
                              reference=IN_SERVICE._asdict())


def _study(df, **kw):
    return Study(df, PLANT, LINEAR, min_segment_s=0.0, **kw)


def _traced(df, interval_s=1.0):
    cfg = _study(df, interval_s=interval_s).make_config()
    return jax.jit(lambda p, d: simulate_traced(p, d, cfg, plant=constants_of(PLANT)))(
        SETTINGS, np.asarray(df, float))


DRIVERS = {
    "govjax.simulate (array)": lambda df, **k: govjax.simulate(
        df, SETTINGS, plant=PLANT, numerics=LINEAR, min_segment_s=0.0, **k),
    "govjax.simulate (record)": lambda df, **k: govjax.simulate(
        FrequencyRecord.from_deviation(df, k.pop("interval_s", 1.0)), SETTINGS, plant=PLANT,
        numerics=LINEAR, min_segment_s=0.0, **k),
    "Study.simulate": lambda df, **k: _study(df, **k).simulate(SETTINGS),
    "Study.simulate_batch": lambda df, **k: _one(_study(df, **k).simulate_batch(
        [SETTINGS, GovernorParams()])),
    "simulate_traced": lambda df, **k: _traced(df, **k),
    "simulate_time_parallel (1 chunk)": lambda df, **k: parallel.simulate_time_parallel(
        df, SETTINGS, n_chunks=1, plant=PLANT, numerics=LINEAR, **k),
    "Study.gradients (exact values)": lambda df, **k: _Values(_study(df, **k).gradients(
        SETTINGS, mode="exact", wrt=("ty",), outputs=("distance_pu", "freq_std_hz"))),
}


def _one(batch):
    return batch._replace(**{k: float(np.asarray(getattr(batch, k))[0]) for k in
                             ("distance_pu", "movements", "freq_mean_offset_hz",
                              "freq_std_hz")})


class _Values:
    """The values of a gradients result, as indicators."""

    def __init__(self, g):
        self.distance_pu = g["values"]["distance_pu"]
        self.freq_std_hz = g["values"]["freq_std_hz"]
        self.freq_mean_offset_hz = self.movements = None


@pytest.mark.parametrize("name", sorted(DRIVERS))
def test_every_driver_equals_the_plain_loop(record, expected, name):
    got = DRIVERS[name](record)
    for k in KEYS:
        v = getattr(got, k)
        if v is not None:
            assert float(v) == pytest.approx(expected[k], rel=1e-9), (name, k)
    if got.movements is not None:
        assert float(got.movements) == expected["movements"], name


def test_the_trace_retraces_the_plain_loop(record):
    """``Study.trace``: the open-loop GVO at every output sample equals the plain loop's."""
    ref = simulate_reference(record[:301], **SETTINGS._asdict(), ty=MECH.ty, by=MECH.by,
                             td=MECH.td, K=GRID.k, Tw=GRID.tw, M=GRID.m, D=GRID.d, tp=GRID.tp,
                             reference=IN_SERVICE._asdict(), record=True)
    tr = _study(record[:301]).trace(SETTINGS, start_s=100.0, duration_s=200.0)
    np.testing.assert_allclose(tr["y_open"], ref["y_open"][500:1500], rtol=1e-9, atol=1e-15)


def test_segments_are_each_the_plain_loop_from_their_own_first_sample(record):
    """A record split by a long gap: every segment is simulated from the steady state at its
    own first sample, and their indicators are merged (distances and counts summed, the
    frequency moments pooled)."""
    a, b = record[:401], record[500:]
    seg = SegmentedRecord((FrequencyRecord.from_deviation(a), FrequencyRecord.from_deviation(
        b, start=None)))
    got = Study(seg, PLANT, LINEAR, min_segment_s=0.0).simulate(SETTINGS)
    parts = [simulate_reference(x, **SETTINGS._asdict(), ty=MECH.ty, by=MECH.by, td=MECH.td,
                                K=GRID.k, Tw=GRID.tw, M=GRID.m, D=GRID.d, tp=GRID.tp,
                                reference=IN_SERVICE._asdict()) for x in (a, b)]
    assert got.distance_pu == pytest.approx(sum(p["distance_pu"] for p in parts), rel=1e-9)
    assert got.movements == sum(p["movements"] for p in parts)
    n = np.array([a.size - 1, b.size - 1], float)
    mean = -np.array([p["freq_mean_offset_hz"] for p in parts])
    std = np.array([p["freq_std_hz"] for p in parts])
    m = np.sum(n * mean) / n.sum()
    pooled = np.sqrt(np.sum(n * (std ** 2 + (mean - m) ** 2)) / n.sum())
    assert got.freq_std_hz == pytest.approx(pooled, rel=1e-9)
    assert got.duration_s == (a.size - 1) + (b.size - 1)
    assert len(got.segments) == 2


@pytest.mark.parametrize("name", sorted(DRIVERS))
def test_every_driver_refuses_the_same_bad_inputs(record, name):
    run = DRIVERS[name]
    x = record[:100].copy()
    x[10] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        run(x)
    with pytest.raises(ValueError, match="at least two samples"):
        run(record[:1])
    with pytest.raises(ValueError, match="interval_s"):
        run(record[:100], interval_s=0.0)
    with pytest.raises(ValueError, match="Hz"):
        run(50 + record[:100])
