"""The paper's tables (Yang et al. 2016), its formulas (5)-(17) and their reproduction."""

from .tables import *  # noqa: F401,F403
from .tables import DEFAULT_ABS, TABLE3, TABLE4, TABLES, PaperRow  # noqa: F401
