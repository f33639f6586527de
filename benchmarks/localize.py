"""Local time to UTC on a month of 0.1 s data: pandas' tz_localize of every row, the
reader's conversion, and the former hand-written inference.

    PYTHONPATH=. python benchmarks/localize.py [--days 31]

Builds the naive local timestamps [ns] of October 2015 in Europe/Helsinki at 0.1 s, the hour
repeated when summer time ends included (26,820,000 rows for 31 days), and converts them to UTC
in a fresh process each with

- ``tz_localize``: pandas' ``DatetimeIndex.tz_localize(ambiguous="infer",
  nonexistent="raise")`` of every row;
- ``reader``: :func:`govjax.data.timezones.localize` (offsets per 15-minute bucket, the
  repeated hour inferred by pandas);
- ``former``: the reader's former 15-minute-bucket inference (kept below, for this comparison
  only).

Checks that each gives the UTC axis the times were made from, and prints one JSON line: wall
time [s] and the peak resident memory above the input array [MiB] of each.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
TZ = "Europe/Helsinki"
UTC_SWITCH = np.datetime64("2015-10-25T01:00:00", "ns").astype(np.int64)   # EEST -> EET
HOUR_NS = 3_600_000_000_000
METHODS = ("tz_localize", "reader", "former")


def month(days: int) -> tuple[np.ndarray, np.ndarray]:
    """(naive local times, their UTC) [ns] from local midnight of 2015-10-01, every 0.1 s."""
    start = np.datetime64("2015-10-01T00:00", "ns").astype(np.int64) - 3 * HOUR_NS
    end = np.datetime64("2015-10-01T00:00", "ns").astype(np.int64) + days * 86400 * 10 ** 9
    end -= (3 if days < 25 else 2) * HOUR_NS
    utc = np.arange(start, end, 100_000_000, dtype=np.int64)
    return utc + np.where(utc < UTC_SWITCH, 3, 2) * HOUR_NS, utc


# ---------------------------------------------------------------- the former inference
TZ_BUCKET_NS = 900 * 10 ** 9


def _bucket_offsets(b, tz, cache):
    if b in cache:
        return cache[b]
    t = pd.Timestamp(int(b) * TZ_BUCKET_NS, unit="ns")
    try:
        a = t.tz_localize(tz, ambiguous=True, nonexistent="raise")
        c = t.tz_localize(tz, ambiguous=False, nonexistent="raise")
        res = (int(a.utcoffset().total_seconds() * 1e9), int(c.utcoffset().total_seconds() * 1e9))
    except Exception as e:
        if "NonExistent" in type(e).__name__ or "nonexistent" in str(e).lower():
            res = None
        else:
            raise
    cache[b] = res
    return res


def old_localize(ns, tz):
    """The former reader's conversion (in place), the repeated hour read by its jump back;
    the branches for a repeated hour present once and the messages are left out."""
    cache, runs = {}, []
    step = 1 << 22
    for c0 in range(0, ns.size, step):
        bk = ns[c0:c0 + step] // TZ_BUCKET_NS
        starts = np.concatenate([[0], np.flatnonzero(np.diff(bk) != 0) + 1])
        ends = np.concatenate([starts[1:], [bk.size]])
        for s0, e0 in zip(starts, ends):
            off = _bucket_offsets(int(bk[s0]), tz, cache)
            if off is None:
                raise ValueError("nonexistent")
            if runs and runs[-1][1] == c0 + s0 and runs[-1][2:] == off:
                runs[-1] = (runs[-1][0], c0 + int(e0)) + off
            else:
                runs.append((c0 + int(s0), c0 + int(e0)) + off)
    groups, cur = [], None
    for r in runs:
        if r[2] != r[3]:
            cur = [r[0], r[1]] if cur is None or cur[1] != r[0] else [cur[0], r[1]]
            if groups and groups[-1][0] == cur[0]:
                groups[-1] = cur
            else:
                groups.append(cur)
        else:
            cur = None
    dst_rows = []
    for g0, g1 in groups:
        back = np.flatnonzero(np.diff(ns[g0:g1]) < 0)
        j = g0 + int(back[0]) + 1
        dst_rows += [(g0, j, True), (j, g1, False)]
    for s0, e0, a, b in runs:
        if a == b:
            ns[s0:e0] -= a
    for g0, g1, dst in dst_rows:
        for s0, e0, a, b in runs:
            lo, hi = max(s0, g0), min(e0, g1)
            if lo < hi:
                ns[lo:hi] -= a if dst else b
    return ns


# ---------------------------------------------------------------- measuring
def one(which: str, days: int) -> dict:
    from govjax.data.timezones import localize

    local, utc = month(days)
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t = time.perf_counter()
    if which == "tz_localize":
        idx = pd.DatetimeIndex(local.view("datetime64[ns]"), copy=False)
        got, hours = idx.tz_localize(TZ, ambiguous="infer", nonexistent="raise").asi8, None
    elif which == "reader":
        got, notes = localize(local, TZ, lambda i: f"row {i}")
        hours = len(notes.get("repeated_hours", []))
    else:
        got, hours = old_localize(local, TZ), 1
    wall = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return dict(method=which, rows=int(utc.size), wall_s=round(wall, 3),
                peak_above_input_mib=round(peak - base, 1), repeated_hours=hours,
                utc_exact=bool(np.array_equal(got, utc)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=int, default=31)
    ap.add_argument("--one", choices=METHODS, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(one(args.one, args.days)))
        return 0
    res = []
    for which in METHODS:
        out = subprocess.run([sys.executable, __file__, "--one", which, "--days", str(args.days)],
                             env={"PYTHONPATH": str(REPO)}, check=True, capture_output=True,
                             text=True).stdout
        res.append(json.loads(out.strip().splitlines()[-1]))
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
