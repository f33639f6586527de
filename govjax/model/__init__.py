"""Model layer: settings and constants (documented pytrees), the pure blocks (filters, governor,
turbine and grid, grid inverse) and their linearisation. Knows nothing of data or simulation."""

from .governor import DEFAULT_SETTINGS, GovernorParams, Mechanics  # noqa: F401
from .grid import GridParams  # noqa: F401
