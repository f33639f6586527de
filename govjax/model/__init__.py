"""Model layer: settings and constants (documented pytrees), how a run is discretised
(``numerics``), the pure blocks (filters, governor, plant and grid, grid inverse), one step of
the closed loop (``loop``) and the linearisation. Knows nothing of data or simulation."""

from .governor import DEFAULT_SETTINGS, GovernorParams, Mechanics  # noqa: F401
from .grid import GridParams  # noqa: F401
from .numerics import Numerics  # noqa: F401
