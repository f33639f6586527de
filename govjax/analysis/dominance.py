"""Pareto dominance, the 2-D hypervolume, and the one reader of front files (the output of
``govjax pareto --json``) that the report and its command use."""

from __future__ import annotations

import math

import numpy as np


def dominates(a, b) -> bool:
    """a dominates b (minimisation): no worse in every objective and better in one."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return bool(np.all(a <= b) and np.any(a < b))


def nondominated(points) -> np.ndarray:
    """Boolean mask of the non-dominated rows of ``points`` [n, m] (minimisation). Of identical
    rows only the first is kept."""
    pts = np.asarray(points, float)
    n = len(pts)
    keep = np.ones(n, bool)
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            if dominates(pts[j], pts[i]) or (j < i and np.all(pts[j] == pts[i])):
                keep[i] = False
                break
    return keep


def hypervolume_2d(points, ref) -> float:
    """Area dominated by ``points`` [n, 2] and bounded by ``ref`` (minimisation); points not
    strictly better than ``ref`` in both objectives add nothing.

    >>> hypervolume_2d([[1, 3], [2, 2], [3, 1]], [4, 4])
    6.0
    """
    pts = np.asarray(points, float).reshape(-1, 2)
    ref = np.asarray(ref, float)
    pts = pts[np.all(pts < ref, axis=1)]
    if not len(pts):
        return 0.0
    pts = pts[nondominated(pts)]
    pts = pts[np.argsort(pts[:, 0])]
    hv, prev_y = 0.0, ref[1]
    for x, y in pts:
        hv += (ref[0] - x) * (prev_y - y)
        prev_y = y
    return float(hv)


def read_front(path, require_points: bool = True) -> dict:
    """A front from a JSON file, the one reader of them: the output of ``govjax pareto
    --json FILE`` (a dict with ``points``, or with ``front``) or a list of points, each with
    numbers for ``distance_pu`` and ``freq_std_hz`` (optionally ``label``, ``settings``,
    ``movements``). Returns a dict with ``points`` (those with both numbers) and, where the
    file says, ``data`` (the record's summary it was computed on). ValueError (naming the
    file and the fix) for a file that is not JSON, or (``require_points``) holds no point.

    ``path``: the JSON file; ``require_points``: refuse a file without a usable point (False:
    return it with an empty ``points``)."""
    import json

    try:
        with open(path) as fh:
            got = json.load(fh)
    except OSError as e:
        raise ValueError(f"{path}: cannot read it ({e.strerror}): give the JSON file that "
                         "govjax pareto --json FILE wrote") from None
    except ValueError:
        raise ValueError(f"{path}: not a JSON file: give the file that govjax pareto --json "
                         "FILE wrote") from None
    front = dict(got) if isinstance(got, dict) else dict(points=got)
    pts = front.get("points", front.get("front"))

    def ok(q):
        return isinstance(q, dict) and all(
            isinstance(q.get(k), (int, float)) and not isinstance(q.get(k), bool)
            and math.isfinite(q.get(k)) for k in ("distance_pu", "freq_std_hz"))

    pts = [q for q in pts if ok(q)] if isinstance(pts, list) else []
    if not pts and require_points:
        raise ValueError(f"{path}: holds no front (a list of points, each with distance_pu and "
                         "freq_std_hz): give the file that govjax pareto --json FILE wrote")
    front["points"] = pts
    front.pop("front", None)
    if not isinstance(front.get("data"), dict):
        front.pop("data", None)
    return front
