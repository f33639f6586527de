"""The paper's tables (Yang et al. 2016), its formulas (5)-(17) and their reproduction."""

from .tables import DEFAULT_ABS, TABLE3, TABLE4, TABLES, PaperRow

__all__ = ["DEFAULT_ABS", "TABLE3", "TABLE4", "TABLES", "PaperRow"]
