"""What a job costs, counted in one unit: full simulations.

One *full simulation* is one exact run of one setting over the whole record of a ``Study``
(every simulated segment) at its integration step. A run of ``steps`` integration steps with
``n`` tangents (forward-mode derivatives) counts (1 + n) x steps / full steps of one: a
conservative count (a tangent costs less than a second primal pass).

The same ``CostCounter`` serves the estimate made before a job runs (``Study.cost(job)``: the
job charges what it plans to run) and the count while it runs (the job charges what it ran),
so the two can be compared (every tuning result states both).
"""

from __future__ import annotations

STEPS_PER_S = 1e7
"""Integration steps per second that a time estimate assumes (one setting's scan on one CPU
core, ~1e7 steps/s at dt 0.01 s: a day in a second)."""


def hours_of(full_simulations: float, full_steps: int) -> float:
    """The hours ``full_simulations`` of ``full_steps`` integration steps take at
    ``STEPS_PER_S``."""
    return full_simulations * full_steps / STEPS_PER_S / 3600.0


class CostCounter:
    """Simulations spent, in full-simulation equivalents (``counts``)."""

    def __init__(self, full_steps: int):
        if not full_steps > 0:
            raise ValueError(f"full_steps = {full_steps} must be > 0 integration steps")
        self.full_steps = int(full_steps)
        self.counts = dict(exact_simulations=0, proxy_values=0, proxy_gradients=0,
                           full_simulation_equivalents=0.0)

    def exact(self, n: int, steps=None) -> None:
        """``n`` exact runs of ``steps`` integration steps each (default: the whole record)."""
        steps = self.full_steps if steps is None else steps
        self.counts["exact_simulations"] += int(n)
        self.counts["full_simulation_equivalents"] += n * steps / self.full_steps

    def proxy(self, b: int, n_tan: int, steps: int) -> None:
        """``b`` proxy evaluations of ``steps`` integration steps with ``n_tan`` tangents each
        (0: values only)."""
        self.counts["proxy_gradients" if n_tan else "proxy_values"] += int(b)
        self.counts["full_simulation_equivalents"] += b * (1 + n_tan) * steps / self.full_steps

    @property
    def full_simulation_equivalents(self) -> float:
        return self.counts["full_simulation_equivalents"]


class Simulations:
    """The job of ``n`` exact simulations of the whole record (``Study.simulate``,
    ``Study.simulate_batch``)."""

    def __init__(self, n: int = 1):
        self.n = int(n)

    def charge(self, study, counter: CostCounter) -> None:
        """Charge ``counter`` (a ``CostCounter`` of ``study``'s full simulations) with the
        job's ``n`` exact runs of the whole record; ``study`` is not otherwise used."""
        counter.exact(self.n)
