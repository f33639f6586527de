"""Gradients of GV travel, movement amount and frequency quality through month-long scans.

``gradients`` differentiates the smooth-mode simulation (``mode="smooth"``, a temperature in pu)
with respect to any of the settings ``kp, ki, tf, dead_zone, floating_dead_zone`` (and ``bp``
if asked) and of the plant's constants (``CONSTANTS``: the actuator's ``ty, by, td``, the
turbine's ``tw, k``, the grid's ``m, d``), in one of two ways:

- ``method="forward"`` (default): forward mode (``jax.jacfwd``: one pass carrying one tangent
  per parameter). Memory does not grow with the horizon; cost grows with the number of
  parameters. Use it for the usual handful of settings, and always for long records.
- ``method="reverse"``: reverse mode (``jax.jacrev``) with the scan checkpointed in chunks of
  ~sqrt(n) input intervals: the forward pass keeps only the carries at chunk boundaries and
  each chunk is recomputed in the backward pass, so memory grows like sqrt(n) steps. Cost does
  not grow with the number of parameters but with the number of outputs; use it when you
  differentiate one or two objectives with respect to many parameters.

Both give the same numbers (to ~1e-12 relative); the compiled function is cached, so a second
call with new parameter values (settings or constants) does not recompile.

Exact mode (``mode="exact"``) is allowed for the constants whose effect is smooth there
(``EXACT_WRT``: ``ty, td, tw, k, m, d``) and the outputs ``distance_pu`` and ``freq_std_hz``:
its derivative is the one of the exact model almost everywhere (the backlash and dead zones
switch at instants that move with the constants). The settings' widths and the backlash are
not differentiable there; ask for them in smooth mode.

>>> import numpy as np, govjax
>>> from govjax.sim.sensitivity import gradients
>>> df = 0.0003 * np.sin(2 * np.pi * np.arange(601.0) / 60)
>>> g = gradients(df, temperature=1e-6)
>>> g["grad"]["distance_pu"]["kp"] > 0
True
"""

from __future__ import annotations

import math
from functools import partial
from typing import Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ..model.governor import GovernorParams, as_jnp
from ..model.numerics import Numerics
from ..model.plant import PlantConstants, constants_of
from .engine import check_plant, make_config
from .drivers import SCAN_NUMERICS, simulate_traced, validate_inputs
from ..defaults import GRAD_METHODS as METHODS
from ..defaults import UNITS as ALL_UNITS
from ..defaults import GRAD_WRT as WRT
from ..defaults import TEMPERATURE_PU as DEFAULT_TEMPERATURE

OUTPUTS = ("distance_pu", "freq_std_hz", "movements")
MECH_WRT = {"ty": "ty", "by": "by", "td": "td"}
"""Names of the actuator's constants (``Mechanics`` fields)."""
GRID_WRT = {"tw": "tw", "k": "k", "m": "m", "d": "d"}
"""Names of the plant's and grid's constants (``GridParams`` fields)."""
CONSTANTS = tuple(MECH_WRT) + tuple(GRID_WRT)
EXACT_WRT = ("ty", "td", "tw", "k", "m", "d")
"""The constants that may be differentiated in exact mode."""
UNITS = {k: v for k, v in ALL_UNITS.items() if k != "tp"}


def _split(theta, wrt, base: GovernorParams, consts: PlantConstants):
    """(settings, plant constants) with the entries of ``theta`` named by ``wrt`` put in."""
    pick = lambda names: {names[k]: theta[i] for i, k in enumerate(wrt) if k in names}  # noqa
    p = base._replace(**{k: theta[i] for i, k in enumerate(wrt) if k in GovernorParams._fields})
    return p, consts._replace(actuator=consts.actuator._replace(**pick(MECH_WRT)),
                              grid=consts.grid._replace(**pick(GRID_WRT)))


def _objective(theta, base: GovernorParams, consts, df, temperature, cfg, wrt, outputs, chunk,
               checkpoint, weights=None):
    p, plant = _split(theta, wrt, base, consts)
    r = simulate_traced(p, df, cfg, temperature, chunk_intervals=chunk, checkpoint=checkpoint,
                        plant=plant)
    out = jnp.stack([getattr(r, o) for o in outputs])
    if weights is not None:
        return jnp.dot(weights, out)[None]
    return out


@partial(jax.jit, static_argnames=("cfg", "wrt", "outputs", "chunk", "method"))
def _value_and_jacobian(theta, base, consts, df, temperature, weights=None, *, cfg, wrt, outputs,
                        chunk, method):
    if method == "forward":
        f = partial(_objective, base=base, consts=consts, df=df, temperature=temperature, cfg=cfg, wrt=wrt,
                    outputs=outputs, chunk=chunk, checkpoint=False, weights=weights)
        basis = jnp.eye(theta.shape[0], dtype=theta.dtype)
        value, jac_t = jax.vmap(lambda t: jax.jvp(f, (theta,), (t,)), out_axes=(None, 0))(basis)
        return value, jac_t.T
    f = partial(_objective, base=base, consts=consts, df=df, temperature=temperature, cfg=cfg,
                wrt=wrt, outputs=outputs, chunk=chunk, checkpoint=True, weights=weights)
    value, vjp = jax.vjp(f, theta)
    (jac,) = jax.vmap(vjp)(jnp.eye(value.shape[0], dtype=value.dtype))
    return value, jac


def default_chunk(n_intervals: int, method: str) -> int:
    """Chunk length of the outer scan: ~sqrt(n) for checkpointed reverse mode.

    ``n_intervals``: the record's input intervals; ``method``: "reverse" gives
    ceil(sqrt(``n_intervals``)), anything else (forward mode) ``n_intervals`` up to 3600."""
    if method == "reverse":
        return max(1, int(math.ceil(math.sqrt(n_intervals))))
    return min(3600, max(1, n_intervals))


def gradients(df, params: GovernorParams = GovernorParams(), *, interval_s: float = 1.0,
              numerics: Numerics = SCAN_NUMERICS, temperature: float = DEFAULT_TEMPERATURE,
              method: str = "forward", wrt: Sequence[str] = WRT,
              outputs: Sequence[str] = OUTPUTS, plant=PlantConstants(), mode: str = "smooth",
              chunk_intervals: int | None = None, weights: dict | None = None) -> dict:
    """Smooth-mode values and derivatives d(output)/d(setting or constant), in their units.

    ``df``: one uninterrupted array of deviations [pu] as the scan reads it
    (``numerics.input_interp`` hold or linear; ``Study.gradients`` decides it for a record).
    ``wrt``: names of settings (``GovernorParams`` fields) and constants (``CONSTANTS``: ``ty,
    by, td`` of the plant's actuator, ``tw, k, m, d`` of its grid); ``plant``: a Plant or
    PlantConstants (its settings in service, the grid inverse's reference governor, are not
    differentiated).

    Returns ``{"values": {output: v}, "grad": {output: {param: d}}, "units": {...},
    "method": ..., "temperature": ...}``. Outputs are any of ``distance_pu``, ``freq_std_hz``,
    ``movements`` (the smooth count; see ``indicators.smooth_movement_step``); a closed loop is
    only simulated when ``freq_std_hz`` is asked for.

    ``weights`` ({output: w}) asks instead for the gradient of one scalar, sum w * output (an
    optimiser's objective): reverse mode then needs a single backward pass. The result has the
    key ``"objective"`` in ``values`` and ``grad``.

    ``params``: the setting at which to differentiate (default Table 1's); ``interval_s``:
    the sampling interval [s]; ``numerics``: the steps and the scan's reading; ``temperature``:
    the smooth corners' width [pu] (default 1e-6; > 0 in smooth mode); ``method``: "forward"
    (default) or "reverse"; ``outputs``: default all three; ``mode``: "smooth" (default) or
    "exact" (``EXACT_WRT`` only, no ``movements``); ``chunk_intervals``: input intervals per
    chunk of the outer scan (default ``default_chunk``).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    wrt, outputs = tuple(wrt), tuple(outputs)
    for k in wrt:
        if k not in UNITS:
            raise ValueError(f"cannot differentiate with respect to {k!r}; choose from {tuple(UNITS)}")
    if len(set(wrt)) != len(wrt):
        raise ValueError(f"wrt names a parameter twice: {wrt}")
    for o in outputs:
        if o not in OUTPUTS:
            raise ValueError(f"unknown output {o!r}; choose from {OUTPUTS}")
    if mode == "exact":
        _check_exact(wrt, outputs)
    elif not (temperature > 0 and math.isfinite(temperature)):
        raise ValueError(f"temperature = {temperature} must be > 0 pu in smooth mode (e.g. 1e-6)")
    plant = constants_of(plant)
    mech, grid = plant.actuator, plant.grid
    df = validate_inputs(df, params, mech, interval_s)
    need_open = any(o in ("distance_pu", "movements") for o in outputs)
    need_closed = "freq_std_hz" in outputs
    cfg = make_config(interval_s, numerics, mode, need_open, need_closed, mech)
    check_plant(plant, cfg)
    consts = jax.tree_util.tree_map(lambda v: jnp.asarray(float(v), jnp.float64), plant)
    n = df.size - 1
    chunk = chunk_intervals or default_chunk(n, method)
    base = as_jnp(params)
    known = dict(params._asdict(), **{k: getattr(mech, f) for k, f in MECH_WRT.items()},
                 **{k: getattr(grid, f) for k, f in GRID_WRT.items()})
    theta = jnp.asarray([float(known[k]) for k in wrt], jnp.float64)
    w = None
    if weights is not None:
        unknown = set(weights) - set(outputs)
        if unknown:
            raise ValueError(f"weights name outputs {sorted(unknown)} not in outputs {outputs}")
        w = jnp.asarray([float(weights.get(o, 0.0)) for o in outputs], jnp.float64)
    value, jac = _value_and_jacobian(theta, base, consts, jnp.asarray(df), jnp.asarray(temperature),
                                     w,
                                     cfg=cfg, wrt=wrt, outputs=outputs, chunk=int(chunk),
                                     method=method)
    value, jac = np.asarray(value), np.asarray(jac)
    if weights is not None:
        outputs = ("objective",)
    return dict(
        values={o: float(value[i]) for i, o in enumerate(outputs)},
        grad={o: {k: float(jac[i, j]) for j, k in enumerate(wrt)} for i, o in enumerate(outputs)},
        units={o: {k: f"{_out_unit(o)} per {UNITS[k]}" for k in wrt} for o in outputs},
        weights=weights,
        method=method, temperature=float(temperature), mode=mode, chunk_intervals=int(chunk),
    )


def _check_exact(wrt, outputs) -> None:
    bad = [k for k in wrt if k not in EXACT_WRT]
    if bad:
        raise ValueError(f"gradients with respect to {bad} need mode='smooth' (exact mode is not "
                         f"differentiable in them); in exact mode choose from {EXACT_WRT}")
    if "movements" in outputs:
        raise ValueError("the movement count is not differentiable in exact mode: use "
                         "mode='smooth', or the outputs distance_pu and freq_std_hz")


def _out_unit(o: str) -> str:
    return {"distance_pu": "pu", "freq_std_hz": "Hz", "movements": "movements",
            "objective": "objective"}[o]
