"""The drivers of the one scan (``govjax.sim.engine``) over one uninterrupted array of input.

- ``run``: the host-side loop over a record's chunks, one compiled chunk reused, with a
  progress bar; what the configuration records at the output samples goes to a callback
  (rainflow counts, traces), never into a record-long array;
- ``simulate_array``: one setting over one array, its indicators (``SimResult``);
- ``trace_array``: time series over a window;
- ``simulate_traced``: the whole run as one traceable function (jit, grad, jvp, vmap): the
  building block of gradients, the tuner's proxy and fleets;
- ``simulate_gvo``: the open-loop GVO at every output sample, traceable (calibration);
- ``validate_inputs``: the one check of a driver's inputs.

Records, their reading and their segments are ``govjax.sim.study``'s: its ``Study`` is what
users and commands call; these functions take the scan's input as it is.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from ..model.governor import GovernorParams, Mechanics, validate_settings
from ..model.numerics import Numerics
from ..model.plant import PlantConstants, constants_of
from . import indicators as mt
from . import wear as wr
from .engine import (F0, SimConfig, SimState, chunk_record, finalize, initial_state, is_traced,
                     make_config, run_chunk, run_chunk_jit, run_inputs)


SCAN_NUMERICS = Numerics(input_interp="linear")
"""The default numerics of the array-level drivers here: their input is the scan's, already
read (a ``Study`` decides the reading of a record and hands its numerics down)."""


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
                         "interpolate gaps when loading (govjax.data.read_frequency)")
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
    """The result of one run: the indicators of a setting over a record (floats; arrays with a
    leading axis for a batch of settings), the same type from every entry and command.

    ``duration_s`` is the time from the first sample to the last, summed over the segments
    simulated (gaps excluded): (n - 1) x interval for one uninterrupted record of n samples.
    """

    distance_pu: Any
    """GV movement distance [pu of stroke = strokes] of the movements above the threshold."""
    movements: Any
    """Movement amount (an integer in exact mode; the smooth count in smooth mode)."""
    raw_distance_pu: Any
    """Sum of |dy| over all output samples, no threshold [pu]."""
    freq_mean_offset_hz: Any
    """50 Hz minus the closed loop's mean frequency [Hz]."""
    freq_std_hz: Any
    """Standard deviation of the closed loop's frequency [Hz], at the input samples."""
    measured_mean_offset_hz: Any
    """50 Hz minus the mean of the input as the simulation reads it [Hz]."""
    measured_std_hz: Any
    """Standard deviation of the input as the simulation reads it [Hz]."""
    duration_s: float
    """First sample to last, summed over the simulated segments [s]."""
    freq_minutes_outside_band: Any = math.nan
    """Minutes of the closed loop's frequency outside 49.9-50.1 Hz, counted at the input
    samples (NaN where not counted)."""
    measured_minutes_outside_band: Any = math.nan
    """The same of the measured frequency, at the same readings."""
    damage_proxy: Any = math.nan
    """Smooth mode's differentiable proxy of the GVO's rainflow damage sum D_M [pu^M]
    (``indicators.damage_proxy_step``; NaN unless its exponent M was set)."""
    wear: Optional[dict] = None
    """Rainflow counts {"gvo": block, "power": block} (``wear.wear_dict``), when asked for."""
    mode: str = "exact"
    """The mode simulated ("exact" or "smooth")."""
    segments: tuple = ()
    """One dict per simulated segment (its start, samples, duration_s and indicators) when
    long gaps split the record; empty for one uninterrupted record."""
    skipped: tuple = ()
    """Segments left out (shorter than the shortest simulated), each with the reason."""

    def as_dict(self) -> dict:
        """The indicators as a result's JSON has them: ``movements`` an integer in exact mode,
        ``wear`` and ``segments`` where present."""
        d = {k: getattr(self, k) for k in INDICATORS}
        d["duration_s"] = self.duration_s
        if self.mode == "exact" and np.ndim(self.movements) == 0 and \
                math.isfinite(float(self.movements)):
            d["movements"] = int(round(float(self.movements)))
        if self.wear is not None:
            d["wear"] = self.wear
        if self.segments or self.skipped:
            d["segments"] = dict(
                simulated=len(self.segments), skipped=len(self.skipped),
                merge="distance, amount, raw distance and minutes outside the band summed; "
                      "frequency mean and std merged from each segment's count, mean and std; "
                      "each segment simulated from the steady state at its own first sample",
                per_segment=list(self.segments), skipped_segments=list(self.skipped))
        return d


_DATA = ("distance_pu", "movements", "raw_distance_pu", "freq_mean_offset_hz", "freq_std_hz",
         "measured_mean_offset_hz", "measured_std_hz", "duration_s", "freq_minutes_outside_band",
         "measured_minutes_outside_band", "damage_proxy")
_META = ("wear", "mode", "segments", "skipped")


def _flatten(r):
    return tuple(getattr(r, k) for k in _DATA), tuple(getattr(r, k) for k in _META)


def _unflatten(meta, data):
    return SimResult(*data, *meta)


# a pytree whose numbers are traced (jit, vmap, grad) and whose descriptions are static
jax.tree_util.register_pytree_node(SimResult, _flatten, _unflatten)


INDICATORS = ("distance_pu", "movements", "raw_distance_pu", "freq_mean_offset_hz",
              "freq_std_hz", "measured_mean_offset_hz", "measured_std_hz",
              "freq_minutes_outside_band", "measured_minutes_outside_band")
"""The indicator fields of a ``SimResult`` that a JSON result prints."""


def summarize(cfg: SimConfig, s: SimState, duration_s: float) -> SimResult:
    """The indicators of a finished state ``s`` (``engine.finalize``) as a ``SimResult``.

    ``cfg``: the run's configuration (which loops ran, the mode, whether the band was
    counted: what was not simulated is NaN); ``duration_s``: the time from the first sample
    to the last [s], stored as it is."""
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
    return SimResult(dist, amount, raw, off, std, -mmean, mstd, duration_s, *band, dmg,
                     mode=cfg.step.mode if cfg.step.mode == "exact" else "smooth")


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


def _bar(n: int, progress: bool, desc: str):
    it = range(n)
    if progress and n > 1:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=desc, unit="chunk", leave=False)
    return it


def run(df: np.ndarray, params: GovernorParams, cfg: SimConfig, plant: PlantConstants, *,
        chunk_intervals: int, temperature=0.0, progress: bool = False, desc: str = "simulating",
        on_outputs: Optional[Callable] = None):
    """The host-side loop of one run over the (checked) array ``df``: from the steady state at
    ``df[0]``, chunk after chunk of one compiled function. ``on_outputs(outputs, keep)`` gets
    each chunk's recorded outputs ({name: [chunk * n_out]}) and which of them are real (the
    last chunk is padded). Returns the finished state (``engine.finalize``).

    ``params``: one setting (``GovernorParams``); ``cfg``: the scan's configuration
    (``engine.make_config``); ``plant``: the traced ``PlantConstants``; ``chunk_intervals``:
    input intervals per compiled chunk; ``temperature``: the smooth corners' width [pu] (0 in
    exact mode); ``progress``: show a progress bar over the chunks, labelled ``desc``."""
    nxt, valid = chunk_record(df, chunk_intervals)
    ri = run_inputs(params, cfg, temperature, plant)
    s = initial_state(cfg, df[0], ri)
    for i in _bar(nxt.shape[0], progress, desc):
        s, outs = run_chunk_jit(ri, s, (jnp.asarray(nxt[i]), jnp.asarray(valid[i])), cfg)
        if on_outputs is not None:
            on_outputs({k: np.asarray(v) for k, v in outs.items()},
                       np.repeat(np.asarray(valid[i]), cfg.n_out))
    return finalize(cfg, s)


def simulate_array(df, params: GovernorParams = GovernorParams(), *, interval_s: float = 1.0,
                   numerics: Numerics = SCAN_NUMERICS, plant=PlantConstants(),
                   mode: str = "exact", temperature: float = 0.0, open_loop: bool = True,
                   closed_loop: bool = True, progress: bool = False, wear=None,
                   damage_exponent: float = 0.0) -> SimResult:
    """One setting over one uninterrupted array of deviations ``df`` [pu], sampled every
    ``interval_s`` and read between samples as ``numerics.input_interp`` (``hold`` or
    ``linear``) says. The movement indicators of the open-loop governor and the statistics of
    the closed-loop frequency, accumulated in the scan, with the minutes outside 49.9-50.1 Hz;
    ``wear`` (a ``wear.WearSpec``, or True) adds the rainflow counts of the GVO and of the
    unit's power; ``damage_exponent`` M >= 1 in smooth mode the differentiable damage proxy.
    ``plant``: a Plant or PlantConstants (traced: a new value does not recompile).

    ``params``: the setting (default Table 1's); ``interval_s``: the sampling interval [s];
    ``mode``: exact or smooth; ``temperature``: the smooth corners' width [pu] (must be > 0 in
    smooth mode; default 0); ``open_loop``: simulate the governor under study on the measured
    frequency (the movement indicators; NaN without it, and needed for ``wear``);
    ``closed_loop``: simulate the closed loop (the frequency statistics; NaN without it);
    ``progress``: show a progress bar over the chunks."""
    check_mode(mode, temperature)
    plant = constants_of(plant)
    df = validate_inputs(df, params, plant.actuator, interval_s)
    cfg = replace(make_config(interval_s, numerics, mode, open_loop, closed_loop,
                              plant.actuator), band=True)
    if damage_exponent:
        cfg = with_damage_proxy(cfg, damage_exponent)
    spec = wear_spec(wear, numerics)
    counts = None
    if spec is not None:
        if not open_loop:
            raise ValueError("wear counts need the open-loop governor (open_loop=True)")
        cfg = cfg.recording("y_open", "power")
        counts = _RainflowPair(spec)
    s = run(df, params, cfg, plant, chunk_intervals=numerics.chunk_intervals,
            temperature=temperature, progress=progress,
            desc="simulating (wear)" if spec else "simulating",
            on_outputs=None if counts is None else counts.feed)
    r = jax.tree_util.tree_map(lambda v: float(v) if isinstance(v, jax.Array) else v,
                               summarize(cfg, s, (df.size - 1) * interval_s))
    if mode == "exact" and math.isfinite(r.movements):
        r = r._replace(movements=int(round(r.movements)))   # a count in exact mode
    if counts is None:
        return r
    return r._replace(wear=counts.result(numerics, plant.grid))


def trace_array(df, params: GovernorParams = GovernorParams(), *, start_s: float = 0.0,
                duration_s: float = 3600.0, interval_s: float = 1.0,
                numerics: Numerics = SCAN_NUMERICS, plant=PlantConstants(), mode: str = "exact",
                temperature: float = 0.0) -> dict:
    """Time series at the output step over a window (e.g. an hour, paper Figures 4 and 8).

    The array is simulated from its start (so the window starts from the true state); only
    the window's samples are kept. Returns numpy arrays: ``t_s`` (from the array's start),
    ``f_meas_hz``, ``y_open`` (GVO driven by the measured frequency), ``y_ref`` (the settings in
    service), ``y_cl`` and ``f_cl_hz`` (closed loop) and ``dpl`` (load disturbance, pu).

    ``df``: one uninterrupted array of deviations [pu], sampled every ``interval_s`` [s];
    ``params``: the setting under study (default Table 1's); ``start_s``, ``duration_s``: the
    window [s from the array's first sample] (default the first hour), which must end at or
    before the array's last sample; ``numerics``: the steps and the scan's reading (``hold`` or
    ``linear``); ``plant``: a Plant or PlantConstants; ``mode``: exact or smooth;
    ``temperature``: the smooth corners' width [pu] (> 0 in smooth mode; default 0).
    """
    check_mode(mode, temperature)
    plant = constants_of(plant)
    df = validate_inputs(df, params, plant.actuator, interval_s)
    i0 = int(round(start_s / interval_s))
    n_win = int(round(duration_s / interval_s))
    if i0 < 0 or n_win < 1 or i0 + n_win >= df.size:
        raise ValueError(f"window {start_s} s + {duration_s} s is outside the record "
                         f"(0 to {(df.size - 1) * interval_s} s)")
    cfg = make_config(interval_s, numerics, mode, True, True, plant.actuator)
    rcfg = cfg.recording("df_meas", "y_open", "y_ref", "y_cl", "df_cl", "dpl")
    ri = run_inputs(params, cfg, temperature, plant)
    s = initial_state(cfg, df[0], ri)
    if i0 > 0:
        nxt, valid = chunk_record(df[: i0 + 1], numerics.chunk_intervals)
        for i in range(nxt.shape[0]):
            s, _ = run_chunk_jit(ri, s, (jnp.asarray(nxt[i]), jnp.asarray(valid[i])), cfg)
    xs = (jnp.asarray(df[i0 + 1: i0 + n_win + 1]), jnp.ones(n_win, bool))
    _, out = run_chunk_jit(ri, s, xs, rcfg)
    out = {k: np.asarray(v) for k, v in out.items()}
    n = out["df_meas"].size
    return dict(t_s=(i0 + np.arange(n) / cfg.n_out) * interval_s,
                f_meas_hz=F0 * (1 + out["df_meas"]), y_open=out["y_open"], y_ref=out["y_ref"],
                y_cl=out["y_cl"], f_cl_hz=F0 * (1 + out["df_cl"]), dpl=out["dpl"])


def simulate_traced(params: GovernorParams, df, cfg: SimConfig, temperature=0.0, *,
                    chunk_intervals: int = 3600, checkpoint: bool = False,
                    plant=PlantConstants(), stacked: bool = True) -> SimResult:
    """Whole-run simulation as one traceable function (jit, grad, jvp, vmap over ``params``,
    over the traced ``plant`` constants and over ``df``).

    The record is reshaped to [n_chunks, chunk] and scanned chunk by chunk; with
    ``checkpoint=True`` each chunk is rematerialised in reverse mode, so memory grows with
    n_chunks + chunk instead of their product (choose chunk ~ sqrt(n) for sqrt growth).
    ``stacked=False``: the arrangement for a vmap over settings (``engine._interval``).

    ``params``: the setting (traced); ``df``: the deviations [pu], unchecked; ``cfg``: the
    scan's configuration (``engine.make_config``); ``temperature``: the smooth corners' width
    [pu] (0 in exact mode); ``chunk_intervals``: input intervals per chunk (default 3600,
    at most the record's). The result's ``duration_s`` is the simulated time [s].
    """
    plant = constants_of(plant)
    df = jnp.asarray(df, jnp.float64)
    n = df.shape[0] - 1
    chunk = max(1, min(chunk_intervals, n))
    n_chunks = -(-n // chunk)
    pad = n_chunks * chunk - n
    nxt = jnp.concatenate([df[1:], jnp.full((pad,), df[-1])]).reshape(n_chunks, chunk)
    valid = jnp.concatenate([jnp.ones(n, bool), jnp.zeros(pad, bool)]).reshape(n_chunks, chunk)
    ri = run_inputs(params, cfg, temperature, plant)

    def body(s, xs):
        return run_chunk(ri, cfg, s, xs, stacked=stacked, checkpoint_intervals=checkpoint)[0]

    if checkpoint:
        # two levels: chunk carries in the outer scan, interval carries inside a chunk. Each
        # loop's state stays small (XLA's CPU backend runs large-state while loops on a much
        # slower path), at the price of one more forward recomputation.
        body = jax.checkpoint(body)

    s, _ = jax.lax.scan(lambda s, xs: (body(s, xs), None), initial_state(cfg, df[0], ri),
                        (nxt, valid))
    return summarize(cfg, finalize(cfg, s), n * cfg.n_sub * cfg.step.dt)


def simulate_gvo(df, params: GovernorParams = GovernorParams(), *, interval_s: float = 1.0,
                 numerics: Numerics = SCAN_NUMERICS, mech: Mechanics = Mechanics(),
                 mode: str = "exact", temperature=0.0) -> jnp.ndarray:
    """The open-loop governor's GVO [pu of stroke] driven by the measured ``df`` [pu] (paper
    Figure 4), sampled at the output step: sample j is the GVO at t = j * output_step [s] from
    the record's start, (n - 1) * interval_s / output_step samples for n input samples, from the
    steady state at ``df[0]``. No grid: the governor under study alone, in open loop.

    For calibration against a measured GVO: a jit-compatible function of ``df``, ``params``,
    ``mech`` and ``temperature``, differentiable (``jax.grad``, ``jvp``) with respect to the
    settings and the actuator in smooth mode (and where defined in exact mode). It runs the
    one scan, open loop only, recording the GVO; reverse mode stores one state per input
    interval (each interval is rematerialised): meant for short records (hours), not for
    the weeks that a simulation accumulates. The actuator is checked where its values are
    concrete; traced, a delay beyond ``numerics.max_delay`` is held at that maximum.
    """
    if not is_traced(df):
        validate_inputs(df, GovernorParams(), Mechanics(), interval_s)
    if not (is_traced(params) or is_traced(mech)):
        validate_settings(params, mech)
    cfg = make_config(interval_s, numerics, mode, True, False, mech).recording("y_open")
    df = jnp.asarray(df, jnp.float64)
    ri = run_inputs(params, cfg, temperature, PlantConstants(actuator=mech))
    xs = (df[1:], jnp.ones(df.shape[0] - 1, bool))
    _, outs = run_chunk(ri, cfg, initial_state(cfg, df[0], ri), xs, checkpoint_intervals=True)
    return outs["y_open"].reshape(-1)


def wear_spec(wear, numerics: Numerics):
    """The rainflow spec that ``wear`` asks for: None (False/None), the numerics' threshold
    with the default exponents (True), or the ``wear.WearSpec`` given."""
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


class _RainflowPair:
    """The rainflow counts of the GVO and of the unit's power, fed chunk by chunk with the
    residue carried: only one chunk of samples is ever held. Both start from the steady state
    of the run (its first recorded sample)."""

    def __init__(self, spec: wr.WearSpec):
        self.spec = spec
        self.gvo = self.power = None

    def feed(self, outs: dict, keep: np.ndarray) -> None:
        y, pw = outs["y_open"][keep], outs["power"][keep]
        if self.gvo is None:
            if y.size == 0:
                return
            self.gvo, self.power = (wr.rainflow_init(self.spec, float(y[0])),
                                    wr.rainflow_init(self.spec, float(pw[0])))
        self.gvo = wr.rainflow_feed(self.gvo, y, self.spec)
        self.power = wr.rainflow_feed(self.power, pw, self.spec)

    def result(self, numerics: Numerics, grid) -> dict:
        spec = self.spec
        if self.gvo is None:
            self.gvo = self.power = wr.rainflow_init(spec, 0.0)
        step = numerics.output_step
        return dict(
            gvo=wr.wear_dict(wr.rainflow_finish(self.gvo, spec), spec,
                             "guide-vane opening of the governor under study driven by the "
                             f"measured frequency [pu of stroke], sampled every {step:g} s from "
                             "its steady state at the record's first sample"),
            power=wr.wear_dict(wr.rainflow_finish(self.power, spec), spec,
                               "the unit's mechanical power from that opening, (1 - Tw s) / "
                               f"(1 + 0.5 Tw s) with Tw = {float(grid.tw):g} s [pu of the "
                               f"unit's rating], sampled every {step:g} s; the same threshold "
                               "in pu"))
