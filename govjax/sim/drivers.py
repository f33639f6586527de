"""The drivers of the scan (``govjax.sim.engine``): ``simulate`` (one setting, a whole record,
its indicators), ``trace`` (time series over a window), ``simulate_traced`` (the whole run as
one traceable function: jit, grad, jvp, vmap), and ``validate_inputs``, the one check of a
driver's inputs that every driver (batch, time-parallel, segments, sensitivities) goes through.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import partial
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ..model.governor import GovernorParams, Mechanics, validate_settings
from ..model.grid import GridParams
from ..model.numerics import Numerics
from . import indicators as mt
from . import wear as wr
from .engine import (F0, SimConfig, SimState, chunk_record, finalize, initial_state, is_traced,
                     make_config, record_chunk, record_intervals, run_chunk, run_chunk_jit,
                     run_chunk_wear, run_inputs)


def validate_inputs(df, params: GovernorParams, mech: Mechanics, interval_s: float) -> np.ndarray:
    """Check a driver's inputs; returns ``df`` as a float64 array.

    ``df``: a finite 1-D record of deviations [pu] with at least two samples; ``params``: one
    setting, or a batch (``GovernorParams`` of 1-D arrays, checked one by one); ``mech``: the
    actuator; ``interval_s`` > 0 [s]. Raises ValueError naming the problem.
    """
    if not isinstance(params, GovernorParams):
        raise TypeError(f"params must be a GovernorParams (e.g. GovernorParams(kp=2.0, "
                        f"ki=0.8333)), got {type(params).__name__}")
    if not isinstance(mech, Mechanics):
        raise TypeError(f"mech must be a Mechanics (e.g. Mechanics(ty=0.25)), got "
                        f"{type(mech).__name__}")
    if isinstance(interval_s, (str, bytes, bool)) or not np.isscalar(interval_s) and \
            np.ndim(interval_s) != 0:
        raise TypeError(f"interval_s must be a number of seconds, got {interval_s!r}")
    if np.ndim(params.kp) == 0:
        validate_settings(params, mech)
    else:
        for i in range(np.shape(params.kp)[0]):
            try:
                validate_settings(GovernorParams(*[c[i] for c in params]), mech if i == 0 else None)
            except ValueError as e:
                raise ValueError(f"setting {i}: {e}") from None
    if not (math.isfinite(interval_s) and interval_s > 0):
        raise ValueError(f"interval_s = {interval_s} must be > 0 s (the record's sampling interval)")
    df = as_record(df)
    if not np.all(np.isfinite(df)):
        bad = int(np.flatnonzero(~np.isfinite(df))[0])
        raise ValueError(f"the frequency record has NaN/inf (first at sample {bad}); fill or "
                         "interpolate gaps when loading (govjax.data.load_frequency)")
    if np.max(np.abs(df)) > 0.02:
        raise ValueError("df must be a deviation in pu ((f - 50) / 50); got values up to "
                         f"{np.max(np.abs(df)):.3g} pu ({np.max(np.abs(df)) * 50:.3g} Hz): "
                         "did you pass Hz?")
    return df


def as_record(df) -> np.ndarray:
    """``df`` as a 1-D float64 array of at least two samples (TypeError/ValueError naming what
    is wrong otherwise)."""
    if df is None or isinstance(df, (str, bytes)):
        raise TypeError("df must be a 1-D array of frequency deviations [pu], (f - 50) / 50, one "
                        f"per sample; got {type(df).__name__}")
    raw = np.asarray(df)
    if raw.dtype.kind not in "biuf":
        raise TypeError("df must hold numbers: a 1-D array of frequency deviations [pu], "
                        f"(f - 50) / 50; got an array of {raw.dtype} (convert it with "
                        "np.asarray(df, float) or read the file with govjax.data)")
    if raw.ndim != 1:
        raise ValueError(f"df must be 1-D (one frequency deviation per sample); got shape "
                         f"{raw.shape}: pass one column, e.g. df[:, 0] or np.ravel(df)")
    if raw.size < 2:
        raise ValueError(f"the frequency record needs at least two samples; got {raw.size}")
    return raw.astype(np.float64)


class SimResult(NamedTuple):
    """Indicators of one run (floats; arrays with a leading axis for a batch of settings)."""

    distance_pu: Any
    movements: Any
    raw_distance_pu: Any
    freq_mean_offset_hz: Any
    freq_std_hz: Any
    measured_mean_offset_hz: Any
    measured_std_hz: Any
    duration_s: float
    freq_minutes_outside_band: Any = math.nan
    """Minutes of the closed loop's frequency outside 49.9-50.1 Hz, counted at the input
    samples (NaN where not counted: ``SimConfig.band``)."""
    measured_minutes_outside_band: Any = math.nan
    """The same of the measured frequency, at the same readings."""
    damage_proxy: Any = math.nan
    """Smooth mode's differentiable proxy of the GVO's rainflow damage sum D_M [pu^M]
    (``indicators.damage_proxy_step``; NaN unless its exponent M was set)."""


def summarize(cfg: SimConfig, s: SimState, duration_s: float) -> SimResult:
    """The indicators of a finished state (``engine.finalize``, or merged chunks)."""
    nan = jnp.nan
    band = _band_minutes(cfg, s)
    dist, amount, raw = cfg.indicators.summary(s.mov) if cfg.open_loop else (nan, nan, nan)
    if cfg.closed_loop:
        mean, std = mt.mean_std(s.freq)
        off = -mean
    else:
        off = std = nan
    mmean, mstd = mt.mean_std(s.meas)
    dmg = cfg.indicators.damage(s.mov) if cfg.open_loop else nan
    return SimResult(dist, amount, raw, off, std, -mmean, mstd, duration_s, *band, dmg)


def _band_minutes(cfg: SimConfig, s: SimState) -> tuple:
    """(closed loop, measured) minutes outside the band: each counted reading stands for one
    input interval."""
    if not cfg.band:
        return jnp.nan, jnp.nan
    minutes = cfg.n_sub * cfg.step.dt / 60.0
    sim = s.band.sim * minutes if cfg.closed_loop else jnp.nan
    return sim, s.band.meas * minutes


def check_mode(mode: str, temperature) -> None:
    """``mode`` is "exact" or "smooth"; in smooth mode ``temperature`` (the corners' width [pu])
    is a positive finite number (ValueError naming the fix otherwise)."""
    if mode not in ("exact", "smooth"):
        raise ValueError(f"mode must be 'exact' or 'smooth', got {mode!r}")
    if mode == "smooth" and not is_traced(temperature):
        t = float(temperature)
        if not (t > 0 and math.isfinite(t)):
            raise ValueError(f"temperature = {temperature} must be > 0 pu in smooth mode (the "
                             "corners' width, e.g. 1e-6)")


def _prepare(df, interval_s, numerics, params=GovernorParams(), mech=Mechanics()):
    """``validate_inputs``, then the record as chunks of input intervals (``chunk_record``)."""
    df = validate_inputs(df, params, mech, interval_s)
    return df, chunk_record(df, numerics.chunk_intervals)


def _advance(ri, cfg, s, nxt, valid, progress=False, desc="simulating"):
    it = range(nxt.shape[0])
    if progress and nxt.shape[0] > 1:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=desc, unit="chunk", leave=False)
    for i in it:
        s = run_chunk_jit(ri, s, (jnp.asarray(nxt[i]), jnp.asarray(valid[i])), cfg)
    return s


def simulate(df, params: GovernorParams = GovernorParams(), *, interval_s: float = 1.0,
             numerics: Numerics = Numerics(), mech: Mechanics = Mechanics(),
             grid: GridParams = GridParams(), mode: str = "exact", temperature: float = 0.0,
             open_loop: bool = True, closed_loop: bool = True, progress: bool = False,
             reference: GovernorParams = GovernorParams(), wear=False,
             damage_exponent: float = 0.0) -> SimResult:
    """Simulate one setting over a record of frequency deviations ``df`` [pu], every ``interval_s``.

    Returns the movement indicators of the open-loop governor and the statistics of the
    closed-loop frequency (both accumulated inside the scan), with the minutes outside
    49.9-50.1 Hz. ``wear``: True (or a ``wear.WearSpec``) adds the rainflow counts of the GVO
    and of the unit's power (``WearSimResult.wear``, see ``wear_spec``); ``damage_exponent``
    M > 0 in smooth mode adds the differentiable damage proxy (``SimResult.damage_proxy``). ``reference``: the settings in
    service when ``df`` was measured (the grid inverse's reference governor; default Table 1).
    ``mech`` and ``grid`` are traced: a new value does not recompile.

    >>> import numpy as np, govjax
    >>> t = np.arange(601.0)
    >>> df = 0.00035 * np.sin(2 * np.pi * t / 60)
    >>> r = govjax.simulate(df)
    >>> round(float(r.distance_pu), 3) > 0
    True
    """
    check_mode(mode, temperature)
    df, (nxt, valid) = _prepare(df, interval_s, numerics, params, mech)
    cfg = replace(make_config(interval_s, numerics, mode, open_loop, closed_loop, mech),
                  band=True)
    if damage_exponent:
        cfg = with_damage_proxy(cfg, damage_exponent)
    spec = wear_spec(wear, numerics)
    if spec is not None:
        cfg = _wear_config(cfg)
    ri = run_inputs(params, cfg, temperature, mech=mech, grid=grid, reference=reference)
    s = initial_state(cfg, df[0], grid)
    if spec is None:
        s = _advance(ri, cfg, s, nxt, valid, progress)
    else:
        s, counts = _advance_wear(ri, cfg, s, nxt, valid, spec, progress)
    s = finalize(cfg, s)
    r = jax.tree_util.tree_map(
        lambda v: float(v) if isinstance(v, jax.Array) else v,
        summarize(cfg, s, (df.size - 1) * interval_s))
    if spec is None:
        return r
    return WearSimResult(*r, wear=_wear_block(counts, spec, numerics, grid))


def trace(df, params: GovernorParams = GovernorParams(), *, start_s: float = 0.0,
          duration_s: float = 3600.0, interval_s: float = 1.0, numerics: Numerics = Numerics(),
          mech: Mechanics = Mechanics(), grid: GridParams = GridParams(), mode: str = "exact",
          temperature: float = 0.0, reference: GovernorParams = GovernorParams()) -> dict:
    """Time series at the output step over a window (e.g. an hour, paper Figures 4 and 8).

    The record is simulated from its start (so the window starts from the true state); only
    the window's samples are stored. Returns numpy arrays: ``t_s`` (from the record's start),
    ``f_meas_hz``, ``y_open`` (GVO driven by the measured frequency), ``y_ref`` (defaults),
    ``y_cl`` and ``f_cl_hz`` (closed loop) and ``dpl`` (load disturbance, pu). ``y_ref`` is the
    reference governor's (``reference``, the settings in service).
    """
    check_mode(mode, temperature)
    df = validate_inputs(df, params, mech, interval_s)
    i0 = int(round(start_s / interval_s))
    n_win = int(round(duration_s / interval_s))
    if i0 < 0 or n_win < 1 or i0 + n_win >= df.size:
        raise ValueError(f"window {start_s} s + {duration_s} s is outside the record "
                         f"(0 to {(df.size - 1) * interval_s} s)")
    cfg = make_config(interval_s, numerics, mode, True, True, mech)
    ri = run_inputs(params, cfg, temperature, mech=mech, grid=grid, reference=reference)
    s = initial_state(cfg, df[0], grid)
    if i0 > 0:
        _, (nxt, valid) = _prepare(df[: i0 + 1], interval_s, numerics)
        s = _advance(ri, cfg, s, nxt, valid)
    rcfg = replace(cfg, record=True)
    xs = (jnp.asarray(df[i0 + 1: i0 + n_win + 1]), jnp.ones(n_win, bool))
    _, out = record_chunk(ri, s, xs, rcfg)
    out = {k: np.asarray(v) for k, v in out.items()}
    n = out["df_meas"].size
    res = dict(t_s=(i0 + np.arange(n) / cfg.n_out) * interval_s,
               f_meas_hz=F0 * (1 + out["df_meas"]), y_open=out["y_open"], y_ref=out["y_ref"],
               y_cl=out["y_cl"], f_cl_hz=F0 * (1 + out["df_cl"]), dpl=out["dpl"])
    return res


def simulate_traced(params: GovernorParams, df, cfg: SimConfig, temperature=0.0, *,
                    chunk_intervals: int = 3600, checkpoint: bool = False,
                    mech: Mechanics = Mechanics(), grid: GridParams = GridParams(),
                    reference: GovernorParams = GovernorParams()) -> SimResult:
    """Whole-run simulation as one traceable function (jit, grad, jvp, vmap over params and
    over the traced constants ``mech``, ``grid`` and ``reference``, as in ``simulate``).

    The record is reshaped to [n_chunks, chunk] and scanned chunk by chunk; with
    ``checkpoint=True`` each chunk is rematerialised in reverse mode, so memory grows with
    n_chunks + chunk instead of their product (choose chunk ~ sqrt(n) for sqrt growth).
    """
    df = jnp.asarray(df, jnp.float64)
    n = df.shape[0] - 1
    chunk = max(1, min(chunk_intervals, n))
    n_chunks = -(-n // chunk)
    pad = n_chunks * chunk - n
    nxt = jnp.concatenate([df[1:], jnp.full((pad,), df[-1])]).reshape(n_chunks, chunk)
    valid = jnp.concatenate([jnp.ones(n, bool), jnp.zeros(pad, bool)]).reshape(n_chunks, chunk)
    ri = run_inputs(params, cfg, temperature, mech=mech, grid=grid, reference=reference)

    body = partial(run_chunk, ri, cfg, checkpoint_intervals=checkpoint)
    if checkpoint:
        # two levels: chunk carries in the outer scan, interval carries inside a chunk. Each
        # loop's state stays small (XLA's CPU backend runs large-state while loops on a much
        # slower path), at the price of one more forward recomputation.
        body = jax.checkpoint(body)

    def outer(s, xs):
        return body(s, xs), None

    s, _ = jax.lax.scan(outer, initial_state(cfg, df[0], ri.grid), (nxt, valid))
    s = finalize(cfg, s)
    return summarize(cfg, s, n * cfg.n_sub * cfg.step.dt)


def result_dict(r: SimResult) -> dict:
    d = dict(distance_pu=r.distance_pu, movements=r.movements,
             raw_distance_pu=r.raw_distance_pu, freq_mean_offset_hz=r.freq_mean_offset_hz,
             freq_std_hz=r.freq_std_hz, measured_mean_offset_hz=r.measured_mean_offset_hz,
             measured_std_hz=r.measured_std_hz, duration_s=r.duration_s,
             freq_minutes_outside_band=r.freq_minutes_outside_band,
             measured_minutes_outside_band=r.measured_minutes_outside_band)
    if getattr(r, "wear", None) is not None:
        d["wear"] = r.wear
    return d


def simulate_gvo(df, params: GovernorParams = GovernorParams(), *, interval_s: float = 1.0,
                 numerics: Numerics = Numerics(), mech: Mechanics = Mechanics(),
                 mode: str = "exact", temperature=0.0) -> jnp.ndarray:
    """The open-loop governor's GVO [pu of stroke] driven by the measured ``df`` [pu] (paper
    Figure 4), sampled at the output step: sample j is the GVO at t = j * output_step [s] from
    the record's start, (n - 1) * interval_s / output_step samples for n input samples. No
    grid: the governor under study alone, in open loop.

    For calibration against a measured GVO: a jit-compatible function of ``df``, ``params``,
    ``mech`` and ``temperature``, differentiable (``jax.grad``, ``jvp``) with respect to the
    settings and the actuator in smooth mode (and where defined in exact mode). It runs the
    simulator's engine in record mode (the one scan, open loop only) and keeps every sample,
    and reverse mode stores every integration step: meant for short records (hours), not for
    the weeks that ``simulate`` accumulates (each interval is rematerialised in reverse mode:
    one stored state per input interval). The actuator is checked where its values are concrete;
    traced, a delay beyond ``numerics.max_delay`` is held at that maximum.
    """
    if not is_traced(df):
        validate_inputs(df, GovernorParams(), Mechanics(), interval_s)
    if not (is_traced(params) or is_traced(mech)):
        validate_settings(params, mech)
    cfg = replace(make_config(interval_s, numerics, mode, True, False, mech), record=True)
    df = jnp.asarray(df, jnp.float64)
    ri = run_inputs(params, cfg, temperature, mech=mech)
    xs = (df[1:], jnp.ones(df.shape[0] - 1, bool))
    # one carry per interval is kept for reverse mode (each interval recomputed)
    _, outs = record_intervals(ri, cfg, initial_state(cfg, df[0], ri.grid), xs,
                               checkpoint=True)
    return outs["y_open"].reshape(-1)



WearSimResult = NamedTuple("WearSimResult", [(k, Any) for k in SimResult._fields]
                           + [("wear", dict)])
WearSimResult.__doc__ = """``SimResult``'s fields (same names, same order), then ``wear``:
{"gvo": block, "power": block}, each ``wear.wear_dict`` (cycles, damage_sum, range_histogram,
threshold_pu, signal)."""


def wear_spec(wear, numerics: Numerics):
    """The rainflow spec that ``simulate``'s ``wear`` asks for: None (False), the numerics'
    threshold with the default exponents (True), or the ``wear.WearSpec`` given."""
    if wear is False or wear is None:
        return None
    if wear is True:
        return wr.WearSpec(threshold=float(numerics.threshold))
    if not isinstance(wear, wr.WearSpec):
        raise ValueError(f"wear must be True, False or a govjax.sim.wear.WearSpec, got {wear!r}")
    return wear


def with_damage_proxy(cfg: SimConfig, exponent: float) -> SimConfig:
    """``cfg`` whose smooth indicators also accumulate the damage proxy of exponent M."""
    if cfg.step.mode == "exact":
        raise ValueError("the damage proxy is smooth mode's (mode='smooth'); exact mode counts "
                         "the rainflow cycles themselves (wear=True)")
    if not (math.isfinite(exponent) and exponent >= 1):
        raise ValueError(f"damage exponent M = {exponent} must be >= 1")
    return replace(cfg, indicators=mt.indicators_for("smooth", damage_exponent=exponent))


def _wear_config(cfg: SimConfig) -> SimConfig:
    if not (cfg.open_loop and cfg.fast):
        raise ValueError("wear counts need the open-loop governor (open_loop=True)")
    return replace(cfg, wear=True)


def _advance_wear(ri, cfg, s, nxt, valid, spec, progress=False):
    """``_advance`` that also counts the rainflow cycles of each chunk's GVO and unit power at
    the output step, carrying the residue: only one chunk of samples is ever held. Returns
    (state, (GVO count, power count)), both from the steady state 0 at the record's start."""
    it = range(nxt.shape[0])
    if progress and nxt.shape[0] > 1:
        from tqdm.auto import tqdm

        it = tqdm(it, desc="simulating (wear)", unit="chunk", leave=False)
    cy, cp = wr.rainflow_init(spec, 0.0), wr.rainflow_init(spec, 0.0)
    for i in it:
        s, y, pw = run_chunk_wear(ri, s, (jnp.asarray(nxt[i]), jnp.asarray(valid[i])), cfg)
        keep = np.asarray(valid[i])
        cy = wr.rainflow_feed(cy, np.asarray(y)[keep], spec)
        cp = wr.rainflow_feed(cp, np.asarray(pw)[keep], spec)
    return s, (wr.rainflow_finish(cy, spec), wr.rainflow_finish(cp, spec))


def _wear_block(counts, spec, numerics: Numerics, grid: GridParams) -> dict:
    step = numerics.output_step
    return dict(
        gvo=wr.wear_dict(counts[0], spec,
                         "guide-vane opening of the governor under study driven by the "
                         f"measured frequency [pu of stroke], sampled every {step:g} s from its "
                         "steady state at the record's start"),
        power=wr.wear_dict(counts[1], spec,
                           "the unit's mechanical power from that opening, (1 - Tw s) / "
                           f"(1 + 0.5 Tw s) with Tw = {float(grid.tw):g} s [pu of the unit's "
                           f"rating], sampled every {step:g} s; the same threshold in pu"))
