"""govjax: tune hydropower governors for longer guide-vane life, in JAX.

Importing govjax enables float64 in JAX (indicators accumulate over millions of steps) and
sets the XLA CPU option its scans need (see ``govjax._xla``).
"""

from . import _xla

_xla.configure()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

from .model.governor import DEFAULT_SETTINGS, GovernorParams, Mechanics  # noqa: E402
from .model.grid import GridParams  # noqa: E402
from .model.numerics import Numerics  # noqa: E402
from .sim.drivers import SimResult, simulate, simulate_traced  # noqa: E402

__all__ = [
    "DEFAULT_SETTINGS", "GovernorParams", "Mechanics", "GridParams", "Numerics", "SimResult",
    "simulate", "simulate_traced",
]
__version__ = "0.1.0"
