"""Many settings over one record: the scan vmapped over settings, in bounded memory, sharded.

``simulate_batch(df, settings)`` returns the indicators of every setting (a ``SimResult`` of
NumPy arrays, one entry per setting, in the order given). It is ``simulate`` run for a whole
batch of settings at once:

- the scan is ``jax.vmap``-ed over the settings; the reference governor of the closed loop,
  the grid inverse and the measured-frequency statistics do not depend on the settings and
  stay unbatched (computed once per batch, not once per setting);
- settings go through in batches of ``batch_size`` (the last one padded), and the record in
  chunks of ``numerics.chunk_intervals`` input intervals, so memory is bounded by
  ``batch_size`` x the state of one setting (a few hundred bytes) plus one chunk of input,
  whatever the number of settings and the length of the record: nothing of the record's
  length is stored;
- each batch is sharded over ``devices`` (default: all of ``jax.devices()``) along the
  settings axis with ``jax.sharding``; with one device this is plain vmap. On several hosts,
  after ``jax.distributed.initialize()`` in every process, the same call shards over all
  hosts' devices (see docs/scaling.md).

>>> import numpy as np, govjax
>>> from govjax.sim.batch import simulate_batch
>>> df = 0.0003 * np.sin(2 * np.pi * np.arange(601.0) / 60)
>>> r = simulate_batch(df, [govjax.GovernorParams(kp=k) for k in (1.0, 2.0, 4.0)])
>>> r.distance_pu.shape
(3,)
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache
from typing import Mapping, Optional

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from ..model import governor as gv
from ..model.governor import GovernorParams
from ..model.numerics import Numerics
from ..model.plant import PlantConstants, constants_of
from . import engine as sm
from . import indicators as mt
from .drivers import SCAN_NUMERICS, SimResult, check_mode, summarize, validate_inputs

AXIS = "batch"
"""The mesh axis name along which batches (of settings, or of time chunks) are sharded."""
DEFAULT_BATCH = 64
"""Settings per compiled call (per device: rounded up to a multiple of the device count).
Measured on 2 CPU cores: the cost per setting-step falls until ~64 and is flat beyond."""


def stack_settings(settings) -> GovernorParams:
    """Settings as one ``GovernorParams`` of float64 arrays [n].

    Accepts a sequence of ``GovernorParams`` or dicts (missing fields take the defaults),
    a ``GovernorParams`` whose fields are arrays or scalars (broadcast together), or a dict
    of arrays (e.g. a pandas DataFrame's columns: ``df.to_dict("list")``).

    ``settings``: one of those; missing fields take the ``GovernorParams`` defaults (Table 1),
    an unknown field in a dict raises ValueError, as do an empty sequence and fields that do
    not stack to 1-D.
    """
    if isinstance(settings, GovernorParams):
        cols = [np.asarray(v, np.float64) for v in settings]
    elif isinstance(settings, Mapping):
        unknown = set(settings) - set(GovernorParams._fields)
        if unknown:
            raise ValueError(f"unknown settings {sorted(unknown)}; known: {GovernorParams._fields}")
        base = GovernorParams()
        cols = [np.asarray(settings.get(k, getattr(base, k)), np.float64)
                for k in GovernorParams._fields]
    else:
        rows = list(settings)
        if not rows:
            raise ValueError("no settings given")
        rows = [r if isinstance(r, GovernorParams) else GovernorParams(**dict(r)) for r in rows]
        cols = [np.array([float(getattr(r, k)) for r in rows]) for k in GovernorParams._fields]
    cols = np.broadcast_arrays(*[np.atleast_1d(c) for c in cols])
    if cols[0].ndim != 1:
        raise ValueError("settings must stack to 1-D arrays (one entry per setting)")
    return GovernorParams(*[np.ascontiguousarray(c, np.float64) for c in cols])


def state_axes(cfg: sm.SimConfig) -> sm.SimState:
    """vmap axes of a batch's ``SimState``: 0 where the state depends on the settings, None
    for the parts that do not (measured input, reference governor, grid inverse, the
    measured frequency's statistics and band count).

    ``cfg``: the scan's configuration; the loops it does not run (``open_loop``,
    ``closed_loop``) and the band count when ``band`` is off have no state (None)."""
    gov = gv.GovState(0, 0, 0, 0, 0, 0)
    loop = sm.ClosedLoop(None, None, None, gov, 0, 0) if cfg.closed_loop else None
    mov = jax.tree_util.tree_map(lambda _: 0, cfg.indicators.init()) if cfg.open_loop else None
    return sm.SimState(None, gov if cfg.open_loop else None, mov, loop,
                       mt.Moments(0, 0, 0) if cfg.closed_loop else None,
                       mt.Moments(None, None, None), None,
                       mt.BandCount(0 if cfg.closed_loop else None, None) if cfg.band else None)


def _shardings(axes, example, mesh: Optional[Mesh]):
    """Shardings matching ``example``'s structure: split along the settings where ``axes``
    says 0, replicated where it says None (an unbatched leaf)."""
    if mesh is None:
        return None

    def one(a, leaf):
        if leaf is None:
            return None
        return NamedSharding(mesh, PartitionSpec(AXIS) if a == 0 else PartitionSpec())

    return jax.tree_util.tree_map(one, axes, example, is_leaf=lambda x: x is None)


def _resolve_mesh(devices) -> Optional[Mesh]:
    if isinstance(devices, Mesh):
        if devices.axis_names != (AXIS,):
            raise ValueError(f"the mesh must have the single axis name {AXIS!r}, "
                             f"got {devices.axis_names}")
        return devices
    devs = list(jax.devices()) if devices is None else list(devices)
    if len(devs) <= 1 and jax.process_count() == 1:
        return None
    return Mesh(np.array(devs), (AXIS,))


@lru_cache(maxsize=32)
def _compiled(cfg: sm.SimConfig, mesh: Optional[Mesh]):
    """jitted (init, chunk, summary) functions for one configuration and mesh."""
    ax = state_axes(cfg)
    p_ax = GovernorParams(*([0] * len(GovernorParams._fields)))

    def init_one(p, temperature, df0, consts):
        return sm.initial_state(cfg, df0, sm.run_inputs(p, cfg, temperature, consts))

    def chunk_one(p, temperature, s, xs, consts):
        ri = sm.run_inputs(p, cfg, temperature, consts)
        return sm.run_chunk(ri, cfg, s, xs, stacked=False)[0]

    def summary_one(s):
        r = summarize(cfg, sm.finalize(cfg, s), 0.0)
        return {k: jnp.asarray(getattr(r, k), jnp.float64) for k in NUMERIC_FIELDS}

    init = jax.vmap(init_one, in_axes=(p_ax, None, None, None), out_axes=ax)
    chunk = jax.vmap(chunk_one, in_axes=(p_ax, None, ax, None, None), out_axes=ax)
    summary = jax.vmap(summary_one, in_axes=(ax,))
    if mesh is None:
        return jax.jit(init), jax.jit(chunk), jax.jit(summary)
    s_sh = _shardings(ax, sm.initial_state(cfg, 0.0, sm.run_inputs(GovernorParams(), cfg)),
                      mesh)
    p_sh = _param_shardings(mesh)
    rep = NamedSharding(mesh, PartitionSpec())
    out_sh = NamedSharding(mesh, PartitionSpec(AXIS))
    return (jax.jit(init, in_shardings=(p_sh, rep, rep, rep), out_shardings=s_sh),
            jax.jit(chunk, in_shardings=(p_sh, rep, s_sh, (rep, rep), rep), out_shardings=s_sh),
            jax.jit(summary, in_shardings=(s_sh,), out_shardings=out_sh))


def _param_shardings(mesh: Optional[Mesh]):
    if mesh is None:
        return None
    return GovernorParams(*([NamedSharding(mesh, PartitionSpec(AXIS))] * len(GovernorParams._fields)))


def _put(x: np.ndarray, sharding):
    """A global jax.Array from host data that every process holds (works across hosts)."""
    x = np.asarray(x)
    if sharding is None:
        return jnp.asarray(x)
    return jax.make_array_from_callback(x.shape, sharding, lambda idx: x[idx])


def _fetch(x) -> np.ndarray:
    if jax.process_count() > 1 and not x.is_fully_addressable:
        from jax.experimental import multihost_utils

        return np.asarray(multihost_utils.process_allgather(x, tiled=True))
    return np.asarray(x)


NUMERIC_FIELDS = tuple(k for k in SimResult._fields
                       if k not in ("duration_s", "wear", "mode", "segments", "skipped"))
"""The fields of a ``SimResult`` that a batch computes per setting."""


def simulate_batch(df, settings, *, interval_s: float = 1.0, numerics: Numerics = SCAN_NUMERICS,
                   plant=PlantConstants(), mode: str = "exact", temperature: float = 0.0,
                   open_loop: bool = True, closed_loop: bool = True,
                   batch_size: int = DEFAULT_BATCH, devices=None,
                   progress: bool = False) -> SimResult:
    """Indicators of many settings over one uninterrupted array ``df`` [pu], every
    ``interval_s``, read between samples as ``numerics.input_interp`` (hold or linear) says.

    ``settings``: see ``stack_settings``. Returns a ``SimResult`` whose indicator fields are
    NumPy arrays [n_settings] (``measured_*`` are the record's, the same for all), equal to
    ``simulate_array`` run setting by setting (tests: to 1e-12), minutes outside the band
    included. ``batch_size`` settings run per compiled call; ``devices`` (default all of
    ``jax.devices()``, or a list, or a ``jax.sharding.Mesh`` with the one axis ``"batch"``)
    share each batch. ``plant`` (a Plant or PlantConstants) is shared by all settings, traced.

    ``mode``: exact or smooth; ``temperature``: the smooth corners' width [pu] (default 0, for
    exact mode; give one > 0 in smooth mode); ``open_loop``: simulate the governors under study
    on the measured frequency (the movement indicators; NaN without it); ``closed_loop``:
    simulate the closed loops (the frequency statistics; NaN without it); ``progress``: show
    a progress bar over batches x chunks.
    """
    check_mode(mode, temperature)
    plant = constants_of(plant)
    p_all = stack_settings(settings)
    df = validate_inputs(df, p_all, plant.actuator, interval_s)
    nxt, valid = sm.chunk_record(df, numerics.chunk_intervals)
    cfg = replace(sm.make_config(interval_s, numerics, mode, open_loop, closed_loop,
                                 plant.actuator), band=True)
    sm.check_plant(plant, cfg)
    mesh = _resolve_mesh(devices)
    n_dev = 1 if mesh is None else mesh.devices.size
    if batch_size < 1:
        raise ValueError(f"batch_size = {batch_size} must be >= 1")
    n = p_all.kp.shape[0]
    bs = min(int(batch_size), n)
    bs = n_dev * max(1, math.ceil(bs / n_dev))
    n_batches = math.ceil(n / bs)
    pad = n_batches * bs - n
    p_pad = GovernorParams(*[np.concatenate([c, np.repeat(c[-1:], pad)]) for c in p_all])
    init, chunk, summary = _compiled(cfg, mesh)
    rep = None if mesh is None else NamedSharding(mesh, PartitionSpec())
    p_sh = _param_shardings(mesh)
    temp = _put(np.float64(temperature), rep)
    df0 = _put(np.float64(df[0]), rep)
    consts = jax.tree_util.tree_map(lambda v: _put(np.float64(v), rep), plant)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_batches * nxt.shape[0], desc=f"{n} settings: batches x chunks",
                   unit="chunk", leave=False)
    outs = []
    for b in range(n_batches):
        pb = GovernorParams(*[c[b * bs:(b + 1) * bs] for c in p_pad])
        pb = GovernorParams(*[_put(c, None if p_sh is None else getattr(p_sh, k))
                              for k, c in zip(GovernorParams._fields, pb)])
        s = init(pb, temp, df0, consts)
        for i in range(nxt.shape[0]):
            # one chunk of input at a time (28 kB for 1 h of 1 s data): no copy of the record
            s = chunk(pb, temp, s, (_put(nxt[i], rep), _put(valid[i], rep)), consts)
            if bar is not None:
                bar.update(1)
        outs.append(summary(s))
    if bar is not None:
        bar.close()
    fields = {k: np.concatenate([_fetch(o[k]) for o in outs])[:n] for k in NUMERIC_FIELDS}
    return SimResult(**fields, duration_s=(df.size - 1) * interval_s,
                     mode="exact" if mode == "exact" else "smooth")


def result_table(settings, r: SimResult):
    """Settings and their indicators as a pandas DataFrame (one row per setting).

    ``settings``: what ``stack_settings`` takes, in the order of ``r``; ``r``: the
    ``SimResult`` of ``simulate_batch`` over them (its per-setting fields become columns)."""
    import pandas as pd

    p = stack_settings(settings)
    d = {k: v for k, v in zip(GovernorParams._fields, p)}
    d.update({k: np.asarray(getattr(r, k)) for k in NUMERIC_FIELDS})
    return pd.DataFrame(d)
