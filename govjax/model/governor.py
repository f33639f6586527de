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

from . import filters


class GovernorParams(NamedTuple):
    """The settings a plant owner can change (docs/model.md section 2). Floats, or arrays when
    traced: gradients flow through them. Every filter is off (the identity) at 0."""

    kp: float = 1.0
    """K_p, proportional gain [pu/pu]; Table 1: 1.0."""
    ki: float = 5.0 / 12.0
    """K_i, integral gain [1/s]; Table 1: 5/12 = 0.41667."""
    bp: float = 0.04
    """b_p, permanent droop [pu/pu]; Table 1 (EP1): 0.04."""
    tf: float = 0.0
    """T_f, time constant of the linear filter 1/(T_f s + 1) [s], eq. (1); default 0 (off),
    Table 4 varies it."""
    dead_zone: float = 0.0
    """E_dz, dead-zone half width [pu of frequency]; default 0 (off), Table 4's "+-0.01 %" is
    0.0001."""
    floating_dead_zone: float = 0.0
    """E_fdz, floating-dead-zone total band width [pu of frequency]; default 0 (off), Table 4's
    "2 x 0.01 %" is 0.0002."""


DEFAULT_SETTINGS = GovernorParams()


class Mechanics(NamedTuple):
    """Fixed mechanical properties of the actuator (docs/model.md section 2). Static: hashable
    floats, part of a compiled scan's key."""

    ty: float = 0.25
    """T_y, servo-motor lag [s]; Table 1 "Lag": 0.25."""
    by: float = 0.00029
    """B_y, backlash total band width [pu of stroke]; Table 1: 0.00029."""
    td: float = 0.097
    """T_d, pure delay [s]; Table 1: 0.097."""


def validate_settings(p: GovernorParams, mech: Mechanics | None = None) -> None:
    """Raise ValueError naming the problem and the fix for settings that make no sense."""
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
        if mech.ty <= 0:
            problems.append(f"ty = {mech.ty} must be > 0 [s] (servo lag, e.g. 0.25)")
        if mech.by < 0:
            problems.append(f"by = {mech.by} must be >= 0 [pu]")
        if mech.td < 0:
            problems.append(f"td = {mech.td} must be >= 0 [s]")
    if problems:
        raise ValueError("invalid governor settings: " + "; ".join(problems))


@dataclass(frozen=True)
class StepConfig:
    """Static constants of one integration step (hashable: part of the jit cache key)."""

    dt: float
    ty: float
    by: float
    delay_n: int
    delay_frac: float
    mode: str = "exact"

    @staticmethod
    def make(dt: float, mech: Mechanics = Mechanics(), mode: str = "exact") -> "StepConfig":
        filters.check_mode(mode)
        if not dt > 0:
            raise ValueError(f"integration step dt = {dt} must be > 0 s")
        if dt > mech.ty / 2:
            raise ValueError(
                f"integration step dt = {dt} s is too coarse for the servo lag Ty = {mech.ty} s; "
                f"use dt <= {mech.ty / 2} s (default 0.01 s)")
        d = mech.td / dt
        n = int(math.floor(d + 1e-9))
        frac = max(d - n, 0.0)
        if frac < 1e-9:
            frac = 0.0
        return StepConfig(float(dt), float(mech.ty), float(mech.by), n, float(frac), mode)

    @property
    def lag_a(self) -> float:
        return math.exp(-self.dt / self.ty)

    @property
    def buffer_len(self) -> int:
        return self.delay_n + 1


class GovState(NamedTuple):
    """State of one governor (all deviations in pu)."""

    lin: jnp.ndarray    # linear-filter output e_f (previous step)
    fdz: jnp.ndarray    # floating-dead-zone (play) output (previous step)
    integ: jnp.ndarray  # integral of eps [pu s]
    x: jnp.ndarray      # servo-lag output
    z: jnp.ndarray      # backlash output (previous step)
    buf: jnp.ndarray    # delay buffer z[k-n-1] .. z[k-1], oldest first


def initial_state(cfg: StepConfig) -> GovState:
    """Steady state: every state zero (docs/model.md)."""
    z = jnp.zeros((), jnp.float64)
    return GovState(z, z, z, z, z, jnp.zeros((cfg.buffer_len,), jnp.float64))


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


def delay_output(buf, z_now, cfg: StepConfig):
    """y[k] = (1 - frac) z[k-n] + frac z[k-n-1]; returns (y, new buffer)."""
    z_n = buf[1] if cfg.delay_n >= 1 else z_now
    y = (1.0 - cfg.delay_frac) * z_n + cfg.delay_frac * buf[0] if cfg.delay_frac else z_n
    new_buf = jnp.concatenate([buf[1:], z_now[None]])
    return y, new_buf


def pi_lag_update(p: GovernorParams, integ, x, eps, cfg: StepConfig):
    """Exact step of u = Kp eps + Ki int(eps) followed by the lag 1/(Ty s + 1), eps held."""
    a = cfg.lag_a
    ramp = cfg.dt - cfg.ty * (1.0 - a)  # lag response to a unit ramp after one step
    x_new = a * x + (1.0 - a) * (p.kp * eps + p.ki * integ) + p.ki * eps * ramp
    return integ + eps * cfg.dt, x_new


def governor_step(p: GovernorParams, c: GovCoeffs, s: GovState, e, cfg: StepConfig,
                  temperature=0.0):
    """One step of the governor driven by the error e = -df [pu]. Returns (state, y)."""
    fdz, ef = filter_error(p, c, s, e, cfg, temperature)
    z = filters.play(s.z, s.x, cfg.by, cfg.mode, temperature)
    y, buf = delay_output(s.buf, z, cfg)
    eps = ef - p.bp * y
    integ, x = pi_lag_update(p, s.integ, s.x, eps, cfg)
    return GovState(ef, fdz, integ, x, z, buf), y


# --- the delay buffer as a ring (the simulator's fast exact path) -------------------------
#
# ``governor_step`` shifts the whole buffer every step. In a long XLA loop on CPU that shift
# (and the copy XLA adds to keep the old buffer readable while the new one is written) costs
# more than the rest of the governor. The functions below give the same y with the buffer as
# a ring: step k writes z[k] over the oldest entry, at ``pos = k mod buffer_len``, and the two
# taps that the next step needs, z[k+1-n-1] and z[k+1-n], are carried as scalars: the first
# is this step's z[k-n], the second is read from the ring after the write, so XLA can update
# the ring in place. The ring is oldest-first whenever k is a multiple of buffer_len.


def ring_taps(buf, pos, cfg: StepConfig):
    """The taps (z[k-n-1], z[k-n]) of the ring ``buf`` whose oldest entry is at ``pos``."""
    ln = cfg.buffer_len
    return (lax.dynamic_index_in_dim(buf, pos % ln, keepdims=False),
            lax.dynamic_index_in_dim(buf, (pos + 1) % ln, keepdims=False))


def ring_to_ordered(buf, steps: int, cfg: StepConfig):
    """The oldest-first buffer from a ring that was oldest-first ``steps`` steps earlier."""
    r = steps % cfg.buffer_len
    return jnp.roll(buf, -r, axis=0) if r else buf


def governor_step_ring(p: GovernorParams, c: GovCoeffs, s: GovState, e, cfg: StepConfig, pos,
                       taps, temperature=0.0):
    """``governor_step`` with ``s.buf`` a ring, oldest entry at ``pos``.

    Needs ``cfg.delay_n >= 1``. ``taps`` from ``ring_taps`` (or the previous step). Works on
    stacked governors too (states [G], ``buf`` [L, G]). Returns (state, y, next taps).
    """
    fdz, ef = filter_error(p, c, s, e, cfg, temperature)
    z = filters.play(s.z, s.x, cfg.by, cfg.mode, temperature)
    old, z_n = taps
    y = (1.0 - cfg.delay_frac) * z_n + cfg.delay_frac * old if cfg.delay_frac else z_n
    buf = lax.dynamic_update_index_in_dim(s.buf, z, pos, 0)
    nxt = (z_n, lax.dynamic_index_in_dim(buf, (pos + 2) % cfg.buffer_len, keepdims=False))
    eps = ef - p.bp * y
    integ, x = pi_lag_update(p, s.integ, s.x, eps, cfg)
    return GovState(ef, fdz, integ, x, z, buf), y, nxt
