"""The PI governor with droop, servo lag, backlash and delay (paper Figure 2 / Figure 10, Table 1).

Signal chain (docs/model.md), all deviations in pu, time in s::

    e --> dead zone --> floating dead zone --> linear filter --> e_f
    eps = e_f - bp * y
    u   = Kp * eps + Ki * integral(eps)            (PI with permanent droop)
    x   = u / (Ty s + 1)                           (servo lag)
    z   = play(x, By)                              (mechanical backlash)
    y   = z(t - Td)                                (delay); y is the guide-vane opening (GVO)

The error is e = -df with df = (f - 50) / 50: a low frequency opens the guide vanes.
The three filters are in series; each is the identity at its off value (0), so the paper's
"one filter at a time" is just a choice of settings.

Discretisation, step dt (``StepConfig``): the PI and the lag are solved together exactly for
eps held over the step (the integrator's ramp inside a step reaches the lag exactly); the
linear filter is exact for an input held over the step ending at the sample (a pass-through
at Tf = 0); the delay Td = (n + frac) dt is a linear interpolation between z[k-n] and
z[k-n-1]. Order within a step: filters, backlash, delay, feedback, state update (no
algebraic loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import jax.numpy as jnp
from jax import lax

from ..defaults import TABLE1_ACTUATOR, TABLE1_SETTINGS
from . import filters
from .numerics import TD_MAX_S

MIN_DT_S = 1e-4
"""The finest integration step accepted [s]: far below every time constant of the model, and
finer steps would only fill memory (the delay buffer holds Td / dt entries)."""


class GovernorParams(NamedTuple):
    """The settings a plant owner can change (docs/model.md section 2). Floats, or arrays when
    traced: gradients flow through them. Every filter is off (the identity) at 0."""

    kp: float = TABLE1_SETTINGS["kp"]
    """K_p, proportional gain [pu/pu]; Table 1: 1.0."""
    ki: float = TABLE1_SETTINGS["ki"]
    """K_i, integral gain [1/s]; Table 1: 5/12 = 0.41667."""
    bp: float = TABLE1_SETTINGS["bp"]
    """b_p, permanent droop [pu/pu]; Table 1 (EP1): 0.04."""
    tf: float = TABLE1_SETTINGS["tf"]
    """T_f, time constant of the linear filter 1/(T_f s + 1) [s], eq. (1); default 0 (off),
    Table 4 varies it."""
    dead_zone: float = TABLE1_SETTINGS["dead_zone"]
    """E_dz, dead-zone half width [pu of frequency]; default 0 (off), Table 4's "+-0.01 %" is
    0.0001."""
    floating_dead_zone: float = TABLE1_SETTINGS["floating_dead_zone"]
    """E_fdz, floating-dead-zone total band width [pu of frequency]; default 0 (off), Table 4's
    "2 x 0.01 %" is 0.0002."""


DEFAULT_SETTINGS = GovernorParams()


class Mechanics(NamedTuple):
    """Mechanical properties of the actuator (docs/model.md section 2). Traced: floats, or jnp
    scalars inside a compiled run, so that gradients flow through them and a new value does
    not recompile the scan."""

    ty: float = TABLE1_ACTUATOR["ty"]
    """T_y, servo-motor lag [s]; Table 1 "Lag": 0.25."""
    by: float = TABLE1_ACTUATOR["by"]
    """B_y, backlash total band width [pu of stroke]; Table 1: 0.00029."""
    td: float = TABLE1_ACTUATOR["td"]
    """T_d, pure delay [s]; Table 1: 0.097. At most ``TD_MAX_S`` (``Numerics.max_delay``)."""


def as_jnp(p):
    """The same NamedTuple (settings, actuator) with every field a float64 JAX scalar (or array):
    the form the scan's traced inputs take. Works on concrete and traced values alike."""
    return type(p)(*[jnp.asarray(v, jnp.float64) for v in p])


def check_numbers(p) -> None:
    """TypeError naming the field when a settings or actuator tuple holds something that is not
    a real number (a string, None, a bool, a complex number): host-side, before any tracing."""
    import numpy as np

    for k, v in p._asdict().items():
        a = np.asarray(v) if not isinstance(v, (str, bytes)) and v is not None else None
        if a is None or isinstance(v, bool) or a.dtype.kind not in "iuf" or a.ndim != 0:
            raise TypeError(f"{type(p).__name__}.{k} must be a real number, got {v!r} "
                            f"({type(v).__name__}): e.g. {type(p).__name__}({k}=1.0)")


def validate_settings(p: GovernorParams, mech: Mechanics | None = None) -> None:
    """Raise ValueError naming the problem and the fix for settings that make no sense."""
    check_numbers(p)
    problems = []
    vals = {k: float(v) for k, v in p._asdict().items()}
    for k, v in vals.items():
        if not math.isfinite(v):
            problems.append(f"{k} = {v} is not a finite number")
    if vals["bp"] <= 0:
        problems.append(f"bp = {vals['bp']} must be > 0 (permanent droop, e.g. 0.04)")
    if vals["ki"] <= 0:
        problems.append(f"ki = {vals['ki']} must be > 0 [1/s] (e.g. 5/12 = 0.4167)")
    if vals["kp"] < 0:
        problems.append(f"kp = {vals['kp']} must be >= 0 [pu/pu] (e.g. 1.0)")
    for k in ("tf", "dead_zone", "floating_dead_zone"):
        if vals[k] < 0:
            problems.append(f"{k} = {vals[k]} must be >= 0 (0 switches the filter off)")
    for k in ("dead_zone", "floating_dead_zone"):
        if vals[k] > 0.01:
            problems.append(
                f"{k} = {vals[k]} pu is {vals[k] * 50:.3g} Hz: widths are in pu of 50 Hz "
                "(0.0001 pu = 5 mHz); did you give a percentage or Hz?")
    if mech is not None:
        check_numbers(mech)
        if mech.ty <= 0:
            problems.append(f"ty = {mech.ty} must be > 0 [s] (servo lag, e.g. 0.25)")
        if mech.by < 0:
            problems.append(f"by = {mech.by} must be >= 0 [pu]")
        if mech.td < 0:
            problems.append(f"td = {mech.td} must be >= 0 [s]")
        for k, v in mech._asdict().items():
            if not math.isfinite(float(v)):
                problems.append(f"{k} = {v} is not a finite number")
    if problems:
        raise ValueError("invalid governor settings: " + "; ".join(problems))


@dataclass(frozen=True)
class StepConfig:
    """Static constants of one integration step (hashable: part of the jit cache key): the
    step, the mode and the delay buffer's length. The actuator's constants are traced
    (``Mechanics``, ``mech_coefficients``)."""

    dt: float
    buffer_len: int
    """Entries of the delay buffer z[k-L] .. z[k-1]: floor(max_delay / dt) + 1 (at least 2)."""
    mode: str = "exact"

    @staticmethod
    def make(dt: float, mech: "Mechanics | None" = None, mode: str = "exact",
             max_delay: "float | None" = None) -> "StepConfig":
        """The step dt [s] in ``mode``, its buffer holding ``max_delay`` [s] (default: the
        delay of ``mech`` when an actuator is given, else ``TD_MAX_S``). An actuator given is
        checked against the step (``check_mechanics``); its values are not kept."""
        filters.check_mode(mode)
        if not dt > 0:
            raise ValueError(f"integration step dt = {dt} must be > 0 s")
        if dt < MIN_DT_S:
            raise ValueError(f"integration step dt = {dt:g} s is finer than {MIN_DT_S:g} s: the "
                             "model's fastest time constants are ~0.1 s, so a finer step changes "
                             f"nothing but the cost; use dt >= {MIN_DT_S:g} s (default 0.01 s)")
        if max_delay is None:
            max_delay = TD_MAX_S if mech is None else float(mech.td)
        if not (math.isfinite(max_delay) and max_delay >= 0):
            raise ValueError(f"the largest delay max_delay = {max_delay} must be >= 0 s")
        n = int(math.floor(max_delay / dt + 1e-9))
        cfg = StepConfig(float(dt), max(n + 1, 2), mode)
        if mech is not None:
            check_mechanics(mech, cfg)
        return cfg

    @staticmethod
    def for_delay(dt: float, td: float, mode: str = "exact") -> "StepConfig":
        """The step dt [s] in ``mode`` with a buffer for the delay ``td`` [s], its length
        rounded up to a power of two (at least 8 entries): every delay up to that length
        shares the compiled scan, and a short delay costs a short buffer."""
        cfg = StepConfig.make(dt, None, mode, 0.0)
        need = int(math.floor(float(td) / dt + 1e-9)) + 1
        return StepConfig(cfg.dt, max(8, 1 << max(need - 1, 0).bit_length()), mode)

    @property
    def max_delay(self) -> float:
        """The largest delay T_d [s] the buffer holds."""
        return (self.buffer_len - 1) * self.dt


def check_mechanics(mech: Mechanics, cfg: StepConfig) -> None:
    """Raise ValueError for an actuator that the step ``cfg`` cannot simulate (concrete values
    only: call it before tracing)."""
    ty, td = float(mech.ty), float(mech.td)
    if cfg.dt > ty / 2:
        raise ValueError(
            f"integration step dt = {cfg.dt} s is too coarse for the servo lag Ty = {ty} s; "
            f"use dt <= {ty / 2} s (default 0.01 s)")
    if math.floor(td / cfg.dt + 1e-9) > cfg.buffer_len - 1:
        raise ValueError(
            f"the delay Td = {td} s is longer than the delay buffer's {cfg.max_delay:g} s; "
            f"raise the largest delay (Numerics.max_delay, default {TD_MAX_S} s) to at least "
            f"{td} s")


class MechCoeffs(NamedTuple):
    """Per-run coefficients of the actuator (traced jnp scalars, shared by every governor of
    the run: the plant has one actuator)."""

    lag_a: jnp.ndarray       # exp(-dt / T_y)
    ramp: jnp.ndarray        # the lag's response to a unit ramp after one step [s]
    by: jnp.ndarray          # backlash width [pu]
    delay_n: jnp.ndarray     # whole steps of the delay, floor(T_d / dt) (int32)
    delay_frac: jnp.ndarray  # the fraction of a step, T_d / dt - n, in [0, 1)


def mech_coefficients(mech: Mechanics, cfg: StepConfig) -> MechCoeffs:
    """The actuator's coefficients for the step ``cfg``; traceable (jnp), differentiable in
    T_y, B_y and T_d (d/dT_d moves the interpolation between the delay's two taps)."""
    ty, by, td = (jnp.asarray(v, jnp.float64) for v in mech)
    a = jnp.exp(-cfg.dt / ty)
    d = td / cfg.dt
    n = jnp.floor(lax.stop_gradient(d) + 1e-9)
    frac = jnp.maximum(lax.stop_gradient(d) - n, 0.0)
    frac = jnp.where(frac < 1e-9, 0.0, frac)
    # the value above (whole steps snapped to frac = 0); the derivative d frac / d Td = 1 / dt
    # everywhere, so that at a whole-step delay it is the interpolation's slope from above (the
    # one-sided derivative: y has a kink there, and a central difference gives the mean of the
    # slopes from above and below; tests/model/test_delay_gradient.py checks both)
    frac = frac + (d - lax.stop_gradient(d))
    n = jnp.clip(n, 0, cfg.buffer_len - 1).astype(jnp.int32)
    return MechCoeffs(a, cfg.dt - ty * (1.0 - a), by, n, frac)


class GovState(NamedTuple):
    """State of one governor (all deviations in pu)."""

    lin: jnp.ndarray    # linear-filter output e_f (previous step)
    fdz: jnp.ndarray    # floating-dead-zone (play) output (previous step)
    integ: jnp.ndarray  # integral of eps [pu s]
    x: jnp.ndarray      # servo-lag output
    z: jnp.ndarray      # backlash output (previous step)
    buf: jnp.ndarray    # delay buffer z[k-n-1] .. z[k-1], oldest first


def initial_state(cfg: StepConfig) -> GovState:
    """The steady state at zero error: every state zero (docs/model.md)."""
    z = jnp.zeros((), jnp.float64)
    return GovState(z, z, z, z, z, jnp.zeros((cfg.buffer_len,), jnp.float64))


def steady_state(p: GovernorParams, cfg: StepConfig, e0, by=0.0, temperature=0.0) -> GovState:
    """The governor held at the constant error e0 [pu] (docs/model.md section 5): the opening
    y0 that e0 asks for and every state at rest there (all zero at e0 = 0).

    The play operators sit where a monotone approach from 0 leaves them: the floating dead
    zone's output trails its input by half its band, the servo output x leads the backlash
    output by By/2 (``by``, the backlash width [pu]). With eps = e_f - bp y = 0 the PI holds
    x = Ki integral, so y0 = e_f / bp. ``cfg.mode`` and ``temperature`` choose exact or smooth
    blocks, as in the run.
    """
    e0 = jnp.asarray(e0, jnp.float64)
    e1 = filters.dead_zone(e0, p.dead_zone, cfg.mode, temperature)
    fdz = filters.play(jnp.zeros_like(e0), e1, p.floating_dead_zone, cfg.mode, temperature)
    y = fdz / p.bp
    x = y + jnp.sign(y) * 0.5 * by
    return GovState(fdz, fdz, x / p.ki, x, y, jnp.ones((cfg.buffer_len,) + jnp.shape(y)) * y)


class GovCoeffs(NamedTuple):
    """Per-setting coefficients computed once per run, outside the scan."""

    a_f: jnp.ndarray  # exp(-dt / T_f), 0 when the linear filter is off


def coefficients(p: GovernorParams, cfg: StepConfig) -> GovCoeffs:
    return GovCoeffs(filters.lag_coefficient(cfg.dt, p.tf))


def filter_error(p: GovernorParams, c: GovCoeffs, s: GovState, e, cfg: StepConfig, temperature):
    """Dead zone -> floating dead zone -> linear filter on the error e.

    Returns (fdz, e_f): the play operator's output (its state) and the filtered error.
    """
    e1 = filters.dead_zone(e, p.dead_zone, cfg.mode, temperature)
    fdz = filters.play(s.fdz, e1, p.floating_dead_zone, cfg.mode, temperature)
    return fdz, filters.first_order(s.lin, fdz, c.a_f)


def interpolate_delay(z_n, z_older, mc: MechCoeffs):
    """y[k] = (1 - frac) z[k-n] + frac z[k-n-1] (docs/model.md section 4)."""
    return (1.0 - mc.delay_frac) * z_n + mc.delay_frac * z_older


def delay_output(buf, z_now, mc: MechCoeffs):
    """The delayed GVO from the buffer z[k-L] .. z[k-1] and z[k]; returns (y, new buffer)."""
    ext = jnp.concatenate([buf, z_now[None]])  # z[k-L] .. z[k]
    ln = buf.shape[0]
    z_n = lax.dynamic_index_in_dim(ext, ln - mc.delay_n, keepdims=False)
    z_older = lax.dynamic_index_in_dim(ext, ln - 1 - mc.delay_n, keepdims=False)
    return interpolate_delay(z_n, z_older, mc), ext[1:]


def pi_lag_update(p: GovernorParams, integ, x, eps, cfg: StepConfig, mc: MechCoeffs):
    """Exact step of u = Kp eps + Ki int(eps) followed by the lag 1/(Ty s + 1), eps held."""
    a = mc.lag_a
    x_new = a * x + (1.0 - a) * (p.kp * eps + p.ki * integ) + p.ki * eps * mc.ramp
    return integ + eps * cfg.dt, x_new


def governor_step(p: GovernorParams, c: GovCoeffs, s: GovState, e, cfg: StepConfig,
                  mc: MechCoeffs, temperature=0.0):
    """One step of the governor driven by the error e = -df [pu]. Returns (state, y)."""
    fdz, ef = filter_error(p, c, s, e, cfg, temperature)
    z = filters.play(s.z, s.x, mc.by, cfg.mode, temperature)
    y, buf = delay_output(s.buf, z, mc)
    eps = ef - p.bp * y
    integ, x = pi_lag_update(p, s.integ, s.x, eps, cfg, mc)
    return GovState(ef, fdz, integ, x, z, buf), y


# --- the delay buffer as a ring (the simulator's fast exact path) -------------------------
#
# ``governor_step`` shifts the whole buffer every step. In a long XLA loop on CPU that shift
# (and the copy XLA adds to keep the old buffer readable while the new one is written) costs
# more than the rest of the governor. The functions below give the same y with the buffer as
# a ring of length L: step k writes z[k] over the oldest entry, at ``pos = k mod L``, so that
# z[k-j] sits at (pos - j) mod L. The two taps that the next step needs, z[k+1-n-1] and
# z[k+1-n], are carried as scalars: the first is this step's z[k-n], the second is read from
# the ring after the write, so XLA can update the ring in place. With n = 0 the tap z[k-n] is
# the step's own z[k]. The ring is oldest-first whenever k is a multiple of L.


def ring_taps(buf, pos, cfg: StepConfig, mc: MechCoeffs):
    """The taps (z[k-n-1], z[k-n]) of the ring ``buf`` whose oldest entry is at ``pos``
    (z[k-n] is meaningless for n = 0: the step uses its own z then)."""
    ln = cfg.buffer_len
    return (lax.dynamic_index_in_dim(buf, (pos + ln - 1 - mc.delay_n) % ln, keepdims=False),
            lax.dynamic_index_in_dim(buf, (pos + ln - mc.delay_n) % ln, keepdims=False))


def ring_to_ordered(buf, steps: int, cfg: StepConfig):
    """The oldest-first buffer from a ring that was oldest-first ``steps`` steps earlier."""
    r = steps % cfg.buffer_len
    return jnp.roll(buf, -r, axis=0) if r else buf


def governor_step_ring(p: GovernorParams, c: GovCoeffs, s: GovState, e, cfg: StepConfig,
                       mc: MechCoeffs, pos, taps, temperature=0.0):
    """``governor_step`` with ``s.buf`` a ring, oldest entry at ``pos``.

    ``taps`` from ``ring_taps`` (or the previous step). Works on stacked governors too (states
    [G], ``buf`` [L, G]; the actuator's coefficients are shared). Returns (state, y, taps).
    """
    fdz, ef = filter_error(p, c, s, e, cfg, temperature)
    z = filters.play(s.z, s.x, mc.by, cfg.mode, temperature)
    old, z_n = taps
    z_n = jnp.where(mc.delay_n == 0, z, z_n)
    y = interpolate_delay(z_n, old, mc)
    buf = lax.dynamic_update_index_in_dim(s.buf, z, pos, 0)
    ln = cfg.buffer_len
    nxt = (z_n, lax.dynamic_index_in_dim(buf, (pos + 1 + ln - mc.delay_n) % ln, keepdims=False))
    eps = ef - p.bp * y
    integ, x = pi_lag_update(p, s.integ, s.x, eps, cfg, mc)
    return GovState(ef, fdz, integ, x, z, buf), y, nxt
