"""What a reader reads (:class:`Quantity`), and the units of frequency: detection, the
plausibility check, conversion to Hz."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .records import F0, DataError
from ..defaults import FREQUENCY_UNITS

UNITS = FREQUENCY_UNITS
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
MIN_HZ_DEV_STD = MIN_MHZ_STD / 1000.0
"""Smallest std [Hz] of values detected as a deviation in Hz: quieter values are a constant
(e.g. a column of zeros, which would read as exactly 50 Hz) or another unit (kHz)."""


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
    contradicts: Optional[Callable] = None
    """``contradicts(unit, values) -> why or None``: a given unit that the values' range
    rules out (the reader refuses it)."""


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
    the 99th percentile of |v| below 1 is Hz (a grid's deviations stay within ±1 Hz) provided
    they vary (std >= 0.5 mHz: a column of zeros is not a perfect 50 Hz, and a kHz column of
    absolute frequency, ~0.05, is not a deviation), between 5
    and 1000 is mHz (a grid is never that quiet in Hz nor that disturbed in mHz) provided the
    values vary (std >= 0.5 mHz; a constant offset such as a 60 Hz grid's absolute frequency
    is not a deviation); in between, or beyond, the unit is ambiguous and None is returned.
    """
    med = float(np.median(v))
    if HZ_RANGE[0] <= med <= HZ_RANGE[1]:
        return "hz", f"median {med:.6g} Hz is within {HZ_RANGE[0]:g}..{HZ_RANGE[1]:g}: absolute Hz"
    p99 = float(np.percentile(np.abs(v), 99))
    sd = float(np.std(v))
    if p99 <= 1.0 and sd < MIN_HZ_DEV_STD:
        return None, _too_quiet(med, sd)
    if p99 <= 1.0:
        return "hz-deviation", (f"median {med:.3g} is not near 50 and 99 % of |values| are "
                                f"<= {p99:.3g} (< 1): a deviation in Hz")
    if 5.0 <= p99 <= 1000.0 and sd >= MIN_MHZ_STD:
        return "mhz-deviation", (f"median {med:.3g} is not near 50 and 99 % of |values| are "
                                 f"<= {p99:.3g} (5..1000): a deviation in mHz")
    if 5.0 <= p99 <= 1000.0 and _other_unit(med):
        return None, f"median {med:.3g}: not a frequency in Hz nor a deviation" + _other_unit(med)
    if 5.0 <= p99 <= 1000.0:
        return None, (f"median {med:.3g}, 99 % of |values| <= {p99:.3g} would be mHz, but they "
                      f"vary by only {sd:.3g} (std < {MIN_MHZ_STD:g} mHz): too quiet for a "
                      "grid in mHz; is this absolute frequency of another grid (e.g. 60 Hz)?")
    return None, (f"median {med:.3g}, 99th percentile of |values| {p99:.3g}: neither absolute "
                  "Hz (45..55), nor a deviation in Hz (< 1), nor in mHz (5..1000)"
                  + _other_unit(med))


def _other_unit(med: float) -> str:
    """'; they look like kHz (...)' when the median is 50 Hz in kHz or mHz, else ''."""
    if HZ_RANGE[0] <= -med <= HZ_RANGE[1]:
        return (f"; the median {med:.6g} is a negative frequency: the sign is flipped in the "
                "export; fix the column's sign")
    for scale, name in ((1000.0, "kHz"), (1e-3, "absolute mHz")):
        if HZ_RANGE[0] <= med * scale <= HZ_RANGE[1]:
            return (f"; the median {med:.6g} is {med * scale:.6g} Hz in {name}: the likely unit "
                    f"is {name}; convert the column to Hz (multiply by {scale:g})")
    return ""


def _too_quiet(med: float, sd: float) -> str:
    if med == 0 and sd == 0:
        return ("every value is 0: read as a deviation that is exactly 50 Hz throughout, which "
                "no grid holds; a column of zeros is an empty or broken export (if it really "
                "is a deviation, pass unit='hz-deviation')")
    return (f"median {med:.3g} would be a deviation in Hz, but the values vary by only "
            f"{sd:.3g} (std < {MIN_HZ_DEV_STD:g} Hz): too quiet for a grid"
            + (_other_unit(med) or "; if it really is a deviation in Hz, pass "
               "unit='hz-deviation'"))


def unit_contradiction(unit: str, v: np.ndarray) -> Optional[str]:
    """Why the finite values ``v`` rule out the given frequency ``unit`` (None when they
    do not): absolute Hz (median 45..55) given as a deviation; a deviation in Hz or kHz
    values (too quiet to be mHz) given as mHz; mHz values (beyond +-5) given as Hz."""
    if v.size == 0 or unit == "hz":
        return None
    med = float(np.median(v))
    sd = float(np.std(v))
    p99 = float(np.percentile(np.abs(v), 99))
    absolute = HZ_RANGE[0] <= med <= HZ_RANGE[1]
    if unit == "hz-deviation":
        if absolute:
            return (f"the median {med:.6g} is absolute frequency in Hz, not a deviation (read "
                    f"as one it lies at {F0 + med:.6g} Hz, far outside the plausible band of a "
                    "deviation, +-5 Hz): pass unit='hz'")
        if p99 > HZ_RANGE[1] - F0:
            return (f"99 % of |values| are up to {p99:.3g}, beyond the +-5 Hz a deviation in Hz "
                    "stays within: they look like mHz; pass unit='mhz-deviation'")
        if 0 < sd < MIN_HZ_DEV_STD and _other_unit(med):
            return _too_quiet(med, sd)
        return None
    if absolute and sd < MIN_MHZ_STD:
        return (f"the median {med:.6g} with a std of {sd:.3g} is absolute frequency in Hz (a "
                f"deviation in mHz varies by more than {MIN_MHZ_STD:g} mHz): pass unit='hz'")
    if 0 < sd < MIN_MHZ_STD:
        return (f"the values vary by only {sd:.3g} (std < {MIN_MHZ_STD:g}), too little for mHz "
                f"(median {med:.3g}): they look like a deviation in Hz; pass "
                "unit='hz-deviation'" + _other_unit(med))
    return None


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
        other = _other_unit(med)
        if med == 0 and not np.any(raw[np.isfinite(raw)]):
            hint = ("every value is 0, which is not a frequency in Hz: if the column is a "
                    "deviation pass unit='hz-deviation'")
        elif other:
            hint = other.lstrip("; ")
        elif abs(med) < 45:
            hint = "the values look like a deviation: pass unit='hz-deviation' or 'mhz-deviation'"
        else:
            hint = "remove or blank those lines (blank cells are interpolated as gaps)"
        raise DataError(f"column {str(name)!r}: {int(bad.sum())} values are not absolute "
                        f"frequency within {HZ_RANGE[0]:g}..{HZ_RANGE[1]:g} Hz (first at "
                        f"{first}; median {med:g}): {hint}")
    lim = HZ_RANGE[1] - F0 if unit == "hz-deviation" else 1000.0 * (HZ_RANGE[1] - F0)
    raise DataError(f"column {str(name)!r}: {int(bad.sum())} values exceed ±{lim:g}, "
                    f"implausible for unit={unit!r} (first at {first}): check the unit "
                    "(unit='hz' for absolute Hz) or remove those lines")


FREQUENCY = Quantity("frequency", "Hz", detect_unit, to_hz,
                     "unit='hz', unit='hz-deviation' or unit='mhz-deviation'", check_plausible,
                     unit_contradiction)
