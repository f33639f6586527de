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

from dataclasses import dataclass, replace
from functools import partial
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from ..model import governor as gv
from ..model import grid as gr
from ..model.governor import GovernorParams, Mechanics
from ..model.grid import GridParams
from ..model.loop import grid_inverse_step, plant_grid_step
from ..model.numerics import TD_MAX_S, Numerics
from ..model.plant import PlantConstants, constants_of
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


OUTPUTS = ("df_meas", "y_open", "power", "y_ref", "y_cl", "df_cl", "dpl")
"""What a scan can record at every output sample (``SimConfig.outputs``): the measured
frequency deviation [pu], the open-loop GVO [pu of stroke], the unit's power from it [pu of its
rating], the reference governor's GVO, the closed loop's GVO and frequency deviation [pu], and
the load disturbance [pu]."""
OPEN_OUTPUTS = ("y_open", "power")
CLOSED_OUTPUTS = ("y_ref", "y_cl", "df_cl", "dpl")


@dataclass(frozen=True)
class SimConfig:
    """Static configuration of one compiled scan (part of its key)."""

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
    outputs: tuple = ()
    """What is recorded at every output sample (names of ``OUTPUTS``, in that order); empty:
    indicators only. Wear counts record ("y_open", "power"), traces all."""
    band: bool = False
    """Also count the input samples at which the closed-loop and the measured frequency are
    outside the band ``indicators.BAND_HZ`` (``indicators.BandCount``)."""

    @property
    def n_out(self) -> int:
        return self.n_sub // self.m_out

    def recording(self, *names) -> "SimConfig":
        """This configuration recording ``names`` (of ``OUTPUTS``) at every output sample."""
        bad = [n for n in names if n not in OUTPUTS]
        if bad:
            raise ValueError(f"unknown outputs {bad}; choose from {OUTPUTS}")
        need_open = [n for n in names if n in OPEN_OUTPUTS and not self.open_loop]
        need_closed = [n for n in names if n in CLOSED_OUTPUTS and not self.closed_loop]
        if need_open or need_closed:
            raise ValueError(f"outputs {need_open + need_closed} need the "
                             + ("open loop" if need_open else "closed loop"))
        return replace(self, outputs=tuple(n for n in OUTPUTS if n in names))


def _ratio(a: float, b: float, what: str) -> int:
    r = a / b
    n = int(round(r))
    if n < 1 or abs(r - n) > 1e-9 * max(1.0, r):
        raise ValueError(what)
    return n


def make_config(interval_s: float, numerics: Numerics = Numerics(), mode: str = "exact",
                open_loop: bool = True, closed_loop: bool = True,
                mech: "gv.Mechanics | None" = None, interp: Optional[str] = None) -> SimConfig:
    """The static configuration of a scan over a record sampled every ``interval_s`` [s];
    raises ValueError for numerics that do not fit together. ``interp``: what the scan does
    between its input samples, ``hold`` or ``linear`` (default ``numerics.input_interp``; a
    record's reading decides it, ``govjax.data.reading``). The plant's constants are not
    part of it: they go to ``run_inputs``. The delay buffer holds ``numerics.max_delay``; when
    that is None, the delay of ``mech`` rounded up (``StepConfig.for_delay``), or ``TD_MAX_S``
    without an actuator or with a traced one (a caller that traces the delay must size the
    buffer for it)."""
    interp = numerics.input_interp if interp is None else interp
    if interp not in INTERPS:
        raise ValueError(f"the scan's input between samples must be one of {INTERPS}, got "
                         f"{interp!r} (a record's reading decides auto and change-point: "
                         "govjax.data.reading.decide)")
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
    return SimConfig(step, n_sub, m_out, interp,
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
    unit: Any = None             # the unit's turbine lag state on the open-loop GVO ("power")
    band: Any = None             # samples outside the frequency band (cfg.band)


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


def check_plant(plant: PlantConstants, cfg: SimConfig) -> None:
    """ValueError naming the problem for concrete constants the scan cannot simulate (traced
    ones are the caller's to check before tracing)."""
    if not is_traced((plant.actuator, plant.grid)):
        gv.check_mechanics(plant.actuator, cfg.step)
        gv.validate_settings(GovernorParams(), plant.actuator)
        gr.validate_grid(plant.grid)
    if not is_traced(plant.reference):
        try:
            gv.validate_settings(plant.reference)
        except ValueError as e:
            raise ValueError(f"reference governor (the settings in service): {e}") from None


def run_inputs(p: GovernorParams, cfg: SimConfig, temperature=0.0,
               plant: PlantConstants = PlantConstants()) -> RunInputs:
    """The traced inputs of a run: ``p`` the settings under study, ``plant`` the settings in
    service (the grid inverse's reference governor), the actuator and the plant and grid.
    Concrete constants are checked here (ValueError naming the problem)."""
    plant = constants_of(plant)
    check_plant(plant, cfg)
    p = gv.as_jnp(p)
    ref = gv.as_jnp(plant.reference)
    mech = Mechanics(*[jnp.asarray(v, jnp.float64) for v in plant.actuator])
    grid = gr.traced(plant.grid)
    return RunInputs(p, gv.coefficients(p, cfg.step), ref, gv.coefficients(ref, cfg.step),
                     gv.mech_coefficients(mech, cfg.step), grid,
                     gr.coefficients(grid, cfg.step.dt), jnp.asarray(temperature, jnp.float64))


def _plant_at_rest(y0, gc: gr.GridCoeffs):
    """The plant's lag state r with the GVO held at y0: q = r + b y0 = y0."""
    return (1.0 - gc.b_plant) * y0


def initial_state(cfg: SimConfig, df0, ri: RunInputs) -> SimState:
    """The steady state at the record's first sample df0 [pu] (docs/model.md section 5): every
    governor at the opening that -df0 asks of it (``governor.steady_state``), each plant at
    rest at its governor's opening, the grid inverse's pole at the net power D df0 that holds
    df0 steady, and the closed loop at df0 with the load that the reference governor's power
    then implies. A record that starts off 50 Hz thus starts without a transient."""
    df0 = jnp.asarray(df0, jnp.float64)
    by, T = ri.mc.by, ri.temperature

    def at_rest(p):
        return gv.steady_state(p, cfg.step, -df0, by, T)

    open_ = at_rest(ri.p) if cfg.open_loop else None
    loop = None
    if cfg.closed_loop:
        ref, gov = at_rest(ri.ref), at_rest(ri.p)
        loop = ClosedLoop(ref, _plant_at_rest(ref.z, ri.gc), ri.grid.d * df0, gov,
                          _plant_at_rest(gov.z, ri.gc), df0)
    power = "power" in cfg.outputs
    return SimState(
        df0, open_, cfg.indicators.init(open_.z) if cfg.open_loop else None, loop,
        mt.moments_init() if cfg.closed_loop else None, mt.moments_init(),
        _plant_at_rest(open_.z, ri.gc) if power else None,
        mt.band_init() if cfg.band else None,
    )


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


def _interval(ri: RunInputs, cfg: SimConfig, s: SimState, xs, stacked: bool = True):
    """All integration steps of one input interval [t_i, t_{i+1}): the one body of every scan.

    Each step runs the governors (open loop, reference, closed loop: independent within a
    step, each reading only its own state and the previous step's frequency), then the
    reference's plant and the grid inverse, the closed loop's plant and grid
    (``model.loop``), and at every output sample the movement indicators and what
    ``cfg.outputs`` records.

    - With ``stacked`` the governors run as one governor on vectors of their number (delay
      buffers [L, G]): fewer, wider operations (one setting). Under vmap over settings
      (batch.py) ``stacked=False`` keeps each governor apart: the reference governor does
      not depend on the settings and stays unbatched, and the others are vectors over the
      batch (stacking them would make a minor axis of 2).
    - Inside the interval the delay buffers are rings updated in place
      (``governor.governor_step_ring``); they are oldest-first again at the interval's end,
      so the state between intervals is the governor's plain layout.

    Returns (state, {output: [n_out]} or None).
    """
    s, f1, valid, value = _interval_start(cfg, s, xs)
    n = cfg.n_sub
    ln = cfg.step.buffer_len
    groups = _lane_groups(cfg, stacked)
    state = {"open": s.open, "ref": s.loop.ref if cfg.closed_loop else None,
             "gov": s.loop.gov if cfg.closed_loop else None}
    par = {"open": (ri.p, ri.c), "ref": (ri.ref, ri.ref_c), "gov": (ri.p, ri.c)}
    gs = tuple(_stack([state[n] for n in grp]) for grp in groups)
    pcs = tuple((_stack([par[n][0] for n in grp]), _stack([par[n][1] for n in grp]))
                for grp in groups)
    taps0 = tuple(gv.ring_taps(g.buf, 0, cfg.step, ri.mc) for g in gs)
    loop = s.loop
    carry0 = (gs, taps0, s.mov) + ((loop.q_ref, loop.w_f, loop.q, loop.df)
                                   if cfg.closed_loop else (None,) * 4) + (s.unit,)
    unit_grid = ri.grid._replace(k=1.0) if s.unit is not None else None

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
        out = dict(df_meas=fm, df_cl=df) if sample else None
        if cfg.closed_loop:
            q_ref, w_f, dpl = grid_inverse_step(q_ref, w_f, y["ref"], fm, value(jj + 1), ri.grid,
                                                ri.gc)
            q, df = plant_grid_step(q, df, y["gov"], dpl, ri.grid, ri.gc)
            if sample:
                out.update(y_ref=y["ref"], y_cl=y["gov"], dpl=dpl)
        if unit is not None:
            # the unit's own power (turbine gain 1, pu of its rating) on the open-loop GVO
            unit, pw = gr.plant_step(unit, y["open"], unit_grid, ri.gc)
            if sample:
                out["power"] = pw
        if sample and cfg.open_loop:
            out["y_open"] = y["open"]
        rec = {k: out[k] for k in cfg.outputs} if (sample and cfg.outputs) else None
        return (tuple(new_gs), tuple(new_taps), mov, q_ref, w_f, q, df, unit), rec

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


def run_chunk(ri: RunInputs, cfg: SimConfig, s: SimState, xs, *, stacked: bool = True,
              checkpoint_intervals: bool = False):
    """Scan over one chunk of input intervals; xs = (next values [n], valid mask [n]).
    Returns (state, {output: [n, n_out]} or None).

    ``stacked=False``: the arrangement to vmap over settings (each governor apart, so that the
    reference governor stays unbatched; see ``_interval``), same results.
    ``checkpoint_intervals``: rematerialise each interval in reverse mode, so that the chunk's
    scan stores one carry per interval instead of every step's residuals.
    """
    body = partial(_interval, ri, cfg, stacked=stacked)
    if checkpoint_intervals:
        body = jax.checkpoint(body)
    return jax.lax.scan(body, s, xs)


@partial(jax.jit, static_argnames=("cfg",))
def run_chunk_jit(ri, s, xs, cfg):
    """``run_chunk`` compiled (one setting): (state, outputs flattened to [n * n_out] or
    None)."""
    s, outs = run_chunk(ri, cfg, s, xs)
    return s, (None if outs is None else {k: v.reshape(-1) for k, v in outs.items()})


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
