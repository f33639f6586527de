"""govjax: tune hydropower governors for longer guide-vane life, in JAX.

Importing govjax enables float64 in JAX (indicators accumulate over millions of steps) and
sets the XLA CPU option its scans need (see ``govjax._xla``). JAX itself is imported only
when a name that needs it is first used (``govjax.simulate``, ``govjax.GovernorParams``, ...),
so that ``import govjax`` and the command line's help start fast.
"""

import os as _os
import sys as _sys

from . import _xla

_xla.configure()

if "jax" in _sys.modules:       # imported before govjax: switch float64 on directly
    _sys.modules["jax"].config.update("jax_enable_x64", True)
else:                           # read by JAX when it is imported
    _os.environ["JAX_ENABLE_X64"] = "1"

_EXPORTS = {
    "DEFAULT_SETTINGS": "model.governor", "GovernorParams": "model.governor",
    "Mechanics": "model.governor", "GridParams": "model.grid", "Numerics": "model.numerics",
    "Plant": "model.plant", "read_plant": "model.plant", "read_frequency": "data.readers",
    "SimResult": "sim.drivers", "simulate_traced": "sim.drivers",
    "Study": "sim.study", "simulate": "sim.study",
}
__all__ = list(_EXPORTS)
__version__ = "0.1.0"


def __getattr__(name):
    if name in _EXPORTS:
        from importlib import import_module

        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'govjax' has no attribute {name!r}")
