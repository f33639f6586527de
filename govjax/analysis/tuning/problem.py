"""A tuning problem: a Study, the tuned space and the constraints (docs/model.md).

``Problem`` composes four small parts, each with one concern:

- the study's ``CostCounter`` (``govjax.sim.cost``): simulations spent, in full simulations
  (one exact run of one setting over the study's whole record at its dt; a proxy evaluation
  with n tangents counts (1 + n) x (proxy steps / full steps)); the estimate of a tuning
  before it runs (``TuneJob``) charges the same counter;
- ``ExactRuns``: the exact simulator on the study's whole record through the one batch path
  (``Study.simulate_batch``), cached by value (the reported figures);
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
from ...model.governor import GovernorParams, Mechanics, as_jnp
from ...model.grid import GridParams
from ...model.linear import step_matrices
from ...sim.drivers import with_damage_proxy
from ...sim.engine import make_config
from ...sim.study import Study
from .constraints import Constraints, constraint_values
from .objective import Objective
from .proxy import Proxy, proxy_batch, proxy_windows
from .space import Space


def _proxy_config(study: Study, proxy: Proxy):
    """Smooth-mode configuration at the proxy's step (the study's where it does not divide the
    output step)."""
    mech = study.plant.actuator
    try:
        cfg = make_config(study.interval_s, replace(study.numerics, dt=proxy.dt), "smooth",
                          mech=mech)
        gv.check_mechanics(mech, cfg.step)
        return cfg
    except ValueError:
        return make_config(study.interval_s, study.numerics, "smooth", mech=mech)


def progress_bar(items, progress: bool, desc: str, unit: str):
    """``items`` with a tqdm bar on stderr when ``progress``."""
    if not progress:
        return items
    from tqdm.auto import tqdm

    return tqdm(items, desc=desc, unit=unit, leave=False, file=sys.stderr)


class ExactRuns:
    """Exact indicators of settings on the study's whole record (``Study.simulate_batch``:
    one compiled, vmapped program sharded over every device), cached by value."""

    def __init__(self, study: Study, cost, progress: bool = False):
        self.study, self.cost, self.progress = study, cost, progress
        self._cache: dict = {}
        self.damage = None
        """The ``WearSpec`` when the exact rainflow damage is wanted too (``with_damage``)."""

    def with_damage(self, exponent: float) -> None:
        """Also count the exact rainflow damage sum D_M of every setting's GVO."""
        from ...sim.wear import WearSpec

        self.damage = WearSpec(threshold=float(self.study.numerics.threshold),
                               exponents=(exponent,))

    def _damage_of(self, s: GovernorParams) -> dict:
        w = self.study.simulate(s, closed_loop=False, wear=self.damage).wear["gvo"]
        return {f"damage_sum_m{m}": v for m, v in w["damage_sum"].items()}

    def _run(self, todo: list) -> None:
        r = self.study.simulate_batch(todo, progress=self.progress)
        for i, s in enumerate(todo):
            self._cache[s] = dict(
                distance_pu=float(r.distance_pu[i]), freq_std_hz=float(r.freq_std_hz[i]),
                movements=int(round(float(r.movements[i]))), freq_mean_offset_hz=float(
                    r.freq_mean_offset_hz[i]), raw_distance_pu=float(r.raw_distance_pu[i]),
                freq_minutes_outside_band=float(r.freq_minutes_outside_band[i]))
            if self.damage is not None:
                self._cache[s].update(self._damage_of(s))
        self.cost.exact(len(todo))

    def __call__(self, settings: Sequence[GovernorParams], desc: str = "exact") -> list:
        settings = [GovernorParams(*[float(v) for v in s]) for s in settings]
        todo = [s for s in dict.fromkeys(settings) if s not in self._cache]
        for s in todo:
            gv.validate_settings(s, self.study.plant.actuator)
        if todo:
            self._run(todo)
        return [dict(self._cache[s]) for s in settings]


class ProxyRuns:
    """The smooth proxy on ``Proxy.days`` of the record in windows spread evenly over it (of
    the longest segment when long gaps split the record)."""

    def __init__(self, study: Study, spec: Proxy, cfg, space: Space):
        self.spec, self.cfg, self.space = spec, cfg, space
        seg = max(study.simulated, key=lambda s: s.record.n)
        df, iv = seg.df, study.interval_s
        self.windows_idx = proxy_windows(df.size, iv, spec.days, spec.window_s)
        self.windows = jnp.asarray(np.stack([df[a:b] for a, b in self.windows_idx]))
        self.window_intervals = self.windows.shape[1] - 1
        self.chunk = int(min(3600, self.window_intervals))
        self.steps = len(self.windows_idx) * self.window_intervals * cfg.n_sub
        self.base = as_jnp(space.base)
        self.plant = jax.tree_util.tree_map(lambda v: jnp.asarray(float(v), jnp.float64),
                                            study.constants)
        """The plant's constants, traced (a new plant does not recompile the proxy)."""

    def _batch(self, thetas, base, temperature, with_jac):
        return proxy_batch(thetas, base, self.windows, jnp.asarray(temperature), self.plant,
                           cfg=self.cfg, names=self.space.names, chunk=self.chunk,
                           with_jac=with_jac)

    def __call__(self, thetas, temperature, with_jac: bool = True):
        """(values [B, 4], jac [B, 4, P] or None): distance, std, movements, damage proxy."""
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
                                    cons, mech, grid).keys())

    def member(uu, v0, jac, th0, aw, as_, es, ew, ref):
        th = sp.theta(uu)
        v = v0 + jac @ (th - th0)
        wear = v[wear_index] / ref[wear_index] + (amount_weight * v[2] / ref[2] if amount_weight else 0.0)
        std = v[1] / ref[1]
        cv = constraint_values(sp.params(th), cons, mech, grid)
        return jnp.stack([aw * wear + as_ * std, std - es, wear - ew] + [cv[k] for k in cnames])

    fn = jax.jit(jax.vmap(lambda uu, *a: (member(uu, *a), jax.jacfwd(member)(uu, *a)),
                          in_axes=(0, 0, 0, 0, 0, 0, 0, 0, None)))

    def mats(uu):
        return step_matrices(sp.params(sp.theta(uu)), cons.stability_dt, mech, grid)

    sfn = jax.jit(jax.vmap(lambda uu: (mats(uu), jax.jacfwd(mats)(uu))))
    return SurrogateFunctions(fn, sfn, 3 + len(cnames))


class Problem:
    """A study, the tuned space and the constraints; counts every simulation.

    ``study``: the record, its reading, the plant and the numerics (a ``Study``);
    ``space``: the tuned parameters and their box (default ``Space.make()`` around the plant's
    settings in service); ``constraints``, ``proxy``, ``amount_weight`` (the wear objective
    adds this times movements / default movements) and ``objective`` (the wear minimised).
    ``exact(settings)`` runs the exact simulator on the whole record (the reported figures);
    ``proxy(thetas, temperature)`` the smooth proxy with forward-mode Jacobians.
    """

    def __init__(self, study: Study, *, space: Optional[Space] = None,
                 constraints: Constraints = Constraints(), proxy: Proxy = Proxy(),
                 amount_weight: float = 0.0, progress: bool = False,
                 objective: Objective = Objective()):
        if not isinstance(study, Study):
            raise TypeError(f"a tuning Problem takes a govjax Study (govjax.Study(record, "
                            f"plant, numerics)), got {type(study).__name__}")
        if not amount_weight >= 0:
            raise ValueError(f"amount weight {amount_weight} must be >= 0")
        constraints.validate()
        self.study = study
        self.space = space or Space.make(base=study.plant.settings)
        self.constraints, self.proxy_spec = constraints, proxy
        self.amount_weight = float(amount_weight)
        self.objective = objective
        self.progress = progress
        cfg_proxy = _proxy_config(study, proxy)
        if objective.kind == "damage":
            cfg_proxy = with_damage_proxy(cfg_proxy, objective.exponent)
        self.proxy_runs = ProxyRuns(study, proxy, cfg_proxy, self.space)
        self.cost = study.counter()
        self.exact_runs = ExactRuns(study, self.cost, progress)
        if objective.kind == "damage":
            self.exact_runs.with_damage(objective.exponent)
        self._surrogate = None
        self._ref_exact = None
        self._ref_proxy = None

    # the study's parts, by their old names
    @property
    def mech(self) -> Mechanics:
        return self.study.plant.actuator

    @property
    def grid(self) -> GridParams:
        return self.study.plant.grid

    @property
    def numerics(self):
        return self.study.numerics

    @property
    def interval_s(self) -> float:
        return self.study.interval_s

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
                 record_s=self.study.duration_s,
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
        """(values [B, 4], jac [B, 4, P] or None): distance, std, movements, damage proxy."""
        v, j = self.proxy_runs(thetas, temperature, with_jac)
        self.cost.proxy(len(v), self.space.size if with_jac else 0, self.proxy_runs.steps)
        return v, j

    def proxy_reference(self, batch: int = 1) -> np.ndarray:
        """Proxy values of the default settings at the final temperature, computed once
        (``ProxyRuns.default_values``)."""
        if self._ref_proxy is None:
            self._ref_proxy = self.proxy_runs.default_values(batch)
            self.cost.proxy(batch, self.space.size, self.proxy_runs.steps)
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
