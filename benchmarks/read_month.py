"""Reading a month of Fingrid 0.1 s data: time and peak memory.

    PYTHONPATH=. python benchmarks/read_month.py [--dir DIR] [--zip] [--days 31] [--keep]

Writes October 2015 (31 daily files in Fingrid's layout, ``Time,Value`` in Finnish local time,
the 25-hour day of the end of summer time included: 26,820,000 rows, ~0.8 GB) from the
synthetic Nordic record at 0.1 s (values to the mHz), then reads the folder (or, with
``--zip``, a monthly zip of it) in a fresh Python process with
``govjax.data.readers.read_frequency`` (resampled to 1 s, the default) and reports the wall time
and the peak resident memory of that process (``ru_maxrss``: imports of numpy, pandas, scipy
and JAX included). Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
UTC_SWITCH = np.datetime64("2015-10-25T01:00:00", "ns").astype(np.int64)   # EEST -> EET


def _civil(days):
    """(year, month, day) from days since 1970-01-01 (vectorised, proleptic Gregorian)."""
    z = days + 719468
    era = np.floor_divide(z, 146097)
    doe = z - era * 146097
    yoe = (doe - doe // 1460 + doe // 36524 - doe // 146096) // 365
    y = yoe + era * 400
    doy = doe - (365 * yoe + yoe // 4 - yoe // 100)
    mp = (5 * doy + 2) // 153
    d = doy - (153 * mp + 2) // 5 + 1
    m = np.where(mp < 10, mp + 3, mp - 9)
    return y + (m <= 2), m, d


def _digits(out, col, v, width):
    for k in range(width - 1, -1, -1):
        out[:, col + k] = 48 + v % 10
        v = v // 10


def fingrid_day_bytes(utc_ns: np.ndarray, mhz: np.ndarray) -> bytes:
    """Fingrid's daily CSV for these UTC times [ns] and values [integer mHz]."""
    off = np.where(utc_ns < UTC_SWITCH, 3, 2) * 3_600_000_000_000
    loc = utc_ns + off
    tenths = loc // 100_000_000
    sec, ten = tenths // 10, tenths % 10
    days, sod = np.floor_divide(sec, 86400), sec % 86400
    y, mo, d = _civil(days)
    n = utc_ns.size
    out = np.zeros((n, 29), np.uint8)
    _digits(out, 0, y, 4)
    out[:, 4] = out[:, 7] = 45
    _digits(out, 5, mo, 2)
    _digits(out, 8, d, 2)
    out[:, 10] = 32
    _digits(out, 11, sod // 3600, 2)
    out[:, 13] = out[:, 16] = 58
    _digits(out, 14, sod // 60 % 60, 2)
    _digits(out, 17, sod % 60, 2)
    out[:, 19] = 46
    out[:, 20] = 48 + ten
    out[:, 21] = 44
    _digits(out, 22, mhz // 1000, 2)
    out[:, 24] = 46
    _digits(out, 25, mhz % 1000, 3)
    out[:, 28] = 10
    return b"Time,Value\n" + out.tobytes()


def write_month(folder: Path, days: int = 31) -> int:
    sys.path.insert(0, str(REPO))
    from govjax.data import synthetic_nordic

    hz = synthetic_nordic(days=days + 1 / 24, interval_s=0.1, seed=2015).hz
    mhz = np.rint(hz * 1000).astype(np.int64)
    del hz
    folder.mkdir(parents=True, exist_ok=True)
    rows, pos = 0, 0
    for k in range(days):
        # local midnight to local midnight, in UTC
        start = np.datetime64(f"2015-10-{k + 1:02d}T00:00", "ns").astype(np.int64)
        end = start + 86400 * 10 ** 9
        start -= (3 if k + 1 <= 25 else 2) * 3_600_000_000_000
        end -= (3 if k + 1 < 25 else 2) * 3_600_000_000_000
        t = np.arange(start, end, 100_000_000, dtype=np.int64)
        (folder / f"2015-10-{k + 1:02d}.csv").write_bytes(
            fingrid_day_bytes(t, mhz[pos:pos + t.size]))
        pos += t.size
        rows += t.size
    return rows


READ = r"""
import json, resource, sys, time
t0 = time.perf_counter()
from govjax.data.readers import read_frequency
t1 = time.perf_counter()
rec = read_frequency(sys.argv[1])
t2 = time.perf_counter()
print(json.dumps(dict(import_s=t1 - t0, read_s=t2 - t1, rows=rec.report["rows_read"],
                      samples=rec.n, interval_s=rec.interval_s, start=str(rec.start),
                      segments=len(rec.segments), sampling_s=rec.report["sampling_s"],
                      repeated_hours=len(rec.report.get("repeated_hours", [])),
                      gaps=rec.report["gaps"]["count"],
                      peak_rss_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)))
"""


def measure(path: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", READ, str(path)], env=env, check=True,
                         capture_output=True, text=True).stdout
    res = json.loads(out.strip().splitlines()[-1])
    res["process_wall_s"] = time.perf_counter() - t0
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", help="write (or reuse) the month here (default: a temp folder)")
    ap.add_argument("--zip", action="store_true", help="read a monthly zip of the files")
    ap.add_argument("--days", type=int, default=31)
    ap.add_argument("--keep", action="store_true", help="keep the written files")
    args = ap.parse_args(argv)
    tmp = None
    folder = Path(args.dir) if args.dir else Path(tmp := tempfile.mkdtemp(prefix="govjax-month-"))
    if not any(folder.glob("2015-10-*.csv")):
        t = time.perf_counter()
        rows = write_month(folder, args.days)
        print(f"wrote {rows} rows in {time.perf_counter() - t:.0f} s to {folder}", file=sys.stderr)
    path = folder
    if args.zip:
        path = folder.parent / (folder.name + ".zip")
        if not path.exists():
            with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
                for f in sorted(folder.glob("*.csv")):
                    zf.write(f, f"2015-10/{f.name}")
    res = measure(path)
    res["source"] = "zip" if args.zip else "folder"
    print(json.dumps(res))
    if tmp and not args.keep:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
        if args.zip:
            path.unlink(missing_ok=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
