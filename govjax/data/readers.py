"""Readers for the frequency records users have, with cleaning that says what it did.

:func:`read_frequency` reads one record from

- a single file: CSV / TSV / TXT (optionally gzipped) or Parquet (needs ``pyarrow``:
  ``pip install 'govjax[parquet]'``);
- a folder (its data files, read in time order), a ``.zip`` or ``.7z`` archive (``.7z``
  needs ``py7zr``: ``pip install 'govjax[7z]'``), a glob pattern, or a list of files;

in one of these layouts (``format=``):

``fingrid``
    Fingrid's open data "Frequency - historical data" (0.1 s, 2015 onward): monthly archives
    of daily CSV files, each with the header ``Time,Value`` and rows
    ``YYYY-MM-DD HH:MM:SS.f,49.984`` (the layout Fingrid documents). The times are Finnish
    local time (Europe/Helsinki) without an offset, so the day summer time begins skips the
    hour 03:00-04:00 and the day it ends repeats 03:00-04:00: the repeated hour's first pass
    is read as summer time (+03:00), its second as standard time (+02:00). A repeated hour
    present only once is placed where it continues the times before it (or, at the start of
    the data, the times after it); the report says which. Values are absolute Hz.
    ``auto`` picks this layout for a header of exactly ``Time,Value`` sampled every 0.1 s.
``dtu``
    DTU's "Grid Frequency Measurements of the Nordic Power System" (Thingvad & Marinelli;
    2018 at 1 s, doi 10.11583/DTU.12240260; 2019 at 0.5 s, doi 10.11583/DTU.12758573). Their
    file layout could not be checked here; assumed: CSV files (one per period, possibly in a
    zip) with one header line, a time column (ISO 8601 timestamps in UTC, or Unix epoch
    seconds) and a frequency column in Hz (its name contains "freq", or it is the only
    numeric column). Days without measurements become gaps (so segments).
``statnett``
    The layout of ``../shared/data``: ``time_utc`` (``YYYY-MM-DD HH:MM:SS``, UTC),
    ``frequency_hz`` (Hz), 1 s; values published ~10 s apart and held (see
    :func:`govjax.data.input_for_scan`).
``csv`` / ``parquet``
    Generic: long (a time column and a value column) or wide (a time column and one column
    per site: choose with ``column=``). Times: ISO timestamps (with an offset, or naive =
    ``tz``, default UTC), Unix epoch seconds (numbers >= 1e9), seconds from the start
    (smaller numbers), or times of day without a date (read as one day, and said so).
    Values: absolute Hz, or deviations in Hz or mHz (``unit=``, else detected; always
    reported).

Cleaning, every step reported in ``record.report``:

- timestamps that jump back: refused with the line (``order='refuse'``), or sorted
  (``order='sort'``, counted);
- duplicated timestamps: identical rows dropped; differing values refused
  (``duplicates='refuse'``) or resolved by a stated rule (``'first'``, ``'last'``,
  ``'mean'``);
- spikes: values outside ``spike_band_hz`` (default 47.5..52.5 Hz, beyond which the Nordic
  grid code lets generators trip) are taken out and treated as missing; more than
  :data:`MAX_SPIKE_FRACTION` of them is refused as a wrong unit or a broken file;
- gaps (missing timestamps, empty cells, spikes): linearly interpolated up to ``max_gap_s``;
  longer ones split the record into segments (``long_gaps='split'``, a
  :class:`govjax.segments.SegmentedRecord`) that are simulated separately and summed,
  refused (``'refuse'``), or interpolated and warned about (``'interpolate'``);
- resampling (``resample='auto'``): data sampled faster than 1 s (Fingrid 0.1 s, DTU 2019
  0.5 s) are low-pass filtered and decimated to 1 s, the paper's input step
  (``scipy.signal.resample_poly``: a Kaiser-windowed FIR, zero phase, so the time axis is
  not shifted; each segment starts on a whole second).

Every refusal is a :class:`govjax.data.DataError` that names the file, the line (or time)
and the fix. Memory: text is parsed in blocks of :data:`BLOCK_BYTES`; only the numeric
columns are kept (a month of 0.1 s data, 26.8 million rows, in well under 2 GiB).
"""

from __future__ import annotations

from .._json import jsonable

import contextlib
import glob
import gzip
import io
import math
import re
import tempfile
import zipfile
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

import numpy as np
import pandas as pd

from ..data import records as _d
from ..data.records import F0, DataError, FrequencyRecord, _runs, parse_timestamps

FORMATS = ("auto", "fingrid", "dtu", "statnett", "csv", "parquet")
FINGRID_TZ = "Europe/Helsinki"
SPIKE_BAND_HZ = (47.5, 52.5)
"""Plausible band [Hz]: outside it a sample is a spike (Nordic grid code: generators may trip
below 47.5 Hz and above 51.5-52.5 Hz, so a measured value outside is a glitch)."""
MAX_SPIKE_FRACTION = 0.05
"""More than this fraction of samples (and more than 3) outside the plausible band is refused
(a wrong unit or a broken file, not spikes)."""
BLOCK_BYTES = 32 << 20
"""Text is parsed in blocks of this many bytes."""
RESAMPLE_TO_S = 1.0
"""Input step [s] that ``resample='auto'`` gives data sampled faster (the paper's 1 s)."""
TEXT_SUFFIXES = (".csv", ".txt", ".tsv", ".dat")
PARQUET_SUFFIXES = (".parquet", ".pq")
DUPLICATE_RULES = ("refuse", "first", "last", "mean")
ORDER_RULES = ("refuse", "sort")
LONG_GAP_RULES = ("split", "refuse", "interpolate")
MAX_LISTED = _d.MAX_GAPS_LISTED

_TIME_OF_DAY = re.compile(r"^\s*\d{1,2}:\d{2}(:\d{2}(\.\d+)?)?\s*$")
_ISO_FAST = re.compile(rb"^\d{4}-\d{2}-\d{2}[ T]\d{2}:\d{2}:\d{2}(\.\d{1,9})?$")


# ============================================================================ sources
@dataclass
class Member:
    """One data file of a source: a display name, how to open it (binary), its kind."""

    name: str
    open: Callable[[], Any]
    kind: str  # "text" or "parquet"


def _kind(name: str) -> Optional[str]:
    n = name.lower()
    if n.endswith(".gz"):
        n = n[:-3]
    if n.endswith(PARQUET_SUFFIXES):
        return "parquet"
    if n.endswith(TEXT_SUFFIXES):
        return "text"
    return None


def _need(module: str, extra: str, what: str):
    try:
        return __import__(module)
    except ImportError:
        raise DataError(f"reading {what} needs the optional package {module!r}, which is not "
                        f"installed: pip install 'govjax[{extra}]' (or pip install {module})") \
            from None


def _file_member(p: Path) -> Member:
    k = _kind(p.name) or "text"
    return Member(str(p), lambda p=p: open(p, "rb"), k)


def _expand(item, stack: contextlib.ExitStack, notes: dict) -> list:
    p = Path(item)
    s = str(item)
    if not p.exists() and any(ch in s for ch in "*?["):
        hits = sorted(glob.glob(s))
        if not hits:
            raise FileNotFoundError(f"no file matches the pattern {s!r}")
        notes.setdefault("patterns", []).append(dict(pattern=s, files=len(hits)))
        return [m for h in hits for m in _expand(h, stack, notes)]
    if not p.exists():
        raise FileNotFoundError(f"no such frequency file or folder: {p}")
    if p.is_dir():
        files = sorted(q for q in p.iterdir() if q.is_file() and (
            _kind(q.name) or q.suffix.lower() in (".zip", ".7z")))
        if not files:
            raise DataError(f"the folder {p} holds no data files (.csv, .csv.gz, .txt, .parquet, "
                            ".zip, .7z): give the folder of the daily files or one file")
        return [m for q in files for m in _expand(q, stack, notes)]
    suf = p.suffix.lower()
    if suf == ".zip":
        try:
            zf = stack.enter_context(zipfile.ZipFile(p))
        except zipfile.BadZipFile as e:
            raise DataError(f"{p} is not a readable zip archive ({e}): download it again") \
                from None
        names = sorted(n for n in zf.namelist() if not n.endswith("/") and _kind(n))
        if not names:
            raise DataError(f"the zip archive {p} holds no data files (.csv, .csv.gz, .txt, "
                            f".parquet); it holds: {', '.join(zf.namelist()[:10]) or 'nothing'}")
        notes.setdefault("archives", []).append(dict(archive=str(p), members=len(names)))
        return [Member(f"{p.name}:{n}", lambda n=n, zf=zf: zf.open(n), _kind(n)) for n in names]
    if suf == ".7z":
        py7zr = _need("py7zr", "7z", f"the 7z archive {p}")
        tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="govjax7z-"))
        try:
            with py7zr.SevenZipFile(p, "r") as z:
                z.extractall(path=tmp)
        except (py7zr.exceptions.Bad7zFile, OSError, ValueError) as e:
            raise DataError(f"{p} is not a readable 7z archive ({e}): download it again") \
                from None
        files = sorted(q for q in Path(tmp).rglob("*") if q.is_file() and _kind(q.name))
        if not files:
            raise DataError(f"the 7z archive {p} holds no data files (.csv, .csv.gz, .txt, "
                            ".parquet)")
        notes.setdefault("archives", []).append(dict(archive=str(p), members=len(files)))
        return [Member(f"{p.name}:{q.relative_to(tmp)}", lambda q=q: open(q, "rb"),
                       _kind(q.name)) for q in files]
    return [_file_member(p)]


def resolve_source(source, stack: contextlib.ExitStack) -> tuple[list, dict]:
    """The data files of ``source`` (file, folder, archive, glob pattern or list), in the
    order given (folders and archives: by name), and notes for the report."""
    if source is None:
        raise DataError("no source given: pass a file, a folder, a .zip/.7z archive or a list "
                        "of files")
    items = list(source) if isinstance(source, (list, tuple)) else [source]
    if not items:
        raise DataError("the list of files is empty: give at least one file")
    notes: dict = {}
    members = [m for it in items for m in _expand(it, stack, notes)]
    return members, notes


# ============================================================================ text parsing
def _open_binary(m: Member):
    fh = m.open()
    head = fh.read(2)
    fh.close()
    fh = m.open()
    if head == b"\x1f\x8b":
        g = gzip.GzipFile(fileobj=fh)
        g.myfileobj = fh              # closed with the GzipFile
        return g
    return fh


def _blocks(fh, first: bytes):
    """Blocks of whole lines (each ends with a newline), starting with ``first``."""
    carry = first
    while True:
        chunk = fh.read(BLOCK_BYTES)
        if not chunk:
            if carry:
                yield carry if carry.endswith(b"\n") else carry + b"\n"
            return
        buf = carry + chunk
        cut = buf.rfind(b"\n")
        if cut < 0:
            carry = buf
            continue
        yield buf[:cut + 1]
        carry = buf[cut + 1:]


@dataclass
class _Layout:
    sep: str
    names: list
    ti: int
    vi: int
    tname: str
    vname: str
    decimal: str
    first_data_line: int
    how: dict
    header: str


def _header_and_layout(m: Member, fh, column, time_column, names_only: bool = False):
    """Read the header (and a sample) of a text member: separator, columns, chosen columns.
    Returns the layout and the bytes after the header (to be parsed)."""
    head = fh.read(1 << 16)
    if not head.strip():
        raise DataError(f"{m.name} is empty: give a CSV with a time column and a frequency "
                        "column")
    # leading blank lines
    line_no, pos = 1, 0
    while True:
        nl = head.find(b"\n", pos)
        line = head[pos:] if nl < 0 else head[pos:nl]
        if line.strip() or nl < 0:
            break
        pos, line_no = nl + 1, line_no + 1
    while nl < 0:                       # a header line longer than the first read
        more = fh.read(1 << 16)
        if not more:
            break
        head += more
        nl = head.find(b"\n", pos)
    first_line = (head[pos:] if nl < 0 else head[pos:nl]).decode("utf-8", "replace")
    first_line = first_line.lstrip("\ufeff")
    counts = {s: first_line.count(s) for s in (",", ";", "\t")}
    sep = max(counts, key=counts.get)
    sep = sep if counts[sep] else ","
    cells = [c.strip().strip('"').strip("'") for c in first_line.strip().split(sep)]
    headerless = _d._looks_like_data(cells)
    body_start = pos if headerless else (len(head) if nl < 0 else nl + 1)
    sample = head[body_start:]
    cut = sample.rfind(b"\n")
    sample = sample[:cut + 1] if cut >= 0 else sample
    names = [f"column_{i}" for i in range(len(cells))] if headerless else cells
    if len(set(names)) != len(names):
        dup = [n for n in names if names.count(n) > 1][0]
        raise DataError(f"{m.name}: the header names the column {dup!r} twice: rename one")
    try:
        tab = pd.read_csv(io.BytesIO(sample), sep=sep, header=None, names=names, nrows=200,
                          skipinitialspace=True, index_col=False) if sample.strip() else \
            pd.DataFrame({n: pd.Series(dtype=object) for n in names})
    except (pd.errors.ParserError, ValueError) as e:
        raise _parser_error(e, m.name, line_no + (0 if headerless else 1), len(names), sep) \
            from None
    tab = tab.dropna(how="all")
    if names_only:
        return names, b""
    if len(tab) == 0:
        raise DataError(f"{m.name} has a header but no data rows: give at least two rows of "
                        "time and frequency")
    tcol, fcol, how = _d._pick_columns(tab, column, time_column, m.name)
    decimal = "."
    if sep != "," and tab[fcol].dtype == object:
        s = tab[fcol].dropna().astype(str)
        if len(s) and s.str.contains(",").any() and not s.str.contains(r"\.").any():
            decimal = ","
    lay = _Layout(sep, names, names.index(tcol), names.index(fcol), tcol, fcol, decimal,
                  line_no + (0 if headerless else 1), how,
                  "none (the first line is data)" if headerless else first_line.strip())
    return lay, head[body_start:]


def _days_from_civil(y, m, d):
    y = y - (m <= 2)
    era = np.floor_divide(y, 400)
    yoe = y - era * 400
    mp = (m + 9) % 12
    doy = (153 * mp + 2) // 5 + d - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468


_DIM = np.array([0, 31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


def _fast_layout(first_row: bytes, lay: _Layout) -> Optional[tuple]:
    """(time field length, fraction digits, separator byte) when the time is the first column
    and an ISO timestamp without offset: such blocks are parsed with numpy."""
    if lay.ti != 0:
        return None
    sep = lay.sep.encode()
    k = first_row.find(sep)
    if k < 0:
        return None
    t = first_row[:k]
    if not _ISO_FAST.match(t):
        return None
    frac = 0 if len(t) == 19 else len(t) - 20
    return k, frac, sep[0], t[10]


def _fast_times(arr: np.ndarray, starts: np.ndarray, ends: np.ndarray, fl) -> Optional[np.ndarray]:
    """Naive times [ns] of fixed-layout ISO lines, or None when any line does not fit."""
    L, frac, sepb, tsep = fl
    if np.any(ends - starts < L + 1):
        return None
    lit = {4: 45, 7: 45, 10: tsep, 13: 58, 16: 58, L: sepb}
    if frac:
        lit[19] = 46
    for off, val in lit.items():
        if np.any(arr[starts + off] != val):
            return None

    def num(a, b):
        v = np.zeros(starts.size, np.int64)
        for off in range(a, b):
            dg = arr[starts + off].astype(np.int64) - 48
            if dg.min() < 0 or dg.max() > 9:
                raise ValueError
            v = v * 10 + dg
        return v

    try:
        y, mo, d = num(0, 4), num(5, 7), num(8, 10)
        hh, mi, ss = num(11, 13), num(14, 16), num(17, 19)
        fr = num(20, 20 + frac) if frac else np.zeros(starts.size, np.int64)
    except ValueError:
        return None
    leap = ((y % 4 == 0) & (y % 100 != 0)) | (y % 400 == 0)
    dim = _DIM[np.clip(mo, 0, 12)] - ((mo == 2) & ~leap)
    if (np.any((mo < 1) | (mo > 12)) or np.any((d < 1) | (d > dim)) or np.any(hh > 23)
            or np.any(mi > 59) or np.any(ss > 59)):
        return None
    sec = (_days_from_civil(y, mo, d) * 86400 + hh * 3600 + mi * 60 + ss)
    return sec * 1_000_000_000 + fr * 10 ** (9 - frac)


@dataclass
class _Part:
    ns: np.ndarray
    vals: np.ndarray
    lines: np.ndarray
    kind: str          # naive | utc | numeric | time-of-day
    blank: int = 0
    decimal_comma: bool = False


def _block_times(s: pd.Series, name, lines, where: str) -> tuple[np.ndarray, str]:
    empty = s.isna().to_numpy()
    if empty.any():
        i = int(np.flatnonzero(empty)[0])
        raise DataError(f"{where}: the time column {str(name)!r} is empty at line {lines[i]}: "
                        "every row needs a time; delete those rows or fill their times")
    if pd.api.types.is_datetime64_any_dtype(s):
        if getattr(s.dt, "tz", None) is None:
            return s.to_numpy("datetime64[ns]").view(np.int64), "naive"
        return s.dt.tz_convert("UTC").dt.tz_convert(None).to_numpy("datetime64[ns]").view(
            np.int64), "utc"
    if pd.api.types.is_numeric_dtype(s):
        return np.rint(s.to_numpy(np.float64) * 1e9).astype(np.int64), "numeric"
    st = s.astype(str).str.strip()
    num = pd.to_numeric(st, errors="coerce")
    if num.notna().all():
        return np.rint(num.to_numpy(np.float64) * 1e9).astype(np.int64), "numeric"
    if _TIME_OF_DAY.match(st.iloc[0]):
        td = pd.to_timedelta(st.where(st.str.count(":") >= 2, st + ":00"), errors="coerce")
        if td.isna().any():
            i = int(np.flatnonzero(td.isna().to_numpy())[0])
            raise DataError(f"{where}: the time column {str(name)!r} holds times of day, but "
                            f"line {lines[i]} ({st.iloc[i]!r}) is not one: fix that line")
        return td.to_numpy("timedelta64[ns]").view(np.int64), "time-of-day"
    ts = parse_timestamps(st)
    if ts.isna().any():
        i = int(np.flatnonzero(ts.isna().to_numpy())[0])
        raise DataError(f"{where}: the time column {str(name)!r} has a value that is not a "
                        f"timestamp at line {lines[i]} ({st.iloc[i]!r}): fix it (e.g. "
                        "'2015-01-01 00:00:00.1'), or pass time_column= for another column")
    if not pd.api.types.is_datetime64_any_dtype(ts):
        raise DataError(f"{where}: the time column {str(name)!r} mixes time zones or formats "
                        f"(first value {st.iloc[0]!r}): give every time in one form")
    if getattr(ts.dt, "tz", None) is None:
        return ts.to_numpy("datetime64[ns]").view(np.int64), "naive"
    return ts.dt.tz_convert("UTC").dt.tz_convert(None).to_numpy("datetime64[ns]").view(
        np.int64), "utc"


def _parser_error(e, name, line0: int, ncols: int, sep: str) -> DataError:
    """pandas' tokenizer error, with the line number of the file (pandas counts from the
    block's first line)."""
    msg = " ".join(str(e).split())
    mm = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", msg)
    if mm:
        line = line0 + int(mm.group(2)) - 1
        return DataError(f"{name}, line {line}: {mm.group(3)} fields where the header has "
                         f"{mm.group(1)}: every line needs the same {ncols} columns separated by "
                         f"{sep!r}; fix or delete that line")
    return DataError(f"{name} is not a readable CSV ({msg}): every line needs the same {ncols} "
                     f"columns separated by {sep!r}; fix or delete the line it names")


def _slow_block(block: bytes, lay: _Layout, line0: int, where: str) -> _Part:
    usecols = sorted({lay.ti, lay.vi})
    try:
        tab = pd.read_csv(io.BytesIO(block), sep=lay.sep, header=None, names=lay.names,
                          usecols=[lay.names[i] for i in usecols], dtype={lay.tname: str},
                          skip_blank_lines=False, skipinitialspace=True, index_col=False,
                          decimal=lay.decimal)
    except pd.errors.ParserError as e:
        raise _parser_error(e, where, line0, len(lay.names), lay.sep) from None
    n_lines = block.count(b"\n")
    lines = np.arange(line0, line0 + len(tab), dtype=np.int64)
    if len(tab) != n_lines:            # quoted newlines or the like: lines are approximate
        lines = np.arange(line0, line0 + len(tab), dtype=np.int64)
    blank = tab.isna().all(axis=1).to_numpy()
    nb = int(blank.sum())
    if nb:
        tab, lines = tab.loc[~blank], lines[~blank]
    if len(tab) == 0:
        return _Part(np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int32), "", nb)
    ns, kind = _block_times(tab[lay.tname], lay.tname, lines, where)
    vals, fnotes = _d._frequency_values(tab[lay.vname], lay.vname, lines)
    return _Part(ns, vals, lines.astype(np.int32), kind, nb, bool(fnotes.get("decimal_comma")))


def _fast_block(block: bytes, lay: _Layout, fl, line0: int) -> Optional[_Part]:
    arr = np.frombuffer(block, np.uint8)
    ends = np.flatnonzero(arr == 10)
    starts = np.empty_like(ends)
    starts[0] = 0
    starts[1:] = ends[:-1] + 1
    ns = _fast_times(arr, starts, ends, fl)
    if ns is None:
        return None
    try:
        v = pd.read_csv(io.BytesIO(block), sep=lay.sep, header=None, usecols=[lay.vi],
                        dtype=np.float64, skip_blank_lines=False, skipinitialspace=True,
                        index_col=False, decimal=lay.decimal).iloc[:, 0].to_numpy()
    except (ValueError, pd.errors.ParserError, IndexError):
        return None
    if v.size != ns.size:
        return None
    return _Part(ns, v, np.arange(line0, line0 + ns.size, dtype=np.int32), "naive")


class _Sink:
    """The parsed rows of all members, in arrays grown in place (``ndarray.resize``:
    realloc, so a large array grows without a second copy) and trimmed at the end."""

    def __init__(self, n_members: int, cap: int = 1 << 20):
        self.n = 0
        self.ns = np.empty(cap, np.int64)
        self.vals = np.empty(cap, np.float64)
        self.lines = np.empty(cap, np.int32)
        self.mem = np.empty(cap, np.int16 if n_members < 32000 else np.int32)

    def add(self, p: "_Part", mi: int, info: dict) -> None:
        k = p.ns.size
        info["blank"] += p.blank
        info["decimal_comma"] |= p.decimal_comma
        if not k:
            return
        info["kinds"].add(p.kind)
        if self.n + k > self.ns.size:
            cap = max(self.n + k, int(self.ns.size * 1.5))
            for a in (self.ns, self.vals, self.lines, self.mem):
                a.resize(cap, refcheck=False)
        sl = slice(self.n, self.n + k)
        self.ns[sl], self.vals[sl], self.lines[sl], self.mem[sl] = p.ns, p.vals, p.lines, mi
        self.n += k

    def arrays(self):
        for a in (self.ns, self.vals, self.lines, self.mem):
            a.resize(self.n, refcheck=False)
        out = self.ns, self.vals, self.lines, self.mem
        self.ns = self.vals = self.lines = self.mem = None
        return out


def _read_text(m: Member, column, time_column, add) -> tuple[_Layout, dict]:
    fh = _open_binary(m)
    try:
        lay, rest = _header_and_layout(m, fh, column, time_column)
        line0, notes = lay.first_data_line, dict(fast_blocks=0, slow_blocks=0)
        fl = None
        for block in _blocks(fh, rest):
            if not block.strip():
                line0 += block.count(b"\n")
                continue
            if fl is None:
                fl = _fast_layout(block[:block.find(b"\n")].rstrip(b"\r"), lay) or False
            part = _fast_block(block, lay, fl, line0) if fl else None
            if part is None:
                part = _slow_block(block, lay, line0, m.name)
                notes["slow_blocks"] += 1
            else:
                notes["fast_blocks"] += 1
            add(part)
            line0 += block.count(b"\n")
    except (OSError, EOFError, zipfile.BadZipFile, gzip.BadGzipFile) as e:
        raise DataError(f"{m.name} could not be read to its end ({type(e).__name__}: {e}): the "
                        "file is truncated or corrupt; download it again") from None
    finally:
        fh.close()
    return lay, notes


def _read_parquet(m: Member, column, time_column, add) -> tuple[_Layout, dict]:
    _need("pyarrow", "parquet", f"the Parquet file {m.name}")
    import pyarrow.parquet as pq

    fh = m.open()
    try:
        pf = pq.ParquetFile(fh)
    except Exception as e:  # pyarrow raises its own error types
        fh.close()
        raise DataError(f"{m.name} is not a readable Parquet file ({e})") from None
    try:
        return _parquet_rows(m, pf, column, time_column, add)
    finally:
        fh.close()


def _parquet_rows(m, pf, column, time_column, add):
    names = list(pf.schema_arrow.names)
    first = next(pf.iter_batches(batch_size=200), None)
    if first is None or first.num_rows == 0:
        raise DataError(f"{m.name} has no rows: give at least two rows of time and frequency")
    tab = first.to_pandas()
    tcol, fcol, how = _d._pick_columns(tab, column, time_column, m.name)
    lay = _Layout("", names, names.index(tcol), names.index(fcol), tcol, fcol, ".", 1, how,
                  ",".join(names))
    row0 = 1
    for batch in pf.iter_batches(batch_size=1 << 21, columns=[tcol, fcol]):
        b = batch.to_pandas()
        lines = np.arange(row0, row0 + len(b), dtype=np.int64)
        ns, kind = _block_times(b[tcol], tcol, lines, m.name)
        vals, _ = _d._frequency_values(b[fcol], fcol, lines)
        add(_Part(ns, vals, lines.astype(np.int32), kind))
        row0 += len(b)
    return lay, dict(rows="Parquet rows (line = row number from 1)")


# ============================================================================ time zones
TZ_BUCKET_NS = 900 * 10 ** 9
"""Local times are converted in 15-minute buckets: every zone's offset changes on a quarter
hour, so the offset is one number per bucket (memory: no array of the record's length)."""


def _bucket_offsets(b: int, tz: str, cache: dict):
    """(summer offset, standard offset) [ns] of the local 15-minute bucket ``b``; equal
    outside the repeated hour; None when the bucket does not exist (skipped hour)."""
    if b in cache:
        return cache[b]
    t = pd.Timestamp(int(b) * TZ_BUCKET_NS, unit="ns")
    try:
        a = t.tz_localize(tz, ambiguous=True, nonexistent="raise")
        c = t.tz_localize(tz, ambiguous=False, nonexistent="raise")
        res = (int(a.utcoffset().total_seconds() * 1e9), int(c.utcoffset().total_seconds() * 1e9))
    except Exception as e:  # pandas/pytz NonExistentTimeError
        if "NonExistent" in type(e).__name__ or "does not exist" in str(e) or \
                "nonexistent" in str(e).lower():
            res = None
        else:
            raise
    cache[b] = res
    return res


def _localize(ns: np.ndarray, tz: str, where: Callable[[int], str]) -> tuple[np.ndarray, dict]:
    """Naive local times [ns] to UTC [ns], in place. The repeated hour at the end of summer
    time: the rows before the time jumps back are summer time, those after standard time; a
    repeated hour present once continues the times before it (or, at the start, after it)."""
    try:
        pd.Timestamp("2000-01-01").tz_localize(tz)
    except Exception as e:
        raise DataError(f"tz={tz!r} is not a known time zone ({e}): use e.g. 'UTC' or "
                        "'Europe/Helsinki'") from None
    notes: dict = dict(time_zone=f"{tz} local time (no offset in the file), converted to UTC")
    cache: dict = {}
    runs = []                      # (start, end, summer offset, standard offset)
    step = 1 << 22
    for c0 in range(0, ns.size, step):
        bk = ns[c0:c0 + step] // TZ_BUCKET_NS
        starts = np.flatnonzero(np.diff(bk) != 0) + 1
        starts = np.concatenate([[0], starts])
        ends = np.concatenate([starts[1:], [bk.size]])
        for s0, e0 in zip(starts, ends):
            off = _bucket_offsets(int(bk[s0]), tz, cache)
            if off is None:
                i = c0 + int(s0)
                raise DataError(f"{where(i)}: {pd.Timestamp(int(ns[i]))} does not exist in {tz} "
                                "local time (the hour skipped when summer time begins): the "
                                "times are not that local time; pass tz='UTC' (--tz UTC) or "
                                "the zone they are in")
            if runs and runs[-1][1] == c0 + s0 and runs[-1][2:] == off:
                runs[-1] = (runs[-1][0], c0 + int(e0)) + off
            else:
                runs.append((c0 + int(s0), c0 + int(e0)) + off)
    # ambiguous groups: consecutive runs whose two offsets differ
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
    rules = []
    for g0, g1 in groups:
        back = np.flatnonzero(np.diff(ns[g0:g1]) < 0)
        if back.size > 1:
            raise DataError(f"{where(int(g0 + back[1] + 1))}: the repeated hour of the end of "
                            "summer time jumps back more than once: sort the file's rows or "
                            "remove the rows repeated a third time")
        if back.size == 1:
            j = g0 + int(back[0]) + 1
            dst_rows.append((g0, j, True))
            dst_rows.append((j, g1, False))
            rules.append(dict(start=str(pd.Timestamp(int(ns[g0]))), rows=int(g1 - g0),
                              summer_time_rows=int(j - g0),
                              rule="first pass summer time, second pass standard time"))
        else:
            dst_rows.append((g0, g1, None))
    # offsets outside the repeated hours
    for s0, e0, a, b in runs:
        if a == b:
            ns[s0:e0] -= a
    for g0, g1, dst in dst_rows:
        if dst is not None:
            for s0, e0, a, b in runs:
                lo, hi = max(s0, g0), min(e0, g1)
                if lo < hi:
                    ns[lo:hi] -= a if dst else b
            continue
        # present once: continue the neighbouring (already converted) times
        offs = [(s0, e0, a, b) for s0, e0, a, b in runs if s0 < g1 and e0 > g0]
        a0, b0 = offs[0][2], offs[0][3]
        if g0 > 0:
            prev = int(ns[g0 - 1])
            dst = abs(int(ns[g0]) - a0 - prev) <= abs(int(ns[g0]) - b0 - prev)
            basis = "continues the times before it"
        elif g1 < ns.size:
            nxt = int(ns[g1])
            dst = abs(nxt - (int(ns[g1 - 1]) - offs[-1][2])) < abs(nxt - (int(ns[g1 - 1])
                                                                         - offs[-1][3]))
            basis = "continues into the times after it"
        else:
            raise DataError(f"{where(g0)}: every time lies in the hour that is repeated when "
                            f"summer time ends in {tz}, and there is no time before or after it "
                            "to tell the summer pass from the standard one: give a longer file, "
                            "or its fixed offset as tz (e.g. 'Etc/GMT-3' for summer time, "
                            "'Etc/GMT-2' for standard time in Finland)")
        rules.append(dict(start=str(pd.Timestamp(int(ns[g0]))), rows=int(g1 - g0),
                          summer_time_rows=int(g1 - g0) if dst else 0,
                          rule=f"the repeated hour is present once: read as "
                               f"{'summer' if dst else 'standard'} time ({basis})"))
        for s0, e0, a, b in offs:
            lo, hi = max(s0, g0), min(e0, g1)
            ns[lo:hi] -= a if dst else b
    if rules:
        notes["repeated_hours"] = rules
    return ns, notes


# ============================================================================ reading
@dataclass(frozen=True)
class Quantity:
    """What a reader reads: its name, unit label, unit detection and conversion."""

    name: str
    label: str
    detect: Callable
    convert: Callable
    unit_hint: str


FREQUENCY = Quantity("frequency", "Hz", _d.detect_unit, _d._to_hz,
                     "unit='hz', 'hz-deviation' or 'mhz-deviation' (--unit)")


def _concat(parts: list, attr: str, dtype) -> np.ndarray:
    """One array from the parts' ``attr``, freeing each part's array as it is copied."""
    total = sum(getattr(p, attr).size for p in parts)
    out = np.empty(total, dtype)
    pos = 0
    for p in parts:
        a = getattr(p, attr)
        out[pos:pos + a.size] = a
        pos += a.size
        setattr(p, attr, None)
    return out


def _check_rule(value, allowed, what):
    if value not in allowed:
        raise DataError(f"{what}={value!r} is not known: use one of {allowed}")


def read_frequency(source, *, format: str = "auto", column: Optional[str] = None,
                   time_column: Optional[str] = None, unit: str = "auto",
                   tz: Optional[str] = None, max_gap_s: float = 300.0,
                   long_gaps: str = "split", duplicates: str = "refuse", order: str = "refuse",
                   spike_band_hz: Optional[Sequence[float]] = SPIKE_BAND_HZ,
                   resample="auto", start=None, end=None):
    """Read a frequency record (see the module docstring for sources, layouts and cleaning).

    Returns a :class:`govjax.data.FrequencyRecord` (no long gap), or a
    :class:`govjax.segments.SegmentedRecord` when gaps longer than ``max_gap_s`` split it
    (``long_gaps='split'``). ``start`` / ``end`` keep [start, end) (timestamps, naive = UTC,
    or seconds from the first time) before gaps are examined. ``resample``: ``'auto'`` (to
    1 s when sampled faster), ``None`` / ``'none'`` (as sampled), or a step in seconds.
    """
    seg_recs, rep, src = read_series(source, FREQUENCY, band=_band(spike_band_hz), format=format,
                                     column=column, time_column=time_column, unit=_unit(unit),
                                     tz=tz, max_gap_s=max_gap_s, long_gaps=long_gaps,
                                     duplicates=duplicates, order=order, resample=resample,
                                     start=start, end=end)
    mean, std = _mean_std([x for x, _, _ in seg_recs])
    rep["mean_offset_hz"] = float(F0 - mean)
    rep["std_hz"] = std
    rep = jsonable(rep)
    recs = [FrequencyRecord(x, iv, t, src, dict(rep, segment=i) if len(seg_recs) > 1 else rep)
            for i, (x, iv, t) in enumerate(seg_recs)]
    if len(recs) == 1:
        return recs[0]
    from ..sim.segments import SegmentedRecord

    rep["span_s"] = _span_rel(recs)
    return SegmentedRecord(tuple(recs), src, rep)


def read_series(source, quantity: Quantity, *, band=None, format: str = "auto",
                column: Optional[str] = None, time_column: Optional[str] = None,
                unit: str = "auto", tz: Optional[str] = None, max_gap_s: float = 300.0,
                long_gaps: str = "split", duplicates: str = "refuse", order: str = "refuse",
                resample=None, start=None, end=None):
    """The reader's pipeline for any measured quantity (e.g. a guide-vane opening): returns
    (segments as [(values, interval_s, start)], report, source text). ``unit`` is passed
    to ``quantity.detect`` / ``quantity.convert``; ``band`` (low, high) in the converted
    unit: values outside are spikes."""
    fmt = (format or "auto").lower()
    _check_rule(fmt, FORMATS, "format")
    _check_rule(long_gaps, LONG_GAP_RULES, "long_gaps")
    _check_rule(duplicates, DUPLICATE_RULES, "duplicates")
    _check_rule(order, ORDER_RULES, "order")
    if not (max_gap_s >= 0):
        raise DataError(f"max_gap_s={max_gap_s} must be >= 0 s")
    rep: dict[str, Any] = {}
    with contextlib.ExitStack() as stack:
        members, src_notes = resolve_source(source, stack)
        rep.update(src_notes)
        rep["files"] = [m.name for m in members[:MAX_LISTED]]
        rep["file_count"] = len(members)
        raw = _read_all(members, fmt, column, time_column)
    return _assemble(raw, members, rep, fmt=fmt, unit=unit, tz=tz, max_gap_s=float(max_gap_s),
                     long_gaps=long_gaps, duplicates=duplicates, order=order, band=band,
                     resample=resample, start=start, end=end, source=source, quantity=quantity)


def header_names(source) -> list:
    """Column names of the first data file of ``source`` (for choosing a column)."""
    with contextlib.ExitStack() as stack:
        members, _ = resolve_source(source, stack)
        m = members[0]
        if m.kind == "parquet":
            _need("pyarrow", "parquet", f"the Parquet file {m.name}")
            import pyarrow.parquet as pq

            with m.open() as fh:
                return list(pq.ParquetFile(fh).schema_arrow.names)
        fh = _open_binary(m)
        try:
            names, _ = _header_and_layout(m, fh, None, None, names_only=True)
        finally:
            fh.close()
        return list(names)


def _unit(unit) -> str:
    u = str(unit or "auto").strip().lower()
    if u == "auto":
        return u
    if u not in _d.UNIT_ALIASES:
        raise DataError(f"unit={unit!r} is not known: use 'auto', 'hz', 'hz-deviation' or "
                        "'mhz-deviation'")
    return _d.UNIT_ALIASES[u]


def _band(b):
    if b is None:
        return None
    lo, hi = float(b[0]), float(b[1])
    if not (lo < F0 < hi):
        raise DataError(f"spike_band_hz=({lo:g}, {hi:g}) must contain 50 Hz (low < 50 < high)")
    return lo, hi


def _read_member(m: Member, mi: int, sink: _Sink, fmt, column, time_column) -> dict:
    info = dict(blank=0, decimal_comma=False, kinds=set(), first_row=sink.n)
    add = lambda p: sink.add(p, mi, info)  # noqa: E731
    if m.kind == "parquet" or fmt == "parquet":
        if m.kind != "parquet":
            raise DataError(f"format='parquet' but {m.name} is not a .parquet file")
        lay, notes = _read_parquet(m, column, time_column, add)
    else:
        lay, notes = _read_text(m, column, time_column, add)
    kinds = info.pop("kinds")
    if len(kinds) > 1:
        raise DataError(f"{m.name}: the time column changes form inside the file "
                        f"({', '.join(sorted(kinds))}): give every time in one form")
    info["end_row"] = sink.n
    return dict(info, layout=lay, notes=notes, kind=kinds.pop() if kinds else "")


def _read_all(members, fmt, column, time_column):
    sink = _Sink(len(members))
    raw = [_read_member(m, i, sink, fmt, column, time_column) for i, m in enumerate(members)]
    return raw, sink


def _assemble(raw, members, rep, *, fmt, unit, tz, max_gap_s, long_gaps, duplicates, order,
              band, resample, start, end, source, quantity: Quantity = FREQUENCY):
    """The cleaning pipeline on parsed members: (segments as (values, interval_s, start),
    report, source text)."""
    q = quantity
    raw, sink = raw
    lay0 = raw[0]["layout"]
    for r, m in zip(raw, members):
        lay = r["layout"]
        if (lay.tname, lay.vname) != (lay0.tname, lay0.vname):
            raise DataError(f"{m.name} has the columns ({lay.tname!r}, {lay.vname!r}) where "
                            f"{members[0].name} has ({lay0.tname!r}, {lay0.vname!r}): give files "
                            "of one layout")
    kinds = {r["kind"] for r in raw if r["kind"]}
    if not kinds:
        raise DataError(f"{members[0].name} has no data rows: give at least two rows of time and "
                        "frequency")
    if len(kinds) > 1:
        raise DataError("the files' times are in different forms ("
                        + ", ".join(sorted(kinds)) + "): give them all in one form")
    kind = kinds.pop()
    rep["columns"] = dict(time=str(lay0.tname), frequency=str(lay0.vname), **lay0.how)
    rep["header"] = lay0.header
    if lay0.sep:
        rep["separator"] = lay0.sep
    blank = sum(r["blank"] for r in raw)
    if blank:
        rep["blank_lines_dropped"] = int(blank)
    if any(r["decimal_comma"] for r in raw) or lay0.decimal == ",":
        rep["decimal_comma"] = True
    ns, vals, lines, mem = sink.arrays()
    del sink
    if ns.size == 0:
        raise DataError(f"{members[0].name} has no data rows")
    rep["rows_read"] = int(ns.size)
    # --- member order: by first time (daily files of an archive, a list given out of order)
    spans = [(r["first_row"], r["end_row"]) for r in raw if r["end_row"] > r["first_row"]]
    if kind not in ("time-of-day", "numeric") and len(spans) > 1:
        by_time = sorted(spans, key=lambda ab: (ns[ab[0]], ab[0]))
        if by_time != spans:
            perm = np.concatenate([np.arange(a, b) for a, b in by_time])
            ns, vals, lines, mem = ns[perm], vals[perm], lines[perm], mem[perm]
            del perm
            rep["files_reordered"] = "the files were read in time order (by their first time)"
    del raw
    multi = len(members) > 1

    def where(i: int) -> str:
        i = int(i)
        return (f"line {lines[i]} of {members[mem[i]].name}" if multi
                else f"{members[0].name}, line {lines[i]}")

    # --- the time axis: UTC ns, or relative
    fingrid = fmt == "fingrid" or (q is FREQUENCY and fmt == "auto" and kind == "naive" and lay0.header.replace(
        " ", "") == "Time,Value" and _median_step_ns(ns) == 100_000_000)
    layout = "fingrid" if fingrid else (fmt if fmt != "auto" else (
        "statnett" if (str(lay0.tname), str(lay0.vname)) == ("time_utc", "frequency_hz")
        else ("parquet" if members[0].kind == "parquet" else "csv")))
    rep["format"] = dict(layout=layout, how="given" if fmt != "auto" else "detected",
                         assumed=_LAYOUT_TEXT[layout])
    relative = False
    if kind == "naive":
        zone = tz or (FINGRID_TZ if fingrid else "UTC")
        if zone.upper() == "UTC":
            rep["time_zone"] = ("none given: read as UTC" if tz is None
                                else "given: UTC")
        else:
            ns, tzn = _localize(ns, zone, where)
            rep.update(tzn)
    elif kind == "utc":
        rep["time_zone"] = "given in the file (an offset), converted to UTC"
        if fingrid and tz is None:
            rep["time_zone"] += "; Fingrid layout, but the times carry their own offset"
    elif kind == "numeric":
        lo, hi = ns.min(), ns.max()
        if lo >= 10 ** 18 and hi < 10 ** 19:
            rep["time_format"] = "numeric, read as Unix epoch seconds (values >= 1e9), UTC"
        else:
            rep["time_format"] = "numeric, read as seconds from the start"
            relative = True
    elif kind == "time-of-day":
        rep["time_format"] = ("times of day without a date: read as one day (seconds from "
                              "midnight); the record has no date")
        rep["no_date"] = True
        relative = True

    # --- order
    back = _diff_where(ns, np.less)
    if back.size:
        i = int(back[0]) + 1
        if order == "refuse":
            hint = (" (times of day wrap past midnight: a file without dates must cover one "
                    "day; give dates)" if kind == "time-of-day" else "")
            raise DataError(f"{where(i)}: the time jumps back by "
                            f"{(ns[i - 1] - ns[i]) / 1e9:g} s (to before {where(i - 1)}){hint}: "
                            "sort the rows by time (order='sort', --order sort) or fix the "
                            "times")
        perm = np.argsort(ns, kind="stable")
        ns, vals, lines, mem = ns[perm], vals[perm], lines[perm], mem[perm]
        del perm
        rep["backwards"] = dict(count=int(back.size), first=where(i),
                                rule="rows sorted by time (order='sort')")
    else:
        rep["backwards"] = dict(count=0)
    # --- duplicated timestamps
    dup = _diff_where(ns, np.equal) + 1
    drep = dict(identical_dropped=0, differing=0, rule=duplicates)
    if dup.size:
        a, b = vals[dup - 1], vals[dup]
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        diff_at = dup[~same]
        if diff_at.size and duplicates == "refuse":
            j = int(diff_at[0])
            raise DataError(f"{where(j)}: the time {_fmt_ns(ns[j], relative)} is duplicated with "
                            f"a different value ({vals[j - 1]:g} at {where(j - 1)}, {vals[j]:g} "
                            f"here; {diff_at.size} such rows): keep one of them, or pass "
                            "duplicates='first', 'last' or 'mean' (--duplicates)")
        keep = np.ones(ns.size, bool)
        if duplicates in ("first", "refuse"):
            keep[dup] = False
        elif duplicates == "last":
            keep[dup - 1] = False
        else:  # mean of each run of equal times
            grp_start = np.ones(ns.size, bool)
            grp_start[dup] = False
            gid = np.cumsum(grp_start) - 1
            fin = np.isfinite(vals)
            sums = np.bincount(gid, np.where(fin, vals, 0.0))
            cnts = np.bincount(gid, fin.astype(np.float64))
            with np.errstate(invalid="ignore", divide="ignore"):
                means = np.where(cnts > 0, sums / np.maximum(cnts, 1), np.nan)
            keep = grp_start
            vals = vals.copy()
            vals[keep] = means
        drep.update(identical_dropped=int(same.sum()), differing=int(diff_at.size))
        if diff_at.size:
            drep["first_differing"] = where(int(diff_at[0]))
        ns, vals, lines, mem = ns[keep], vals[keep], lines[keep], mem[keep]
        del keep
    rep["duplicates"] = drep
    rep["duplicates_dropped"] = int(dup.size)

    # --- period
    if start is not None or end is not None:
        lo = -np.inf if start is None else _bound(start, ns[0], relative, "start")
        hi = np.inf if end is None else _bound(end, ns[0], relative, "end")
        sel = (ns >= lo) & (ns < hi)
        if not sel.any():
            raise DataError(f"start={start!r}, end={end!r} leave no rows (the data run from "
                            f"{_fmt_ns(ns[0], relative)} to {_fmt_ns(ns[-1], relative)}): "
                            "choose a period inside them")
        ns, vals, lines, mem = ns[sel], vals[sel], lines[sel], mem[sel]
        rep["period"] = dict(start=None if start is None else str(start),
                             end=None if end is None else str(end))
    # --- edges without value
    fin = np.isfinite(vals)
    if not fin.any():
        raise DataError(f"the frequency column {str(lay0.vname)!r} has no values"
                        + (" in the chosen period" if "period" in rep else "")
                        + ": check column= (--column)")
    i0, i1 = int(np.argmax(fin)), int(fin.size - np.argmax(fin[::-1]))
    if i0 or i1 < fin.size:
        rep["edge_rows_without_value_dropped"] = int(i0 + fin.size - i1)
        ns, vals, lines, mem = ns[i0:i1], vals[i0:i1], lines[i0:i1], mem[i0:i1]
    if ns.size < 2:
        raise DataError(f"{members[0].name} has a single sample: give at least two to know the "
                        "sampling interval")
    # --- the grid
    t_first = int(ns[0])
    k, interval_ns, gnotes = _grid(ns, where)      # in place: ns becomes k
    interval_s = interval_ns / 1e9
    rep.update(gnotes)
    del ns
    rep["sampling_s"] = interval_s

    # --- units (detected on at most ~1 million evenly spaced values: memory)
    fin = np.isfinite(vals)
    sub = vals[::max(1, vals.size // 1_000_000)]
    sub = sub[np.isfinite(sub)]
    if unit == "auto":
        u_det, why = q.detect(sub)
        if u_det is None:
            raise DataError(f"column {str(lay0.vname)!r}: cannot tell the unit ({why}): pass "
                            f"{q.unit_hint}")
        rep["unit"] = dict(unit=u_det, how="detected", why=why)
        unit = u_det
    else:
        rep["unit"] = dict(unit=unit, how="given")
        u_det, why = q.detect(sub)
        if u_det is not None and u_det != unit:
            w = (f"unit given as {unit!r}, but the values look like {u_det!r} ({why}): check "
                 "--unit")
            rep["unit"]["warning"] = w
            rep.setdefault("warnings", []).append(w)
    del sub
    hz = q.convert(vals, unit)
    del vals
    # --- spikes
    lab = q.label
    spikes = {"count": 0, f"band_{lab.lower()}": None if band is None else list(band)}
    if band is not None:
        out = fin & ((hz < band[0]) | (hz > band[1]))
        n_out = int(out.sum())
        if n_out:
            frac = n_out / max(int(fin.sum()), 1)
            j = int(np.flatnonzero(out)[0])
            if (frac > MAX_SPIKE_FRACTION and n_out > 3) or frac > 0.5:
                med = float(np.median(hz[fin]))
                raise DataError(
                    f"{n_out} values ({frac:.1%}) are outside the plausible band "
                    f"{band[0]:g}..{band[1]:g} {lab} (first at {where(j)}: {hz[j]:.6g} {lab} as "
                    f"unit={unit!r}; median {med:.6g} {lab}): the unit is wrong (pass unit=, "
                    "--unit) or the file is broken; widen the band (--spike-band) if "
                    "such values are real")
            idx = np.flatnonzero(out)
            spikes.update({"count": n_out, "listed": [
                {"time": _fmt_ns(t_first + k[i] * interval_ns, relative), "where": where(i),
                 f"value_{lab.lower()}": float(hz[i])} for i in idx[:MAX_LISTED]],
                "rule": "taken out and treated as missing (interpolated or a gap)"})
            hz[out] = np.nan
        del out
    rep["spikes"] = spikes
    del fin

    # --- on the grid; gaps
    n = int(k[-1]) + 1
    grid = np.full(n, np.nan)
    grid[k] = hz
    del hz, k, lines, mem                 # not needed past here (memory)
    missing = np.isnan(grid)
    g0, gl = _runs(missing)
    gap_s = gl * interval_s
    long_ = gap_s > max_gap_s + 1e-9
    t_at = lambda i: _fmt_ns(t_first + int(i) * interval_ns, relative)  # noqa: E731
    if long_.any() and long_gaps == "refuse":
        j = int(np.flatnonzero(long_)[0])
        more = int(long_.sum()) - 1
        raise DataError(
            f"a gap of {gap_s[j]:g} s at {t_at(g0[j])} is longer than max_gap_s={max_gap_s:g} s"
            + (f" ({more} more such gaps, the longest {gap_s.max():g} s)" if more else "")
            + f": pass max_gap_s={math.ceil(gap_s.max()):g} (or more) to interpolate it, "
              "long_gaps='split' to simulate the parts separately, or start=/end= for a period "
              "without it")
    listed = [dict(start=t_at(s), length_s=float(L),
                   action=("split" if (lg and long_gaps == "split") else "interpolated"))
              for s, L, lg in zip(g0[:MAX_LISTED], gap_s[:MAX_LISTED], long_[:MAX_LISTED])]
    warnings = []
    if long_.any() and long_gaps == "interpolate":
        for j in np.flatnonzero(long_)[:MAX_LISTED]:
            warnings.append(f"gap of {gap_s[j]:g} s at {t_at(g0[j])} is longer than max_gap_s="
                            f"{max_gap_s:g} s and was linearly interpolated "
                            "(long_gaps='interpolate'): the governor sees a ramp there")
    # interpolate what is to be interpolated
    split = long_ & (long_gaps == "split")
    del missing
    for s, L in zip(g0[~split], gl[~split]):      # linear between the neighbours
        s, L = int(s), int(L)
        left = grid[s - 1] if s > 0 else grid[s + L]
        right = grid[s + L] if s + L < n else left
        grid[s:s + L] = left + (right - left) * (np.arange(1, L + 1) / (L + 1))
    rep["gaps"] = dict(count=int(gl.size), missing_samples=int(gl.sum()),
                       longest_s=float(gap_s.max()) if gap_s.size else 0.0,
                       max_gap_s=max_gap_s, interpolated="linear", long_gaps=long_gaps,
                       split=int(split.sum()), listed=listed,
                       listed_all=bool(gl.size <= MAX_LISTED))
    if warnings:
        rep["warnings"] = rep.get("warnings", []) + warnings
    # segments
    bounds, cur = [], 0
    for s, L in zip(g0[split], gl[split]):
        bounds.append((cur, int(s)))
        cur = int(s + L)
    bounds.append((cur, n))
    bounds = [(a, b) for a, b in bounds if b > a]
    step = _resample_step(resample, interval_s)
    rep["interval_s"] = interval_s if step is None else step
    rep["effective_resolution_s"] = _pooled_eff([grid[a:b] for a, b in bounds], interval_s)
    rep["effective_resolution_note"] = _d._resolution_note(rep["effective_resolution_s"],
                                                            interval_s)
    # --- resampling
    if step is not None and step != interval_s:
        rep["resampled"] = dict(from_s=interval_s, to_s=step, method=(
            "anti-aliased: scipy.signal.resample_poly (Kaiser-windowed FIR low-pass at the new "
            "Nyquist frequency, zero phase, line padding at the ends), each segment started on "
            "a whole multiple of the new step"))
    else:
        step = None
    seg_recs = []
    whole = grid
    src = _source_text(source, members, layout)
    for a, b in bounds:
        x = whole[a:b]
        t0 = None if relative else pd.Timestamp(int(t_first + a * interval_ns), unit="ns",
                                                tz="UTC")
        iv = interval_s
        if step is not None:
            x, t0, iv = _resample(x, interval_s, step, t0, t_first + a * interval_ns, relative)
            if x is None:
                continue
        seg_recs.append((x, iv, t0))
    if not seg_recs:
        raise DataError("every segment is shorter than one resampled step: use resample=None "
                        "(--resample none) or a longer record")
    rep["samples"] = int(sum(x.size for x, _, _ in seg_recs))
    rep["start"] = None if seg_recs[0][2] is None else str(seg_recs[0][2])
    rep["segments"] = [dict(start=None if t is None else str(t), samples=int(x.size),
                            duration_s=float(x.size * iv)) for x, iv, t in seg_recs[:MAX_LISTED]]
    rep["segment_count"] = len(seg_recs)
    return seg_recs, rep, src


_LAYOUT_TEXT = {
    "fingrid": "Fingrid 'Frequency - historical data': daily CSV 'Time,Value', "
               "YYYY-MM-DD HH:MM:SS.f in Finnish local time (Europe/Helsinki, summer time "
               "included), values in Hz, 0.1 s",
    "dtu": "DTU Nordic frequency measurements (2018 1 s, 2019 0.5 s): assumed CSV with a time "
           "column (ISO 8601 UTC or Unix seconds) and a frequency column in Hz",
    "statnett": "Statnett-style CSV: time_utc (YYYY-MM-DD HH:MM:SS, UTC), frequency_hz (Hz)",
    "csv": "generic CSV: a time column and one or more value columns",
    "parquet": "generic Parquet: a time column and one or more value columns",
}


def _mean_std(xs) -> tuple[float, float]:
    """Mean and population std over several arrays (two passes, no concatenation)."""
    n = sum(x.size for x in xs)
    mean = sum(float(np.sum(x)) for x in xs) / n
    var = sum(float(np.sum((x - mean) ** 2)) for x in xs) / n
    return mean, math.sqrt(var)


def _span_rel(recs) -> Optional[float]:
    if recs[0].start is None:
        return None
    return (recs[-1].end - recs[0].start).total_seconds()


def _source_text(source, members, layout) -> str:
    if isinstance(source, (list, tuple)):
        s = f"{len(source)} files ({Path(str(source[0])).name} ...)"
    else:
        s = Path(str(source)).name
    return f"measured ({layout}): {s}" + (f", {len(members)} files" if len(members) > 1 and
                                          not isinstance(source, (list, tuple)) else "")


def _diff_where(x: np.ndarray, op) -> np.ndarray:
    """Indices i where op(x[i + 1] - x[i], 0), computed in chunks (memory)."""
    out, step = [], 1 << 22
    for c0 in range(0, max(x.size - 1, 0), step):
        e = min(c0 + step, x.size - 1)
        out.append(np.flatnonzero(op(x[c0 + 1:e + 1] - x[c0:e], 0)) + c0)
    return np.concatenate(out) if out else np.zeros(0, np.int64)


def _median_step_ns(ns: np.ndarray) -> int:
    """The sampling interval [ns]: the most common time step (over the first 200,000 steps,
    rounded to 1/1000 of their median so that jitter does not matter; the smallest of equally
    common ones, so that a short file with gaps still gives its true step)."""
    if ns.size < 2:
        return 0
    d = np.diff(ns[: 200_001])
    d = d[d > 0]
    if not d.size:
        return 0
    q = max(1, int(np.median(d)) // 1000)
    r = (d + q // 2) // q
    u, c = np.unique(r, return_counts=True)
    best = u[c == c.max()].min()
    return int(np.median(d[r == best]))


def _fmt_ns(t, relative: bool) -> str:
    if relative:
        return f"{int(t) / 1e9:g} s"
    return str(pd.Timestamp(int(t), unit="ns", tz="UTC"))


def _bound(t, t0_ns: int, relative: bool, what: str) -> float:
    sec = _d._as_seconds(t)
    if sec is not None:
        return t0_ns + sec * 1e9
    if relative:
        raise DataError(f"{what}={t!r} is a timestamp but the file's times are relative: give "
                        "seconds from the start instead")
    return float(_d._parse_bound(t, what).value)


def _grid(ns: np.ndarray, where) -> tuple[np.ndarray, int, dict]:
    """Grid index of each time (computed in place: ``ns`` becomes the indices), the interval
    [ns], notes. Refuses a non-uniform sampling."""
    interval = _median_step_ns(ns)
    if interval <= 0:
        raise DataError("more than half of the time steps are zero: the timestamps have too "
                        "little resolution for the sampling; give times with sub-second digits")
    t0 = int(ns[0])
    snapped, prev, step = 0, None, 1 << 22
    for c0 in range(0, ns.size, step):         # in place and in chunks: memory
        rel = ns[c0:c0 + step]
        rel -= t0
        kk = (rel + interval // 2) // interval
        off = np.abs(rel - kk * interval)
        bad = off > _d.SNAP_TOL * interval
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            p = rel[j - 1] if j > 0 else prev
            dt = 0.0 if p is None else (int(rel[j]) - int(p)) / 1e9
            raise DataError(f"{where(c0 + j)}: the sampling is not a uniform grid: the time step "
                            f"is {dt:g} s, not a whole multiple of the usual {interval / 1e9:g} "
                            "s: resample the data to a uniform interval first (e.g. pandas "
                            "resample().mean())")
        snapped += int(np.count_nonzero(off))
        prev = int(rel[-1])
        rel[:] = kk
    del rel, kk, off, bad
    same = _diff_where(ns, np.less_equal)
    if same.size:
        i = int(same[0]) + 1
        raise DataError(f"{where(i)}: the sampling is not a uniform grid: this time and the one "
                        f"before are less than the usual {interval / 1e9:g} s apart (they fall "
                        "on one grid point): resample the data to a uniform interval first "
                        "(e.g. pandas resample().mean())")
    notes = {}
    if snapped:
        notes["snapped_to_grid"] = snapped
    return ns, interval, notes


def _pooled_eff(xs, interval_s) -> float:
    """Median number of samples between value changes over all arrays, times the interval
    (counted in chunks: no array of the record's length)."""
    from collections import Counter

    counts: Counter = Counter()
    step = 1 << 22
    for x in xs:
        last = None
        for c0 in range(0, max(x.size - 1, 0), step):
            e = min(c0 + step, x.size - 1)
            ch = np.flatnonzero(x[c0 + 1:e + 1] != x[c0:e]) + c0
            if ch.size == 0:
                continue
            iv = np.diff(ch) if last is None else np.diff(np.concatenate([[last], ch]))
            last = int(ch[-1])
            u, c = np.unique(iv, return_counts=True)
            counts.update(dict(zip(u.tolist(), c.tolist())))
    total = sum(counts.values())
    if total == 0:
        return math.inf
    keys = sorted(counts)
    cum, half = 0, total / 2.0
    for i, k in enumerate(keys):        # the median of a multiset, as np.median
        cum += counts[k]
        if cum > half:
            return float(k * interval_s)
        if cum == half:
            return float((k + keys[i + 1]) / 2.0 * interval_s)
    return float(keys[-1] * interval_s)


def _resample_step(resample, interval_s) -> Optional[float]:
    if resample is None or (isinstance(resample, str) and resample.lower() in ("none", "no")):
        return None
    if isinstance(resample, str) and resample.lower() == "auto":
        if interval_s < RESAMPLE_TO_S - 1e-12:
            r = RESAMPLE_TO_S / interval_s
            return RESAMPLE_TO_S if abs(r - round(r)) < 1e-6 else None
        return None
    step = float(resample)
    if not (step > 0):
        raise DataError(f"resample={resample!r} must be 'auto', 'none' or a step > 0 s")
    if step < interval_s - 1e-12:
        raise DataError(f"resample={step:g} s is shorter than the sampling {interval_s:g} s: "
                        "govjax only resamples to longer steps (the simulator interpolates "
                        "between samples itself)")
    return step


def _resample(x, interval_s, step, t0, t0_ns, relative):
    """Anti-aliased decimation of one segment; aligns its start to a multiple of the step."""
    from scipy.signal import resample_poly

    fr = Fraction(step / interval_s).limit_denominator(1000)
    if abs(float(fr) - step / interval_s) > 1e-9:
        raise DataError(f"resample={step:g} s is not a rational multiple of the sampling "
                        f"{interval_s:g} s")
    up, down = fr.denominator, fr.numerator
    step_ns = int(round(step * 1e9))
    iv_ns = int(round(interval_s * 1e9))
    skip = 0
    if not relative:
        rem = (-int(t0_ns)) % step_ns
        if rem % iv_ns == 0:
            skip = rem // iv_ns
    x = x[skip:]
    if x.size < down:
        return None, None, None
    y = resample_poly(x, up, down, padtype="line")
    n_out = (x.size - 1) * up // down + 1
    y = y[:n_out]
    t = None if relative else pd.Timestamp(int(t0_ns + skip * iv_ns), unit="ns", tz="UTC")
    return y, t, step


# ============================================================================ inspection
def summary(rec) -> dict:
    """What ``govjax data inspect`` prints: the keys the issue asks for, then the report.

    ``span_s`` (first sample to the end of the last, gaps included), ``sampling_s`` (the
    file's sampling interval), ``effective_resolution_s`` (median time between value
    changes), ``gaps`` (each: start, length_s, action), ``mean_offset_hz`` (50 - mean),
    ``std_hz``, ``minutes_outside_49_9_50_1`` (time outside 49.9..50.1 Hz), ``dominant_period_s``
    (10..200 s band, longest segment), ``unit`` (as given or detected, with how)."""
    from ..sim.segments import segments_of

    segs = segments_of(rec)
    r = rec.report
    iv = segs[0].interval_s
    outside = sum(int(np.count_nonzero((s.hz < 49.9) | (s.hz > 50.1))) for s in segs) * iv / 60
    longest = max(segs, key=lambda s: s.n)
    try:
        dom = _d.dominant_period_s(longest)
    except DataError:
        dom = None
    span = (segs[-1].end - segs[0].start).total_seconds() if segs[0].start is not None else \
        (sum(s.duration_s for s in segs) + sum(g["length_s"] for g in r.get("gaps", {}).get(
            "listed", []) if g.get("action") == "split"))
    mean, std = _mean_std([s.hz for s in segs])
    unit = r.get("unit", {})
    out = dict(
        source=getattr(rec, "source", ""),
        format=r.get("format", {}).get("layout"),
        start=None if segs[0].start is None else str(segs[0].start),
        end=None if segs[-1].end is None else str(segs[-1].end),
        span_s=float(span),
        sampling_s=float(r.get("sampling_s", iv)),
        interval_s=float(iv),
        samples=int(sum(x.n for x in segs)),
        effective_resolution_s=r.get("effective_resolution_s",
                                     _pooled_eff([s.hz for s in segs], iv)),
        gaps=[dict(start=g["start"], length_s=g["length_s"], action=g.get("action",
                                                                          "interpolated"))
              for g in r.get("gaps", {}).get("listed", [])],
        segments=len(segs),
        mean_offset_hz=float(F0 - mean),
        std_hz=float(std),
        minutes_outside_49_9_50_1=float(outside),
        dominant_period_s=dom,
        unit=unit.get("unit"),
        unit_how=unit.get("how"),
        unit_why=unit.get("why"),
        time_zone=r.get("time_zone") or r.get("time_format"),
        duplicates=r.get("duplicates"),
        backwards=r.get("backwards"),
        spikes=r.get("spikes"),
        resampled=r.get("resampled"),
    )
    if r.get("no_date"):
        out["no_date"] = r["time_format"]
    out["report"] = r
    return jsonable(out)


def summary_text(s: dict) -> str:
    """The inspect summary for a person."""
    L = [f"{s['source']}  [{s['format']}]"]
    if s.get("no_date"):
        L.append(f"  times: {s['no_date']}")
    L.append(f"  from {s['start'] or '0 s'} to {s['end'] or ''}: span {s['span_s']:.0f} s "
             f"({s['span_s'] / 86400:.2f} days), {s['samples']} samples in {s['segments']} "
             f"segment{'s' if s['segments'] != 1 else ''}")
    L.append(f"  sampling {s['sampling_s']:g} s; values change every ~"
             f"{s['effective_resolution_s']:g} s (effective resolution)")
    if s.get("resampled"):
        r = s["resampled"]
        L.append(f"  resampled {r['from_s']:g} s -> {r['to_s']:g} s ({r['method']})")
    L.append(f"  unit: {s['unit']} ({s['unit_how']}{': ' + s['unit_why'] if s.get('unit_why') else ''})")
    L.append(f"  time zone: {s['time_zone']}")
    for rh in s["report"].get("repeated_hours", []):
        L.append(f"  repeated hour (end of summer time) from {rh['start']} local: {rh['rule']}")
    L.append(f"  50 - mean {s['mean_offset_hz']:+.3e} Hz, std {s['std_hz']:.4f} Hz, "
             f"{s['minutes_outside_49_9_50_1']:.1f} min outside 49.9-50.1 Hz, dominant period "
             + (f"{s['dominant_period_s']:.1f} s" if s["dominant_period_s"] else "-"))
    d = s.get("duplicates") or {}
    L.append(f"  duplicates: {d.get('identical_dropped', 0)} identical dropped, "
             f"{d.get('differing', 0)} differing (rule: {d.get('rule', 'refuse')}); "
             f"time jumps back: {(s.get('backwards') or {}).get('count', 0)}; spikes outside "
             f"{(s.get('spikes') or {}).get('band_hz')} Hz: {(s.get('spikes') or {}).get('count', 0)}")
    g = s["gaps"]
    L.append(f"  gaps: {len(g)}" + ("" if not g else ": " + "; ".join(
        f"{x['start']} {x['length_s']:g} s ({x['action']})" for x in g[:10])
        + (" ..." if len(g) > 10 else "")))
    for w in s["report"].get("warnings", []):
        L.append(f"  warning: {w}")
    return "\n".join(L)


# ============================================================================ CLI






