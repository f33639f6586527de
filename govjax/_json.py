"""One conversion of results to JSON-able Python values, for every command and report.

A base module: it imports nothing of govjax, and every layer may use it.
"""

from __future__ import annotations

import math

import numpy as np


def jsonable(x):
    """Dicts, lists and tuples recursively; numpy and JAX scalars as Python numbers, arrays as
    lists; non-finite floats as None (JSON has no NaN); anything else as its ``str``."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray) and x.ndim > 0:
        return [jsonable(v) for v in x.tolist()]
    if hasattr(x, "item") and callable(x.item) and not isinstance(x, (str, bytes)):
        try:
            x = x.item()
        except (TypeError, ValueError):
            return str(x)
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (str, int, float, bool)) or x is None:
        return x
    return str(x)
