"""Time-parallel evaluation of one long run: chunks of the record with a warm-up, batched.

A month at 0.01 s is 2.7e8 sequential steps; a scan cannot split them. But every state of the
model forgets its start: the linear blocks within seconds, the integrator with droop feedback
with the governor's closed-loop time constant (~60 s), the grid inverse's and closed loop's
slow modes within ~26 s, and the play operators (backlash, floating dead zone) as soon as
the input sweeps across their band. So the record is cut into ``n_chunks`` equal chunks; each
chunk starts ``warmup_s`` earlier from the steady state, runs through its warm-up with the
indicators switched off, and then accumulates them over its own part of the record. The
chunks run side by side (``jax.vmap``: one vector lane per chunk, sharded over devices like
``batch.simulate_batch``), and their indicators are summed:

- movement distance and amount: each chunk counts the movements that end inside it (a
  movement in progress at a chunk's end is counted by the next chunk, whose warm-up has
  rebuilt it); the last chunk closes the movement in progress at the record's end;
- frequency mean and std: the chunks' sums and sums of squares are merged.

The first chunk starts at the record's start, exactly as ``simulate`` does. How close the
stitched result is depends on the warm-up: the error falls about e-fold per minute of warm-up
(the droop integrator's closed-loop time constant 1 / (bp Ki) = 60 s dominates); on a pure
60 s sine: 2.5e-5 (distance, relative) at 300 s, 1.9e-7 at 600 s, 9e-10 at 900 s.
``benchmarks/bench_scan.py`` measures it on measured data (table in benchmarks/results).

>>> import numpy as np, govjax
>>> from govjax.sim.parallel import simulate_time_parallel
>>> df = 0.0003 * np.sin(2 * np.pi * np.arange(3601.0) / 60)
>>> r = simulate_time_parallel(df, n_chunks=4, warmup_s=900)
>>> bool(abs(r.distance_pu / govjax.simulate(df).distance_pu - 1) < 1e-6)
True
"""

from __future__ import annotations

import math
from functools import lru_cache

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import NamedSharding, PartitionSpec

from ..model.governor import GovernorParams
from ..model.numerics import Numerics
from ..model.plant import PlantConstants, constants_of
from . import engine as sm
from . import indicators as mt
from .batch import AXIS, _fetch, _put, _resolve_mesh
from .drivers import (SCAN_NUMERICS, INDICATORS, SimResult, check_mode, summarize,
                      validate_inputs)

DEFAULT_WARMUP_S = 900.0
DEFAULT_CHUNKS = 64


def _reset_indicators(cfg: sm.SimConfig, s: sm.SimState) -> sm.SimState:
    """Zero the accumulated indicators, keep the dynamic state (incl. the movement in
    progress: its direction and distance so far)."""
    mov = cfg.indicators.reset(s.mov) if cfg.open_loop else s.mov
    freq = mt.moments_init() if cfg.closed_loop else s.freq
    return s._replace(mov=mov, freq=freq, meas=mt.moments_init())


@lru_cache(maxsize=16)
def _compiled(cfg: sm.SimConfig, warm: int, mesh):
    def one(p, temperature, df0, warm_x, main_x, main_valid, first, consts):
        ri = sm.run_inputs(p, cfg, temperature, consts)
        s0 = sm.initial_state(cfg, df0, ri)
        s = s0
        if warm:
            s = sm.run_chunk(ri, cfg, s0, (warm_x, jnp.ones(warm_x.shape, bool)),
                             stacked=False)[0]
            # the first chunk has no past: it starts from the record's start like simulate
            s = jax.tree_util.tree_map(lambda a, b: jnp.where(first, a, b), s0, s)
        s = _reset_indicators(cfg, s)
        return sm.run_chunk(ri, cfg, s, (main_x, main_valid), stacked=False)[0]

    f = jax.vmap(one, in_axes=(None, None, 0, 0, 0, 0, 0, None))
    if mesh is None:
        return jax.jit(f)
    rep = NamedSharding(mesh, PartitionSpec())
    sh = NamedSharding(mesh, PartitionSpec(AXIS))
    return jax.jit(f, in_shardings=(rep, rep, sh, sh, sh, sh, sh, rep), out_shardings=sh)


def chunk_layout(n_intervals: int, n_chunks: int):
    """(chunks, intervals per chunk): equal chunks, the last padded, none empty.

    ``n_intervals``: the record's input intervals (samples - 1); ``n_chunks``: the chunks asked
    for (at most ``n_intervals`` are made, and fewer where equal chunks leave some empty)."""
    k = max(1, min(int(n_chunks), n_intervals))
    ln = math.ceil(n_intervals / k)
    return math.ceil(n_intervals / ln), ln


def simulate_time_parallel(df, params: GovernorParams = GovernorParams(), *,
                           n_chunks: int = DEFAULT_CHUNKS, warmup_s: float = DEFAULT_WARMUP_S,
                           interval_s: float = 1.0, numerics: Numerics = SCAN_NUMERICS,
                           plant=PlantConstants(), mode: str = "exact",
                           temperature: float = 0.0, open_loop: bool = True,
                           closed_loop: bool = True, devices=None) -> SimResult:
    """``drivers.simulate_array`` of one setting with the record cut into ``n_chunks`` chunks run side by
    side, each after ``warmup_s`` seconds of warm-up (see the module's docstring).

    Exact for ``n_chunks=1``; otherwise the indicators differ from ``simulate`` by what the
    warm-up did not forget (measure it for your data: benchmarks/bench_scan.py). The number
    of chunks padded to the device count is sharded over ``devices`` (default all).

    ``df``: one uninterrupted array of deviations [pu], sampled every ``interval_s`` [s];
    ``params``: the setting (default Table 1's); ``n_chunks``: default 64; ``warmup_s``:
    default 900 s, >= 0; ``numerics``: the steps and the scan's reading (``hold`` or
    ``linear``); ``plant``: a Plant or PlantConstants; ``mode``: exact or smooth;
    ``temperature``: the smooth corners' width [pu] (default 0, for exact mode);
    ``open_loop``, ``closed_loop``: which systems run (the movement indicators, the frequency
    statistics; NaN for the one left out). The minutes outside the band are not counted here
    (NaN).
    """
    check_mode(mode, temperature)
    plant = constants_of(plant)
    df = validate_inputs(df, params, plant.actuator, interval_s)
    if not warmup_s >= 0:
        raise ValueError(f"warmup_s = {warmup_s} must be >= 0 s")
    cfg = sm.make_config(interval_s, numerics, mode, open_loop, closed_loop, plant.actuator)
    sm.check_plant(plant, cfg)
    n = df.size - 1
    warm = int(round(warmup_s / interval_s))
    mesh = _resolve_mesh(devices)
    k, ln = chunk_layout(n, n_chunks)
    n_dev = 1 if mesh is None else mesh.devices.size
    k_pad = n_dev * math.ceil(k / n_dev)
    starts = np.arange(k_pad) * ln                              # first interval of each chunk
    i_warm = starts[:, None] - warm + 1 + np.arange(warm)[None, :]
    i_main = starts[:, None] + 1 + np.arange(ln)[None, :]
    main_valid = i_main <= n
    df0 = df[np.clip(starts - warm, 0, n)]
    warm_x = df[np.clip(i_warm, 0, n)]
    main_x = df[np.clip(i_main, 0, n)]
    first = starts == 0
    rep = None if mesh is None else NamedSharding(mesh, PartitionSpec())
    sh = None if mesh is None else NamedSharding(mesh, PartitionSpec(AXIS))
    p = GovernorParams(*[_put(np.float64(v), rep) for v in params])
    f = _compiled(cfg, warm, mesh)
    s = f(p, _put(np.float64(temperature), rep), _put(df0, sh),
          _put(warm_x.reshape(k_pad, warm), sh), _put(main_x, sh), _put(main_valid, sh),
          _put(first, sh),
          jax.tree_util.tree_map(lambda v: _put(np.float64(v), rep), plant))
    s = jax.tree_util.tree_map(_fetch, s)
    return _stitch(cfg, s, k, n * interval_s)


def _stitch(cfg: sm.SimConfig, s: sm.SimState, k: int, duration_s: float) -> SimResult:
    """Sum the chunks' indicators (chunks beyond ``k`` are padding); close the movement in
    progress at the record's end (last chunk)."""
    take = lambda a: np.asarray(a)[:k]  # noqa: E731
    s = jax.tree_util.tree_map(take, s)
    s = s._replace(mov=cfg.indicators.merge(s.mov) if cfg.open_loop else None,
                   freq=mt.moments_total(s.freq) if cfg.closed_loop else None,
                   meas=mt.moments_total(s.meas))
    r = summarize(cfg, s, duration_s)
    return r._replace(**{k: float(getattr(r, k)) for k in INDICATORS + ("damage_proxy",)})
