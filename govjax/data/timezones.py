"""Local times without an offset to UTC, with the reader's messages.

Every zone's offset changes on a quarter hour, so the offsets are looked up (pandas'
``tz_localize``) once per local 15-minute bucket that the data touch, and applied to the
rows in place (no array of the record's length: a month of 0.1 s data in well under a
second; ``benchmarks/localize.py`` measures it against ``tz_localize`` of every row, which
takes ~7 times as long and 0.8 GiB more memory). The hour repeated when summer time ends is left to
pandas' ``tz_localize(ambiguous="infer")``: its first pass is summer time, its second
standard time. A repeated hour present only once is placed where it continues the times
before it (or, at the start of the data, the times after it); a file wholly inside one pass
cannot be told and is refused. A time inside the hour skipped when summer time begins is
refused: the times are not in that zone.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import pandas as pd

from .records import DataError

BUCKET_NS = 900 * 10 ** 9
"""Local times are converted in 15-minute buckets (one offset per bucket)."""
CHUNK = 1 << 22
"""Rows per chunk of the bucket pass (memory)."""
FIRST_PASS_RULE = "first pass summer time, second pass standard time"


def check_zone(tz: str) -> None:
    """Refuse a name that is not a time zone."""
    try:
        pd.Timestamp("2000-01-01").tz_localize(tz)
    except Exception as e:  # pandas/zoneinfo raise several types for an unknown zone
        raise DataError(f"tz={tz!r} is not a known time zone ({e}): use e.g. 'UTC' or "
                        "'Europe/Helsinki'") from None


def localize(ns: np.ndarray, tz: str, where: Callable[[int], str]) -> tuple[np.ndarray, dict]:
    """Naive local times [ns] in ``tz`` to UTC [ns], in place, and notes for the report (the
    zone, and how each repeated hour was read). ``where(i)`` names row i in a message."""
    check_zone(tz)
    notes: dict = dict(time_zone=f"{tz} local time (no offset in the file), converted to UTC")
    groups = []                                  # rows of the repeated hours: [start, end)
    for s0, e0, summer, standard in _bucket_runs(ns, tz):
        if summer is None:
            raise DataError(f"{where(s0)}: {pd.Timestamp(int(ns[s0]))} does not exist in {tz} "
                            "local time (the hour skipped when summer time begins): the times "
                            "are not that local time; pass tz='UTC' (--tz UTC) or the zone they "
                            "are in")
        if summer == standard:
            ns[s0:e0] -= summer
        elif groups and groups[-1][1] == s0:
            groups[-1][1] = e0
        else:
            groups.append([s0, e0])
    rules = [_repeated_hour(ns, g0, g1, tz, where) for g0, g1 in groups]
    if rules:
        notes["repeated_hours"] = rules
    return ns, notes


def _bucket_runs(ns: np.ndarray, tz: str):
    """(first row, end row, summer offset, standard offset [ns]) of each run of rows in one
    local 15-minute bucket; the offsets are equal outside the repeated hour and None in the
    hour that does not exist."""
    for c0 in range(0, ns.size, CHUNK):
        bk = ns[c0:c0 + CHUNK] // BUCKET_NS
        starts = np.concatenate([[0], np.flatnonzero(np.diff(bk) != 0) + 1])
        ends = np.concatenate([starts[1:], [bk.size]])
        local = pd.DatetimeIndex((bk[starts] * BUCKET_NS).view("datetime64[ns]"))
        off = []
        for ambiguous in (True, False):
            u = local.tz_localize(tz, ambiguous=np.full(starts.size, ambiguous),
                                  nonexistent="NaT")
            off.append([None if na else int(d) for na, d in zip(u.isna(), local.asi8 - u.asi8)])
        for s0, e0, a, b in zip(starts.tolist(), ends.tolist(), *off):
            yield c0 + s0, c0 + e0, a, b


def _repeated_hour(ns, g0: int, g1: int, tz: str, where) -> dict:
    """Rows [g0, g1) of a repeated hour to UTC, in place: with its jump back, pandas infers
    the two passes; present once, the reading that continues the times around it. Returns
    the report of how they were read."""
    idx = pd.DatetimeIndex(ns[g0:g1].view("datetime64[ns]"))
    back = np.flatnonzero(np.diff(ns[g0:g1]) < 0)
    rule = dict(start=str(pd.Timestamp(int(ns[g0]))), rows=g1 - g0)
    if back.size > 1:
        raise DataError(f"{where(g0 + int(back[1]) + 1)}: the repeated hour of the end of "
                        "summer time jumps back more than once: sort the file's rows or remove "
                        "the rows repeated a third time")
    if back.size == 1:
        j = int(back[0]) + 1
        try:
            utc = idx.tz_localize(tz, ambiguous="infer").asi8
        except ValueError:      # a time given twice inside a pass: pandas sees two jumps
            utc = idx.tz_localize(tz, ambiguous=np.arange(g1 - g0) < j).asi8
        rule.update(summer_time_rows=j, rule=FIRST_PASS_RULE)
    else:
        dst, basis = _present_once(ns, g0, g1, idx, tz, where)
        utc = idx.tz_localize(tz, ambiguous=np.full(g1 - g0, dst)).asi8
        rule.update(summer_time_rows=g1 - g0 if dst else 0,
                    rule=f"the repeated hour is present once: read as "
                         f"{'summer' if dst else 'standard'} time ({basis})")
    ns[g0:g1] = utc
    return rule


def _present_once(ns, g0, g1, idx, tz, where) -> tuple[bool, str]:
    """(summer time?, why) for a repeated hour present once: the reading that continues the
    (already converted) time before it, or at the start of the data the time after it."""
    summer = idx[[0, -1]].tz_localize(tz, ambiguous=np.ones(2, bool)).asi8
    standard = idx[[0, -1]].tz_localize(tz, ambiguous=np.zeros(2, bool)).asi8
    if g0 > 0:
        prev = int(ns[g0 - 1])
        return (abs(int(summer[0]) - prev) <= abs(int(standard[0]) - prev),
                "continues the times before it")
    if g1 < ns.size:
        nxt = int(ns[g1])
        return (abs(nxt - int(summer[1])) < abs(nxt - int(standard[1])),
                "continues into the times after it")
    raise DataError(f"{where(g0)}: every time lies in the hour that is repeated when summer "
                    f"time ends in {tz}, and there is no time before or after it to tell the "
                    "summer pass from the standard one: give a longer file, or its fixed offset "
                    "as tz (e.g. 'Etc/GMT-3' for summer time, 'Etc/GMT-2' for standard time in "
                    "Finland)")
