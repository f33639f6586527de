"""The one scan that composes the blocks: governor, plant, grid, grid inverse, indicators.

Its configuration (``make_config``), state (``initial_state``), one integration step
(``_substep``), the bodies of one input interval (``_interval``, ``_interval_fast``) and the
scan over a chunk of intervals (``run_chunk``). The drivers on top of it (``simulate``,
``trace``, ``simulate_traced``) are in ``govjax.sim.drivers``.

Layout of the scan
------------------
The input is a frequency record sampled every ``interval_s`` (1 s for the shared data), as a
deviation df = (f - 50) / 50 in pu. An outer ``lax.scan`` runs over the record's intervals; the
carry holds the value at the start of the interval; each interval is ``n_sub = interval / dt``
integration steps, in ``n_sub / m`` output blocks of ``m = output_step / dt`` steps. Between
samples the input is held (``hold``) or linearly interpolated (``linear``; ``change-point`` is
linear interpolation between the data's change points, done when the data are loaded).

Two systems can run in the same scan (static switches):

- ``open_loop``: the governor under study driven by the measured frequency; its GVO, sampled
  at the output step, feeds the movement indicators (paper: the GV columns of Tables 3-4);
- ``closed_loop``: the Nordic power system. The grid inverse runs a reference governor
  (the settings in service when the frequency was measured: by default Table 1's, no filter;
  the same actuator and plant as the governor under study) on the measured frequency to get the load
  disturbance dP_L on the fly, and the closed loop (governor under study, plant, grid) turns
  dP_L into the frequency the settings would have produced. Its mean and standard deviation are
  accumulated at the input samples (every 1 s for 1 s data).

What is static (``SimConfig``, part of the compiled function's key): the integration step, the
mode, the output step, the input interpolation, which systems run, and the delay buffer's
length (from ``Numerics.max_delay``). The settings, the reference settings, the actuator
(``Mechanics``) and the plant and grid (``GridParams``) are traced (``RunInputs``): new values
do not recompile, and gradients flow through them.

Nothing of length of the record is stored: every indicator is accumulated in the carry.

The record is processed in chunks of ``chunk_intervals`` intervals (one compiled function,
reused; the last chunk is padded and masked), so that a progress bar can follow long runs.
For gradients and batched sweeps the same chunk body runs inside one ``lax.scan`` over chunks.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from ..model import governor as gv
from ..model import grid as gr
from ..model.governor import GovernorParams, Mechanics
from ..model.grid import GridParams
from ..model.loop import closed_loop_step, grid_inverse_step, plant_grid_step
from ..model.numerics import TD_MAX_S, Numerics
from . import indicators as mt

INTERPS = ("hold", "linear")
# Inner-scan unroll: measured (2 cores, closed+open loop) 41 ns/step at 1, 58 at 4, 168 at 19:
# XLA's CPU backend keeps a small loop body on its fast path; unrolling grows it past that.
# (perf branch: the unrolled loops are still hoisted into one compiled function; what grows is
# the work: XLA's loop fusion duplicates cheap producers into every consumer, and in an
# unrolled recurrence that recomputes earlier steps inside later ones. A Python-unrolled
# block of 20 steps with static ring positions was 3x slower for the same reason.)
UNROLL = 1
F0 = 50.0


@dataclass(frozen=True)
class SimConfig:
    """Static configuration of one compiled scan."""

    step: gv.StepConfig
    """The step of every governor of the scan; in smooth mode the reference governor is
    smooth too, so that the closed loop is differentiable in the actuator's constants."""
    n_sub: int
    m_out: int
    interp: str
    indicators: mt.Indicators
    """The movement indicators of the mode (``indicators.indicators_for``)."""
    open_loop: bool
    closed_loop: bool
    record: bool = False
    fast: bool = True
    """Run the rearranged loop ``_interval_fast`` (False: the plain ``_interval``, same
    results; kept for comparisons). Part of the jit cache key, being static."""
    wear: bool = False
    """Also emit, at every output sample, the open-loop GVO and the unit's power from it
    (``run_chunk_wear``: the rainflow counts of ``govjax.sim.wear``); needs the fast loop."""
    band: bool = False
    """Also count the input samples at which the closed-loop and the measured frequency are
    outside the band ``indicators.BAND_HZ`` (``indicators.BandCount``)."""

    @property
    def n_out(self) -> int:
        return self.n_sub // self.m_out


def _ratio(a: float, b: float, what: str) -> int:
    r = a / b
    n = int(round(r))
    if n < 1 or abs(r - n) > 1e-9 * max(1.0, r):
        raise ValueError(what)
    return n


def make_config(interval_s: float, numerics: Numerics = Numerics(), mode: str = "exact",
                open_loop: bool = True, closed_loop: bool = True,
                mech: "gv.Mechanics | None" = None) -> SimConfig:
    """The static configuration of a scan over a record sampled every ``interval_s`` [s];
    raises ValueError for numerics that do not fit together. The plant's constants are not
    part of it: they go to ``run_inputs``. The delay buffer holds ``numerics.max_delay``; when
    that is None, the delay of ``mech`` rounded up (``StepConfig.for_delay``), or ``TD_MAX_S``
    without an actuator or with a traced one (a caller that traces the delay must size the
    buffer for it)."""
    if numerics.input_interp not in INTERPS:
        raise ValueError(f"input_interp must be one of {INTERPS} in the scan "
                         f"(change-point is applied when loading), got {numerics.input_interp!r}")
    if numerics.max_delay is None and mech is not None and not is_traced(mech):
        td = float(mech.td)
        if td > TD_MAX_S:
            raise ValueError(f"the delay Td = {td} s is longer than the delay buffer's default "
                             f"limit {TD_MAX_S} s: set the largest delay to simulate "
                             f"(Numerics.max_delay) to at least {td} s")
        step = gv.StepConfig.for_delay(numerics.dt, td, mode)
    else:
        step = gv.StepConfig.make(numerics.dt, None, mode, numerics.max_delay or TD_MAX_S)
    n_sub = _ratio(interval_s, numerics.dt,
                   f"the input interval {interval_s} s must be a whole number of integration "
                   f"steps dt = {numerics.dt} s")
    if not numerics.output_step > 0:
        raise ValueError(f"the output step {numerics.output_step} s must be > 0 (a whole "
                         f"number of integration steps dt = {numerics.dt} s, e.g. 0.2 s)")
    m_out = _ratio(numerics.output_step, numerics.dt,
                   f"the output step {numerics.output_step} s must be a whole number of "
                   f"integration steps dt = {numerics.dt} s")
    if n_sub % m_out:
        raise ValueError(f"the output step {numerics.output_step} s must divide the input interval "
                         f"{interval_s} s (e.g. 0.1, 0.2, 0.5 or 1 s for 1 s data)")
    if numerics.threshold < 0:
        raise ValueError(f"threshold = {numerics.threshold} must be >= 0 pu")
    return SimConfig(step, n_sub, m_out, numerics.input_interp,
                     mt.indicators_for(mode, numerics.threshold, numerics.stop_tol), open_loop,
                     closed_loop)


class ClosedLoop(NamedTuple):
    ref: gv.GovState       # reference governor (in-service settings) on the measured frequency
    q_ref: jnp.ndarray     # its plant's lag state
    w_f: jnp.ndarray       # grid inverse's pole state
    gov: gv.GovState       # governor under study inside the loop
    q: jnp.ndarray         # its plant's lag state
    df: jnp.ndarray        # simulated frequency deviation [pu]


class SimState(NamedTuple):
    f_prev: jnp.ndarray          # measured df at the start of the current interval [pu]
    open: Optional[gv.GovState]  # open-loop governor
    mov: Any                     # state of ``cfg.indicators`` (open loop only, else None)
    loop: Optional[ClosedLoop]
    freq: Optional[mt.Moments]   # simulated frequency deviation [Hz]
    meas: mt.Moments             # measured frequency deviation [Hz]
    unit: Any = None             # the unit's turbine lag state on the open-loop GVO (cfg.wear)
    band: Any = None             # samples outside the frequency band (cfg.band)


def initial_state(cfg: SimConfig, df0, grid: GridParams) -> SimState:
    """Steady state at the record's first sample df0 [pu] (``grid``: its damping D sets the
    grid inverse's initial net power)."""
    df0 = jnp.asarray(df0, jnp.float64)
    z = jnp.zeros((), jnp.float64)
    loop = None
    if cfg.closed_loop:
        # the pole of the grid inverse starts at the net power that holds df0 steady
        loop = ClosedLoop(gv.initial_state(cfg.step), z, grid.d * df0,
                          gv.initial_state(cfg.step), z, df0)
    return SimState(
        df0,
        gv.initial_state(cfg.step) if cfg.open_loop else None,
        cfg.indicators.init() if cfg.open_loop else None,
        loop,
        mt.moments_init() if cfg.closed_loop else None,
        mt.moments_init(),
        jnp.zeros((), jnp.float64) if (cfg.wear and cfg.open_loop) else None,
        mt.band_init() if cfg.band else None,
    )


class RunInputs(NamedTuple):
    """Per-run traced constants: settings, reference settings, actuator, plant and grid, and
    their derived coefficients (jnp float64 scalars)."""

    p: GovernorParams
    c: gv.GovCoeffs
    ref: GovernorParams
    ref_c: gv.GovCoeffs
    mc: gv.MechCoeffs
    grid: GridParams
    gc: gr.GridCoeffs
    temperature: Any


def is_traced(tree) -> bool:
    """Whether any leaf of ``tree`` is a JAX tracer (inside jit, grad, vmap)."""
    return any(isinstance(v, jax.core.Tracer) for v in jax.tree_util.tree_leaves(tree))


def run_inputs(p: GovernorParams, cfg: SimConfig, temperature=0.0, *,
               mech: Mechanics = Mechanics(), grid: GridParams = GridParams(),
               reference: GovernorParams = GovernorParams()) -> RunInputs:
    """The traced inputs of a run: ``p`` the settings under study, ``reference`` the settings
    of the grid inverse's reference governor, ``mech`` the actuator and ``grid`` the plant and
    grid. Concrete constants are checked here (ValueError naming the problem)."""
    if not is_traced((mech, grid)):
        gv.check_mechanics(mech, cfg.step)
        gv.validate_settings(GovernorParams(), mech)
        gr.validate_grid(grid)
    if not is_traced(reference):
        try:
            gv.validate_settings(reference)
        except ValueError as e:
            raise ValueError(f"reference governor: {e}") from None
    p = gv.as_jnp(p)
    ref = gv.as_jnp(reference)
    mech = Mechanics(*[jnp.asarray(v, jnp.float64) for v in mech])
    grid = gr.traced(grid)
    return RunInputs(p, gv.coefficients(p, cfg.step), ref, gv.coefficients(ref, cfg.step),
                     gv.mech_coefficients(mech, cfg.step), grid,
                     gr.coefficients(grid, cfg.step.dt), jnp.asarray(temperature, jnp.float64))


def _substep(ri: RunInputs, cfg: SimConfig, s: SimState, df_meas, df_next, sample_out: bool,
             valid):
    """One integration step of every system in the scan. Returns (state, recorded outputs)."""
    open_, mov, loop = s.open, s.mov, s.loop
    out = {"df_meas": df_meas} if (sample_out and cfg.record) else None
    if cfg.open_loop:
        open_, y = gv.governor_step(ri.p, ri.c, open_, -df_meas, cfg.step, ri.mc, ri.temperature)
        if sample_out:
            mov = cfg.indicators.step(mov, y, valid, ri.temperature)
        if out is not None:
            out["y_open"] = y
    if cfg.closed_loop:
        ref, y_ref = gv.governor_step(ri.ref, ri.ref_c, loop.ref, -df_meas, cfg.step, ri.mc,
                                      ri.temperature)
        q_ref, w_f, dpl = grid_inverse_step(loop.q_ref, loop.w_f, y_ref, df_meas, df_next,
                                            ri.grid, ri.gc)
        gov, q, df, y_cl = closed_loop_step(ri.p, ri.c, loop.gov, loop.q, loop.df, dpl, cfg.step,
                                            ri.mc, ri.grid, ri.gc, ri.temperature)
        if out is not None:
            out.update(y_ref=y_ref, y_cl=y_cl, df_cl=loop.df, dpl=dpl)
        loop = ClosedLoop(ref, q_ref, w_f, gov, q, df)
    return s._replace(open=open_, mov=mov, loop=loop), out


def _interval_start(cfg: SimConfig, s: SimState, xs):
    """What every interval [t_i, t_{i+1}) starts with: the statistics at the input sample t_i,
    and the input at its integration steps. Returns (state, f1, valid, value(jj))."""
    f1, valid = xs
    f0 = s.f_prev
    meas = mt.moments_step(s.meas, F0 * f0, valid)
    freq = mt.moments_step(s.freq, F0 * s.loop.df, valid) if cfg.closed_loop else s.freq
    if cfg.band:
        s = s._replace(band=mt.band_step(s.band, F0 * s.loop.df if cfg.closed_loop else None,
                                         F0 * f0, valid))
    slope = f1 - f0
    n = cfg.n_sub

    def value(jj):
        # input at step jj of the interval (jj may be traced: block index * m + j)
        if cfg.interp == "linear":
            return f0 + slope * (jj / n)
        return jnp.where(jj >= n, f1, f0)

    return s._replace(meas=meas, freq=freq), f1, valid, value


def _interval(ri: RunInputs, cfg: SimConfig, s: SimState, xs):
    """All integration steps of one input interval [t_i, t_{i+1})."""
    s, f1, valid, value = _interval_start(cfg, s, xs)

    def step(s, jj, sample):
        return _substep(ri, cfg, s, value(jj), value(jj + 1), sample, valid)

    def block(s, b):
        # m_out steps; the first is an output sample, the others an inner scan
        base = b * cfg.m_out
        s, out = step(s, base, True)
        if cfg.m_out > 1:
            s, _ = jax.lax.scan(lambda s, j: (step(s, base + j, False)[0], None), s,
                                jnp.arange(1, cfg.m_out), unroll=UNROLL)
        return s, out

    s, outs = jax.lax.scan(block, s, jnp.arange(cfg.n_out))
    return s._replace(f_prev=f1), outs


def _stack(trees):
    return jax.tree_util.tree_map(lambda *a: jnp.stack(a, axis=-1), *trees)


def _unstack(stacked, n):
    return [jax.tree_util.tree_map(lambda a: a[..., i], stacked) for i in range(n)]


def _lane_groups(cfg: SimConfig, stacked: bool):
    """Which governors ('open', 'ref', 'gov', as present) share one stacked state: all of
    them, or (not ``stacked``) each its own."""
    lanes = (("open",) if cfg.open_loop else ()) + (("ref", "gov") if cfg.closed_loop else ())
    if not stacked:
        return tuple((n,) for n in lanes)
    return (lanes,)


def _interval_fast(ri: RunInputs, cfg: SimConfig, s: SimState, xs, stacked: bool = True):
    """``_interval`` rearranged for XLA's CPU loops (same operations per step).

    - The governors (open loop, reference, closed loop) are independent within a step (each
      reads only its own state and the previous step's frequency); with ``stacked`` they run
      as one governor on vectors of their number (delay buffers [L, G]): fewer, wider
      operations. Under vmap over settings (batch.py) ``stacked=False`` keeps each governor
      apart: the reference governor does not depend on the settings and stays unbatched, and
      the others are vectors over the batch (stacking them would make a minor axis of 2).
    - Inside the interval the delay buffers are rings updated in place
      (``governor.governor_step_ring``); they are oldest-first again at the interval's end,
      so the state between intervals is the one of ``_interval``.
    - The plant, grid and grid inverse are ``model.loop``'s ``plant_grid_step`` and
      ``grid_inverse_step``, as in ``_substep``; its ``closed_loop_step`` is not used here,
      because the governor under study runs inside the stacked governor call.

    ``_interval`` (the plain arrangement) still serves trace recording; the tests check that
    both give the same indicators, in exact and in smooth mode.
    """
    s, f1, valid, value = _interval_start(cfg, s, xs)
    n = cfg.n_sub
    ln = cfg.step.buffer_len
    groups = _lane_groups(cfg, stacked)
    ref_p = ri.ref
    state = {"open": s.open, "ref": s.loop.ref if cfg.closed_loop else None,
             "gov": s.loop.gov if cfg.closed_loop else None}
    par = {"open": (ri.p, ri.c), "ref": (ref_p, ri.ref_c), "gov": (ri.p, ri.c)}
    gs = tuple(_stack([state[n] for n in grp]) for grp in groups)
    pcs = tuple((_stack([par[n][0] for n in grp]), _stack([par[n][1] for n in grp]))
                for grp in groups)
    taps0 = tuple(gv.ring_taps(g.buf, 0, cfg.step, ri.mc) for g in gs)
    loop = s.loop
    carry0 = (gs, taps0, s.mov) + ((loop.q_ref, loop.w_f, loop.q, loop.df)
                                   if cfg.closed_loop else (None,) * 4) + (s.unit,)
    unit_grid = ri.grid._replace(k=1.0) if cfg.wear else None

    def step(carry, jj, sample):
        gs, taps, mov, q_ref, w_f, q, df, unit = carry
        pos = jj % ln
        fm = value(jj)
        err = {"open": -fm, "ref": -fm, "gov": -df if cfg.closed_loop else None}
        y, new_gs, new_taps = {}, [], []
        for k, grp in enumerate(groups):
            p, c = pcs[k]
            e = jnp.stack([err[n] for n in grp], axis=-1)
            g, yk, tk = gv.governor_step_ring(p, c, gs[k], e, cfg.step, ri.mc, pos, taps[k],
                                              ri.temperature)
            new_taps.append(tk)
            new_gs.append(g)
            y.update({n: yk[..., i] for i, n in enumerate(grp)})
        if cfg.open_loop and sample:
            mov = cfg.indicators.step(mov, y["open"], valid, ri.temperature)
        if cfg.closed_loop:
            q_ref, w_f, dpl = grid_inverse_step(q_ref, w_f, y["ref"], fm, value(jj + 1), ri.grid,
                                                ri.gc)
            q, df = plant_grid_step(q, df, y["gov"], dpl, ri.grid, ri.gc)
        out = None
        if cfg.wear:
            # the unit's own power (turbine gain 1, pu of its rating) on the open-loop GVO
            unit, pw = gr.plant_step(unit, y["open"], unit_grid, ri.gc)
            out = (y["open"], pw) if sample else None
        return (tuple(new_gs), tuple(new_taps), mov, q_ref, w_f, q, df, unit), out

    def block(carry, b):
        # m_out steps; the first is an output sample, the others an inner loop
        base = b * cfg.m_out
        carry, out = step(carry, base, True)
        if cfg.m_out > 1:
            carry = jax.lax.fori_loop(1, cfg.m_out, lambda j, cr: step(cr, base + j, False)[0],
                                      carry, unroll=UNROLL)
        return carry, out

    carry, outs = jax.lax.scan(block, carry0, jnp.arange(cfg.n_out))
    gs, _, mov, q_ref, w_f, q, df, unit = carry
    for k, grp in enumerate(groups):
        g = gs[k]._replace(buf=gv.ring_to_ordered(gs[k].buf, n, cfg.step))
        state.update(zip(grp, _unstack(g, len(grp))))
    if cfg.closed_loop:
        loop = ClosedLoop(state["ref"], q_ref, w_f, state["gov"], q, df)
    return s._replace(f_prev=f1, open=state["open"], mov=mov, loop=loop, unit=unit), outs


def _body(cfg: SimConfig, stacked: bool = True):
    if cfg.fast and not cfg.record:
        return partial(_interval_fast, stacked=stacked)
    return _interval


def run_chunk(ri: RunInputs, cfg: SimConfig, s: SimState, xs, checkpoint_intervals: bool = False):
    """Scan over one chunk of input intervals; xs = (next values [n], valid mask [n]).

    ``checkpoint_intervals``: rematerialise each interval in reverse mode, so that the chunk's
    scan stores one carry per interval instead of every step's residuals.
    """
    body = partial(_body(cfg), ri, cfg)
    if checkpoint_intervals:
        body = jax.checkpoint(body)
    return jax.lax.scan(body, s, xs)[0]


def run_chunk_batched(ri: RunInputs, cfg: SimConfig, s: SimState, xs):
    """``run_chunk`` arranged to be vmapped over settings (each governor apart, so that the
    reference governor stays unbatched; see ``_interval_fast``). Same results."""
    return jax.lax.scan(partial(_body(cfg, False), ri, cfg), s, xs)[0]


def record_intervals(ri: RunInputs, cfg: SimConfig, s: SimState, xs, checkpoint: bool = False):
    """Scan over input intervals keeping the outputs of every output sample (``cfg.record``):
    returns (state, {name: [intervals, n_out]}). Traceable (jit, grad); ``checkpoint``
    rematerialises each interval in reverse mode (one stored carry per interval)."""
    body = partial(_interval, ri, cfg)
    return jax.lax.scan(jax.checkpoint(body) if checkpoint else body, s, xs)


@partial(jax.jit, static_argnames=("cfg",))
def record_chunk(ri, s, xs, cfg):
    s, outs = record_intervals(ri, cfg, s, xs)
    return s, jax.tree_util.tree_map(lambda a: a.reshape(-1), outs)


@partial(jax.jit, static_argnames=("cfg",))
def run_chunk_jit(ri, s, xs, cfg):
    return run_chunk(ri, cfg, s, xs)


@partial(jax.jit, static_argnames=("cfg",))
def run_chunk_wear(ri, s, xs, cfg):
    """``run_chunk`` of a ``cfg.wear`` configuration, also returning the open-loop GVO [pu] and
    the unit's power [pu of its rating] at every output sample: ([chunk, n_out], same)."""
    s, (y, pw) = jax.lax.scan(partial(_interval_fast, ri, cfg), s, xs)
    return s, y, pw


def finalize(cfg: SimConfig, s: SimState) -> SimState:
    """The state at the record's end: the movement indicators close the movement in progress."""
    if cfg.open_loop:
        s = s._replace(mov=cfg.indicators.finish(s.mov))
    return s


def chunk_record(df: np.ndarray, chunk_intervals: int):
    """The record's intervals as (next value, valid), in chunks of ``chunk_intervals`` (at most
    the record's length), the last one padded: arrays [n_chunks, chunk]."""
    chunk = max(1, min(chunk_intervals, df.size - 1))
    nxt = np.asarray(df[1:], np.float64)
    n = nxt.size
    n_chunks = max(1, -(-n // chunk))
    pad = n_chunks * chunk - n
    valid = np.ones(n, bool)
    if pad:
        nxt = np.concatenate([nxt, np.full(pad, nxt[-1] if n else df[0])])
        valid = np.concatenate([valid, np.zeros(pad, bool)])
    return nxt.reshape(n_chunks, chunk), valid.reshape(n_chunks, chunk)
