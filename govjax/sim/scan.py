"""The scan and its drivers under the one name the rest of govjax imports them by.

The scan itself (configuration, state, one integration step, the interval bodies, ``run_chunk``)
is ``govjax.sim.engine``; the drivers (``simulate``, ``trace``, ``simulate_traced``,
``SimResult``, ``result_dict``) are ``govjax.sim.simulate``, which imports the engine.
Re-exporting the drivers from the engine itself would make the two import each other, so this
module does it for both.
"""

from ..model.governor import GovernorParams  # noqa: F401
from ..model.numerics import Numerics  # noqa: F401
from .engine import make_config  # noqa: F401
from .simulate import SimResult, result_dict, simulate, simulate_traced, trace  # noqa: F401
