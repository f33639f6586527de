"""A tuning problem: a record, numerics, the tuned space and the constraints (docs/model.md).

``Problem`` composes four small parts, each with one concern:

- ``CostCounter``: simulations spent, in full simulations (one exact run of one setting over
  the whole record at the caller's dt; a proxy evaluation with n tangents counts
  (1 + n) x (proxy steps / full steps));
- ``ExactRuns``: the exact simulator on the whole record, batched and cached by value (the
  reported figures);
- ``ProxyRuns``: the smooth proxy on its windows with forward-mode Jacobians (what the
  optimiser sees), and its value at the default settings (the normalisation);
- ``surrogate_functions``: the jitted per-member objective and constraints of the optimiser,
  built on the first-order surrogate of the proxy's values.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from typing import NamedTuple, Optional, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ...model import governor as gv
from ...model import grid as gr
from ...model.governor import GovernorParams, Mechanics
from ...model.grid import GridParams
from ...model.linear import step_matrices
from ...model.numerics import Numerics
from ...sim.drivers import with_damage_proxy
from ...sim.engine import make_config
from .constraints import Constraints, constraint_values
from .objective import Objective
from .proxy import Proxy, exact_batch, proxy_batch, proxy_windows
from ...model.governor import as_jnp
from .space import Space

EXACT_BATCH = 8
"""Settings per vmapped exact run (measured on 2 cores: ~3x the throughput of one at a time)."""


def _validated_record(df) -> np.ndarray:
    """The record df [pu] as float64, refused when it is not a finite 1-D deviation in pu."""
    df = np.asarray(df, np.float64)
    if df.ndim != 1 or df.size < 3 or not np.all(np.isfinite(df)):
        raise ValueError("df must be a finite 1-D record of at least three samples [pu]")
    if np.max(np.abs(df)) > 0.02:
        raise ValueError("df must be a deviation in pu ((f - 50) / 50); did you pass Hz?")
    return df


def _proxy_config(interval_s: float, numerics: Numerics, proxy: Proxy, mech: Mechanics,
                  grid: GridParams):
    """Smooth-mode configuration at the proxy's step (the caller's where it does not divide the
    output step)."""
    try:
        cfg = make_config(interval_s, replace(numerics, dt=proxy.dt), "smooth", mech=mech)
        gv.check_mechanics(mech, cfg.step)
        return cfg
    except ValueError:
        return make_config(interval_s, numerics, "smooth", mech=mech)


def progress_bar(items, progress: bool, desc: str, unit: str):
    """``items`` with a tqdm bar on stderr when ``progress``."""
    if not progress:
        return items
    from tqdm.auto import tqdm

    return tqdm(items, desc=desc, unit=unit, leave=False, file=sys.stderr)


class CostCounter:
    """Simulations spent (``counts``: exact simulations, proxy values and gradients, and their
    total in full-simulation equivalents)."""

    def __init__(self, full_steps: int, proxy_steps: int):
        self.full_steps, self.proxy_steps = full_steps, proxy_steps
        self.counts = dict(exact_simulations=0, proxy_values=0, proxy_gradients=0,
                           full_simulation_equivalents=0.0)

    def exact(self, n: int) -> None:
        """``n`` exact runs over the whole record."""
        self.counts["exact_simulations"] += n
        self.counts["full_simulation_equivalents"] += n

    def proxy(self, b: int, n_tan: int) -> None:
        """``b`` proxy evaluations with ``n_tan`` tangents each (0: values only)."""
        self.counts["proxy_gradients" if n_tan else "proxy_values"] += b
        self.counts["full_simulation_equivalents"] += b * (1 + n_tan) * self.proxy_steps \
            / self.full_steps


class ExactRuns:
    """Exact indicators of settings on the whole record, in vmapped batches, cached by value."""

    def __init__(self, df: np.ndarray, cfg, mech: Mechanics, cost: CostCounter,
                 progress: bool = False, grid: GridParams = GridParams(),
                 reference: GovernorParams = GovernorParams()):
        self.df, self.cfg, self.mech, self.cost, self.progress = df, cfg, mech, cost, progress
        self.grid, self.reference = grid, reference
        self.chunk = int(min(3600, df.size - 1))
        self._cache: dict = {}
        self.damage = None
        """(WearSpec, interval_s, Numerics) when the exact rainflow damage is wanted too
        (``with_damage``)."""

    def with_damage(self, exponent: float, interval_s: float, numerics: Numerics) -> None:
        """Also count the exact rainflow damage sum D_M of every setting's GVO."""
        from ...sim.wear import WearSpec

        self.damage = (WearSpec(threshold=float(numerics.threshold), exponents=(exponent,)),
                       interval_s, numerics)

    def _damage_of(self, s: GovernorParams) -> dict:
        from ...sim.drivers import simulate

        spec, interval_s, numerics = self.damage
        w = simulate(self.df, s, interval_s=interval_s, numerics=numerics, mech=self.mech,
                     grid=self.grid, reference=self.reference, closed_loop=False,
                     wear=spec).wear["gvo"]
        return {f"damage_sum_m{m}": v for m, v in w["damage_sum"].items()}

    def _batch_size(self, n: int) -> int:
        """Few compiled shapes: always 8 on short records (compiling costs more than running
        the padding), else the next power of 2 (1, 2, 4, 8)."""
        return EXACT_BATCH if self.cost.full_steps < 5e6 else 1 << (n - 1).bit_length()

    def _run(self, b: list) -> None:
        pad = b + [b[-1]] * (self._batch_size(len(b)) - len(b))
        p = GovernorParams(*[jnp.asarray([getattr(s, k) for s in pad]) for k in
                             GovernorParams._fields])
        out = np.asarray(exact_batch(p, jnp.asarray(self.df), cfg=self.cfg, chunk=self.chunk,
                                     plant=(self.mech, self.grid, self.reference)))
        for s, row in zip(b, out):
            self._cache[s] = dict(distance_pu=float(row[0]), freq_std_hz=float(row[1]),
                                  movements=float(row[2]), freq_mean_offset_hz=float(row[3]),
                                  raw_distance_pu=float(row[4]),
                                  freq_minutes_outside_band=float(row[5]))
            if self.damage is not None:
                self._cache[s].update(self._damage_of(s))
        self.cost.exact(len(b))

    def __call__(self, settings: Sequence[GovernorParams], desc: str = "exact") -> list:
        settings = [GovernorParams(*[float(v) for v in s]) for s in settings]
        todo = [s for s in dict.fromkeys(settings) if s not in self._cache]
        for s in todo:
            gv.validate_settings(s, self.mech)
        batches = [todo[i:i + EXACT_BATCH] for i in range(0, len(todo), EXACT_BATCH)]
        for b in progress_bar(batches, self.progress and bool(batches),
                              f"{desc} ({len(todo)} full simulations)", "batch"):
            self._run(b)
        return [dict(self._cache[s]) for s in settings]


class ProxyRuns:
    """The smooth proxy on ``Proxy.days`` of the record in windows spread evenly over it."""

    def __init__(self, df: np.ndarray, interval_s: float, spec: Proxy, cfg, space: Space,
                 plant=(Mechanics(), GridParams())):
        self.spec, self.cfg, self.space, self.plant = spec, cfg, space, plant
        self.windows_idx = proxy_windows(df.size, interval_s, spec.days, spec.window_s)
        self.windows = jnp.asarray(np.stack([df[a:b] for a, b in self.windows_idx]))
        self.window_intervals = self.windows.shape[1] - 1
        self.chunk = int(min(3600, self.window_intervals))
        self.steps = len(self.windows_idx) * self.window_intervals * cfg.n_sub
        self.base = as_jnp(space.base)

    def _batch(self, thetas, base, temperature, with_jac):
        return proxy_batch(thetas, base, self.windows, jnp.asarray(temperature), cfg=self.cfg,
                           names=self.space.names, chunk=self.chunk, with_jac=with_jac,
                           plant=self.plant)

    def __call__(self, thetas, temperature, with_jac: bool = True):
        """(values [B, 3], jac [B, 3, P] or None): distance, std, movements on the proxy."""
        thetas = jnp.asarray(np.atleast_2d(thetas), jnp.float64)
        v, j = self._batch(thetas, self.base, temperature, with_jac)
        return np.asarray(v), (None if j is None else np.asarray(j))

    def default_values(self, batch: int = 1) -> np.ndarray:
        """Proxy values of the default settings at the final temperature (the normalisation).

        Computed by the optimiser's own compiled function (a batch of ``batch`` copies, with
        tangents), which costs one iteration but saves a compilation."""
        d = GovernorParams()
        theta = np.tile([float(getattr(d, k)) for k in self.space.names], (batch, 1))
        # the default settings themselves (not the base, which may differ in untuned entries)
        v, _ = self._batch(jnp.asarray(theta), as_jnp(d), self.spec.t_end, True)
        return np.asarray(v)[0]


class SurrogateFunctions(NamedTuple):
    """The optimiser's jitted per-member functions (``surrogate_functions``)."""

    objective: object
    """f(u, v0, jac, th0, a_w, a_s, eps_s, eps_w, ref) -> ([objective, g...], d/du), vmapped."""
    step_matrices: object
    """u -> (step matrices, d/du) of the closed loop and the governor loop, vmapped."""
    n_constraints: int
    """Constraints per member: the objective's rows after the first, and the stability
    constraint (computed outside jit)."""


def surrogate_functions(space: Space, cons: Constraints, mech: Mechanics, grid: GridParams,
                        amount_weight: float, wear_index: int = 0) -> SurrogateFunctions:
    """Per member: the objective a_w wear + a_s std and the constraints std - eps_s,
    wear - eps_w and ``constraint_values`` (all relative to the defaults on the proxy), from
    the first-order surrogate v0 + J (theta(u) - theta0) of the proxy's values; and the step
    matrices whose spectral radius the stability constraint bounds. ``wear_index``: the
    column of the proxy's values that is the wear (``objective.VALUE_INDEX``)."""
    sp = space
    cnames = list(constraint_values(sp.params(jnp.asarray(sp.theta(jnp.zeros(sp.size)))),
                                    cons, mech, grid, stability=False).keys())

    def member(uu, v0, jac, th0, aw, as_, es, ew, ref):
        th = sp.theta(uu)
        v = v0 + jac @ (th - th0)
        wear = v[wear_index] / ref[wear_index] + (amount_weight * v[2] / ref[2] if amount_weight else 0.0)
        std = v[1] / ref[1]
        cv = constraint_values(sp.params(th), cons, mech, grid, stability=False)
        return jnp.stack([aw * wear + as_ * std, std - es, wear - ew] + [cv[k] for k in cnames])

    fn = jax.jit(jax.vmap(lambda uu, *a: (member(uu, *a), jax.jacfwd(member)(uu, *a)),
                          in_axes=(0, 0, 0, 0, 0, 0, 0, 0, None)))

    def mats(uu):
        return step_matrices(sp.params(sp.theta(uu)), cons.stability_dt, mech, grid)

    sfn = jax.jit(jax.vmap(lambda uu: (mats(uu), jax.jacfwd(mats)(uu))))
    return SurrogateFunctions(fn, sfn, 3 + len(cnames))


class Problem:
    """A record, numerics, the tuned space and the constraints; counts every simulation.

    ``exact(settings)`` runs the exact simulator on the whole record (the reported figures);
    ``proxy(thetas, temperature)`` the smooth proxy with forward-mode Jacobians.
    """

    def __init__(self, df, *, interval_s: float = 1.0, numerics: Numerics = Numerics(),
                 space: Optional[Space] = None, constraints: Constraints = Constraints(),
                 proxy: Proxy = Proxy(), mech: Mechanics = Mechanics(),
                 grid: GridParams = GridParams(), amount_weight: float = 0.0,
                 progress: bool = False, reference: GovernorParams = GovernorParams(),
                 objective: Objective = Objective()):
        df = _validated_record(df)
        if not amount_weight >= 0:
            raise ValueError(f"amount weight {amount_weight} must be >= 0")
        constraints.validate()
        self.df, self.interval_s, self.numerics = df, float(interval_s), numerics
        self.space = space or Space.make()
        self.constraints, self.proxy_spec, self.mech, self.grid = constraints, proxy, mech, grid
        self.amount_weight = float(amount_weight)
        self.objective = objective
        self.progress = progress
        cfg_exact = replace(make_config(interval_s, numerics, "exact", mech=mech), band=True)
        gv.check_mechanics(mech, cfg_exact.step)
        gr.validate_grid(grid)
        cfg_proxy = _proxy_config(interval_s, numerics, proxy, mech, grid)
        if objective.kind == "damage":
            cfg_proxy = with_damage_proxy(cfg_proxy, objective.exponent)
        self.reference_settings = GovernorParams(*[float(v) for v in reference])
        self.proxy_runs = ProxyRuns(df, self.interval_s, proxy, cfg_proxy, self.space,
                                    (mech, grid, self.reference_settings))
        self.cost = CostCounter((df.size - 1) * cfg_exact.n_sub, self.proxy_runs.steps)
        self.exact_runs = ExactRuns(df, cfg_exact, mech, self.cost, progress, grid,
                                    self.reference_settings)
        if objective.kind == "damage":
            self.exact_runs.with_damage(objective.exponent, self.interval_s, numerics)
        self._surrogate = None
        self._ref_exact = None
        self._ref_proxy = None

    @property
    def counts(self) -> dict:
        """Simulations spent so far (``CostCounter.counts``)."""
        return self.cost.counts

    def proxy_info(self) -> dict:
        pr = self.proxy_runs
        d = self.proxy_spec.as_dict()
        d.update(dt_s=pr.cfg.step.dt, windows=len(pr.windows_idx),
                 window_s=pr.window_intervals * self.interval_s,
                 simulated_s=len(pr.windows_idx) * pr.window_intervals * self.interval_s,
                 record_s=(self.df.size - 1) * self.interval_s,
                 cost_of_one_value_in_full_simulations=pr.steps / self.cost.full_steps)
        return d

    def exact(self, settings: Sequence[GovernorParams], desc: str = "exact") -> list:
        """Exact indicators of each setting on the whole record (cached by value)."""
        return self.exact_runs(settings, desc)

    def reference(self) -> dict:
        """Exact figures of the default settings (Table 1) with the problem's untuned base."""
        if self._ref_exact is None:
            self._ref_exact = self.exact([GovernorParams()])[0]
        return self._ref_exact

    def proxy(self, thetas, temperature, with_jac: bool = True):
        """(values [B, 3], jac [B, 3, P] or None): distance, std, movements on the proxy."""
        v, j = self.proxy_runs(thetas, temperature, with_jac)
        self.cost.proxy(len(v), self.space.size if with_jac else 0)
        return v, j

    def proxy_reference(self, batch: int = 1) -> np.ndarray:
        """Proxy values of the default settings at the final temperature, computed once
        (``ProxyRuns.default_values``)."""
        if self._ref_proxy is None:
            self._ref_proxy = self.proxy_runs.default_values(batch)
            self.cost.proxy(1, self.space.size)
        return self._ref_proxy

    def member_functions(self) -> SurrogateFunctions:
        """The optimiser's jitted per-member functions (``surrogate_functions``), built once."""
        if self._surrogate is None:
            self._surrogate = surrogate_functions(self.space, self.constraints, self.mech,
                                                  self.grid, self.amount_weight,
                                                  self.objective.index)
        return self._surrogate

    def wear(self, values, ref):
        """Relative wear objective from proxy values (arrays [..., 4]: distance, std,
        movements, damage proxy; the objective's column)."""
        i = self.objective.index
        w = values[..., i] / ref[i]
        if self.amount_weight:
            w = w + self.amount_weight * values[..., 2] / max(ref[2], 1e-300)
        return w

    def relative(self, ex: dict) -> tuple:
        """(wear, std) of exact figures ``ex`` relative to the default's (``reference``)."""
        ref = self.reference()
        k = self.objective.key
        w = ex[k] / ref[k]
        if self.amount_weight:
            w += self.amount_weight * ex["movements"] / max(ref["movements"], 1e-300)
        return w, ex["freq_std_hz"] / ref["freq_std_hz"]
