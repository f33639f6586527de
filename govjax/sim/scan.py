"""The scan and its drivers under the one name the rest of govjax imports them by.

The scan itself (configuration, state, one integration step, the interval bodies, ``run_chunk``)
is ``govjax.sim.engine``; the drivers (``simulate``, ``trace``, ``simulate_traced``,
``SimResult``, ``summarize``, ``result_dict``) are ``govjax.sim.simulate``, which imports the
engine. Re-exporting the drivers from the engine itself would make the two import each other,
so this module does it for both.
"""

from ..model.governor import GovernorParams, Mechanics  # noqa: F401
from ..model.grid import GridParams  # noqa: F401
from ..model.numerics import Numerics  # noqa: F401
from .engine import (SimConfig, SimState, finalize, initial_state, make_config,  # noqa: F401
                     run_chunk, run_chunk_batched, run_inputs)
from .simulate import (SimResult, result_dict, simulate, simulate_traced, summarize,  # noqa: F401
                       trace, validate_inputs)
