"""What a reader reads (:class:`Quantity`), and the units of frequency: detection, the
plausibility check, conversion to Hz."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .records import F0, DataError

UNITS = ("hz", "hz-deviation", "mhz-deviation")
UNIT_ALIASES = {
    "hz": "hz", "absolute": "hz",
    "hz-deviation": "hz-deviation", "hz_deviation": "hz-deviation", "hz-dev": "hz-deviation",
    "deviation": "hz-deviation",
    "mhz-deviation": "mhz-deviation", "mhz_deviation": "mhz-deviation", "mhz": "mhz-deviation",
    "mhz-dev": "mhz-deviation",
}
HZ_RANGE = (45.0, 55.0)
"""Absolute frequency [Hz] accepted as 'near 50 Hz' (and, converted, the plausible range of a
deviation: within ±5 Hz, ±5000 mHz)."""
MIN_MHZ_STD = 0.5
"""Smallest std [mHz] of values detected as a deviation in mHz (any real grid varies more)."""


@dataclass(frozen=True)
class Quantity:
    """What a reader reads: its name, the label of its converted unit, ``detect(values) ->
    (unit or None, why)``, ``convert(values, unit)`` to the converted unit, the hint for a
    unit that cannot be told, and an optional ``check(unit, converted, raw, name, where)``
    that refuses implausible values."""

    name: str
    label: str
    detect: Callable
    convert: Callable
    unit_hint: str
    check: Optional[Callable] = None


def frequency_unit(unit) -> str:
    """The canonical name of a frequency unit (or ``auto``); DataError for an unknown one."""
    u = str(unit or "auto").strip().lower()
    if u == "auto":
        return u
    if u not in UNIT_ALIASES:
        raise DataError(f"unit={unit!r} is not known: use 'auto', 'hz', 'hz-deviation' or "
                        "'mhz-deviation'")
    return UNIT_ALIASES[u]


def detect_unit(v: np.ndarray) -> tuple[Optional[str], str]:
    """(unit or None, why) from the finite values of a frequency column.

    Absolute Hz when the median is within 45..55; else a deviation, told apart by magnitude:
    the 99th percentile of |v| below 1 is Hz (a grid's deviations stay within ±1 Hz), between 5
    and 1000 is mHz (a grid is never that quiet in Hz nor that disturbed in mHz) provided the
    values vary (std >= 0.5 mHz; a constant offset such as a 60 Hz grid's absolute frequency
    is not a deviation); in between, or beyond, the unit is ambiguous and None is returned.
    """
    med = float(np.median(v))
    if HZ_RANGE[0] <= med <= HZ_RANGE[1]:
        return "hz", f"median {med:.6g} Hz is within {HZ_RANGE[0]:g}..{HZ_RANGE[1]:g}: absolute Hz"
    p99 = float(np.percentile(np.abs(v), 99))
    if p99 <= 1.0:
        return "hz-deviation", (f"median {med:.3g} is not near 50 and 99 % of |values| are "
                                f"<= {p99:.3g} (< 1): a deviation in Hz")
    sd = float(np.std(v))
    if 5.0 <= p99 <= 1000.0 and sd >= MIN_MHZ_STD:
        return "mhz-deviation", (f"median {med:.3g} is not near 50 and 99 % of |values| are "
                                 f"<= {p99:.3g} (5..1000): a deviation in mHz")
    if 5.0 <= p99 <= 1000.0:
        return None, (f"median {med:.3g}, 99 % of |values| <= {p99:.3g} would be mHz, but they "
                      f"vary by only {sd:.3g} (std < {MIN_MHZ_STD:g} mHz): too quiet for a "
                      "grid in mHz; is this absolute frequency of another grid (e.g. 60 Hz)?")
    return None, (f"median {med:.3g}, 99th percentile of |values| {p99:.3g}: neither absolute "
                  "Hz (45..55), nor a deviation in Hz (< 1), nor in mHz (5..1000)")


def to_hz(v: np.ndarray, unit: str) -> np.ndarray:
    """Values in ``unit`` as absolute frequency [Hz] (the same array for Hz)."""
    if unit == "hz":
        return v
    if unit == "hz-deviation":
        return F0 + v
    return F0 + v / 1000.0


def check_plausible(unit: str, hz: np.ndarray, raw: np.ndarray, name, where) -> None:
    """Refuse values outside 45..55 Hz once converted (NaN are absent values): not absolute
    frequency in Hz, or a deviation beyond ±5 Hz (±5000 mHz). ``raw``: the values as read,
    ``where(i)`` names row i."""
    bad = (hz < HZ_RANGE[0]) | (hz > HZ_RANGE[1])
    if not bad.any():
        return
    i = int(np.argmax(bad))
    first = f"{where(i)}: {raw[i]:g}"
    if unit == "hz":
        med = float(np.nanmedian(raw))
        hint = ("the values look like a deviation: pass unit='hz-deviation' or "
                "'mhz-deviation'" if abs(med) < 45 else
                "remove or blank those lines (blank cells are interpolated as gaps)")
        raise DataError(f"column {str(name)!r}: {int(bad.sum())} values are not absolute "
                        f"frequency within {HZ_RANGE[0]:g}..{HZ_RANGE[1]:g} Hz (first at "
                        f"{first}; median {med:g}): {hint}")
    lim = HZ_RANGE[1] - F0 if unit == "hz-deviation" else 1000.0 * (HZ_RANGE[1] - F0)
    raise DataError(f"column {str(name)!r}: {int(bad.sum())} values exceed ±{lim:g}, "
                    f"implausible for unit={unit!r} (first at {first}): check the unit "
                    "(unit='hz' for absolute Hz) or remove those lines")


FREQUENCY = Quantity("frequency", "Hz", detect_unit, to_hz,
                     "unit='hz', 'hz-deviation' or 'mhz-deviation' (--unit)", check_plausible)
