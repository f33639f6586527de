"""The layouts the reader knows, and the contradictions between a layout (or a time zone)
and a file's own names or times that it refuses rather than shift every time silently."""

from __future__ import annotations

import re

import numpy as np

from .records import DataError

FINGRID_TZ = "Europe/Helsinki"
LAYOUT_TEXT = {
    "fingrid": "Fingrid 'Frequency - historical data': daily CSV 'Time,Value', "
               "YYYY-MM-DD HH:MM:SS.f in Finnish local time (Europe/Helsinki, summer time "
               "included), values in Hz, 0.1 s",
    "dtu": "DTU Nordic frequency measurements (2018 1 s, 2019 0.5 s): assumed CSV with a time "
           "column (ISO 8601 UTC or Unix seconds) and a frequency column in Hz",
    "statnett": "Statnett-style CSV: time_utc (YYYY-MM-DD HH:MM:SS, UTC), frequency_hz (Hz)",
    "csv": "generic CSV: a time column and one or more value columns",
    "parquet": "generic Parquet: a time column and one or more value columns",
}

EPOCH_WORDS = {"epoch-ms": "milliseconds", "epoch-us": "microseconds", "epoch-ns": "nanoseconds"}


def says_utc(name) -> bool:
    """Whether a column name says its times are UTC (``time_utc``, ``UTC time``, ``t_gmt``)."""
    return bool(re.search(r"(^|[^a-z])(utc|gmt)([^a-z]|$)", str(name).lower()))


def layout_contradictions(name: str, ns: np.ndarray, kind: str, lay0, fmt: str, tz) -> None:
    """Refuse a layout or a time zone that the file's own names (or times) contradict: a
    local zone for a column named UTC or for times with an offset or in epoch seconds, the
    Fingrid layout (Finnish local time) for a file whose header is not Fingrid's. ``name``:
    the first file's; ``ns``: the times read [ns]; ``lay0``: its layout (time column name,
    header)."""
    local = tz is not None and tz.strip().upper() not in ("UTC", "Z", "ETC/UTC", "GMT")
    if local and kind == "naive" and says_utc(lay0.tname):
        raise DataError(f"{name}: tz={tz!r} contradicts the time column {str(lay0.tname)!r}, "
                        "whose name says its times are UTC: leave tz= out (they are read as "
                        "UTC), or rename the column if its times really are local")
    if local and kind == "utc":
        raise DataError(f"{name}: tz={tz!r} contradicts the times of {str(lay0.tname)!r}, "
                        "which carry their own UTC offset (they are converted with it): leave "
                        "tz= out")
    if local and (kind.startswith("epoch-") or kind == "numeric" and ns.min() >= 10 ** 18):
        raise DataError(f"{name}: tz={tz!r} contradicts the times of {str(lay0.tname)!r}, "
                        "which are Unix epoch seconds (UTC by definition): leave tz= out")
    if fmt == "fingrid" and lay0.header.replace(" ", "").replace('"', "").lower() != \
            "time,value":
        raise DataError(f"{name}: format='fingrid' contradicts the file: its header is "
                        f"{lay0.header!r}, not Fingrid's 'Time,Value'; the Fingrid layout reads "
                        "the times as Finnish local time (a 2-3 h shift for times in UTC): "
                        "leave format= out (the layout is detected), or give tz= for the zone "
                        "the times are in")
    if fmt == "statnett" and local:
        raise DataError(f"{name}: format='statnett' (times in UTC) contradicts tz={tz!r}: "
                        "leave one of them out")
