"""Parsing the data files of a source into times and values.

Text (CSV / TSV / TXT, gzipped or not) is parsed in blocks of :data:`BLOCK_BYTES` of whole
lines; a block whose first column is an ISO timestamp without offset in one fixed layout
(Fingrid's, Statnett's) takes the fast path (the times parsed by numpy, the values by pandas),
any other block the general one (pandas). Parquet (needs ``pyarrow``:
``pip install 'govjax[parquet]'``) is read in batches. Only the time and value columns are
kept: the rows of every file go into one :class:`Rows` (times [ns], values, line numbers,
file index), with the form of the times (``naive``, ``utc``, ``numeric``, ``time-of-day``).
"""

from __future__ import annotations

import gzip
import io
import re
import zipfile
from dataclasses import dataclass
from typing import Optional

import numpy as np
import pandas as pd

from .columns import column_values, looks_like_data, pick_columns
from .dates import ISO, DateReading, read_dates, resolve
from .records import DataError
from .sources import Member, need, open_binary

BLOCK_BYTES = 32 << 20
"""Text is parsed in blocks of this many bytes."""

_TIME_OF_DAY = re.compile(r"^\s*\d{1,2}:\d{2}(:\d{2}(\.\d+)?)?\s*$")
_ISO_FAST = re.compile(rb"^\d{4}-\d{2}-\d{2}[ T]\d{2}:\d{2}:\d{2}(\.\d{1,9})?$")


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
    """A text member's layout: separator, column names, the time and value columns (index,
    name), decimal mark, line number of the first data row, how the columns were chosen,
    the header line."""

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
    Returns the layout and the bytes after the header (to be parsed); with ``names_only``,
    the column names."""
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
    counts = {s: first_line.count(s) for s in (",", ";", "\t", "|")}
    sep = max(counts, key=counts.get)
    if not counts[sep] and len(first_line.split()) > 1:
        raise DataError(f"{m.name}: the first line {first_line.strip()[:80]!r} has no column "
                        "separator (comma, semicolon, tab or '|'): columns separated by spaces "
                        "are not read; separate them with commas")
    sep = sep if counts[sep] else ","
    cells = [c.strip().strip('"').strip("'") for c in first_line.strip().split(sep)]
    headerless = looks_like_data(cells)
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
    tcol, fcol, how = pick_columns(tab, column, time_column, m.name)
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
    alt: Optional[np.ndarray] = None   # day-first times while the day/month order is open


def _block_times(s: pd.Series, name, lines, where: str, dr: DateReading
                 ) -> tuple[np.ndarray, str, Optional[np.ndarray]]:
    empty = s.isna().to_numpy()
    if empty.any():
        i = int(np.flatnonzero(empty)[0])
        raise DataError(f"{where}: the time column {str(name)!r} is empty at line {lines[i]}: "
                        "every row needs a time; delete those rows or fill their times")
    if pd.api.types.is_datetime64_any_dtype(s):
        return (*_ns(s), None)
    if pd.api.types.is_numeric_dtype(s):
        return (*_numeric_times(s, name, lines, where), None)
    st = s.astype(str).str.strip()
    num = pd.to_numeric(st, errors="coerce") if _is_number(st.iloc[0]) else None
    if num is not None and num.notna().all():
        return (*_numeric_times(num, name, lines, where), None)
    if _TIME_OF_DAY.match(st.iloc[0]):
        td = pd.to_timedelta(st.where(st.str.count(":") >= 2, st + ":00"), errors="coerce")
        if td.isna().any():
            i = int(np.flatnonzero(td.isna().to_numpy())[0])
            raise DataError(f"{where}: the time column {str(name)!r} holds times of day, but "
                            f"line {lines[i]} ({st.iloc[i]!r}) is not one: fix that line")
        return td.to_numpy("timedelta64[ns]").view(np.int64), "time-of-day", None
    try:
        ts, alt = read_dates(st, name, lines, where, dr)
    except (ValueError, TypeError) as e:
        if isinstance(e, DataError):
            raise
        raise DataError(f"{where}: the time column {str(name)!r} mixes time zones or formats "
                        f"(first value {st.iloc[0]!r}): give every time in one form") from None
    ns, kind = _ns(ts)
    return ns, kind, None if alt is None else _ns(alt)[0]


EPOCH_SCALES = ((1e17, "epoch-ns", 1), (1e14, "epoch-us", 1_000), (1e11, "epoch-ms", 1_000_000))
"""Numeric times this large are Unix epoch nano-, micro- or milliseconds (as seconds they
would lie past the year 5000): (smallest value, form, ns per unit)."""


def _numeric_times(s: pd.Series, name, lines, where) -> tuple[np.ndarray, str]:
    """Times [ns] of numeric times: seconds (epoch or from the start), or epoch ms/us/ns."""
    v = s.to_numpy()
    if not np.all(np.isfinite(v.astype(np.float64))):
        i = int(np.flatnonzero(~np.isfinite(v.astype(np.float64)))[0])
        raise DataError(f"{where}: the time column {str(name)!r} is not a finite number at line "
                        f"{lines[i]}: fix that line")
    big = float(np.abs(v[0]))
    for lo, kind, per in EPOCH_SCALES:
        if big >= lo:
            if np.issubdtype(v.dtype, np.integer):
                return v.astype(np.int64) * per, kind
            return np.rint(v.astype(np.float64) * per).astype(np.int64), kind
    if float(np.abs(v).max()) >= 9.2e9:
        i = int(np.argmax(np.abs(v)))
        raise DataError(f"{where}: the time column {str(name)!r} mixes magnitudes (line "
                        f"{lines[i]}: {v[i]!r}; line {lines[0]}: {v[0]!r}): give every time "
                        "in one unit")
    return np.rint(v.astype(np.float64) * 1e9).astype(np.int64), "numeric"


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _ns(ts: pd.Series) -> tuple[np.ndarray, str]:
    """Times [ns] (UTC when they carry an offset) and their form (naive or utc)."""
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


def _slow_block(block: bytes, lay: _Layout, line0: int, where: str, dr: DateReading) -> _Part:
    usecols = sorted({lay.ti, lay.vi})
    try:
        tab = pd.read_csv(io.BytesIO(block), sep=lay.sep, header=None, names=lay.names,
                          usecols=[lay.names[i] for i in usecols], dtype={lay.tname: str},
                          skip_blank_lines=False, skipinitialspace=True, index_col=False,
                          decimal=lay.decimal)
    except pd.errors.ParserError as e:
        raise _parser_error(e, where, line0, len(lay.names), lay.sep) from None
    # one row per line (with quoted newlines the line numbers are approximate)
    lines = np.arange(line0, line0 + len(tab), dtype=np.int64)
    blank = tab.isna().all(axis=1).to_numpy()
    nb = int(blank.sum())
    if nb:
        tab, lines = tab.loc[~blank], lines[~blank]
    if len(tab) == 0:
        return _Part(np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int32), "", nb)
    ns, kind, alt = _block_times(tab[lay.tname], lay.tname, lines, where, dr)
    vals, fnotes = column_values(tab[lay.vname], lay.vname, lines)
    return _Part(ns, vals, lines.astype(np.int32), kind, nb, bool(fnotes.get("decimal_comma")),
                 alt)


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


class Rows:
    """The parsed rows of all members, in arrays grown in place (``ndarray.resize``:
    realloc, so a large array grows without a second copy) and trimmed at the end."""

    def __init__(self, n_members: int, cap: int = 1 << 20, dates: Optional[DateReading] = None):
        self.n = 0
        self.dates = dates if dates is not None else DateReading()
        self.ns = np.empty(cap, np.int64)
        self.vals = np.empty(cap, np.float64)
        self.lines = np.empty(cap, np.int32)
        self.mem = np.empty(cap, np.int16 if n_members < 32000 else np.int32)

    def add(self, p: "_Part", mi: int, info: dict) -> None:
        """Append a parsed block of member ``mi``; ``info`` counts its blank lines and forms."""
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
        if p.alt is not None:
            self.dates.pending.append((self.n, p.alt, ""))
        sl = slice(self.n, self.n + k)
        self.ns[sl], self.vals[sl], self.lines[sl], self.mem[sl] = p.ns, p.vals, p.lines, mi
        self.n += k

    def arrays(self):
        """(times [ns], values, line numbers, member index), trimmed; the Rows is emptied."""
        for a in (self.ns, self.vals, self.lines, self.mem):
            a.resize(self.n, refcheck=False)
        out = self.ns, self.vals, self.lines, self.mem
        self.ns = self.vals = self.lines = self.mem = None
        return out


def _read_text(m: Member, column, time_column, add, dr: DateReading) -> tuple[_Layout, dict]:
    fh = open_binary(m)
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
                part = _slow_block(block, lay, line0, m.name, dr)
                notes["slow_blocks"] += 1
            else:
                dr.family(ISO, block[:40].decode("utf-8", "replace"), f"{m.name}, line {line0}",
                          "ISO 8601 (year first)")
                notes["fast_blocks"] += 1
            add(part)
            line0 += block.count(b"\n")
    except (OSError, EOFError, zipfile.BadZipFile, gzip.BadGzipFile) as e:
        raise DataError(f"{m.name} could not be read to its end ({type(e).__name__}: {e}): the "
                        "file is truncated or corrupt; download it again") from None
    finally:
        fh.close()
    return lay, notes


def _read_parquet(m: Member, column, time_column, add, dr) -> tuple[_Layout, dict]:
    need("pyarrow", "parquet", f"the Parquet file {m.name}")
    import pyarrow.parquet as pq

    fh = m.open()
    try:
        pf = pq.ParquetFile(fh)
    except Exception as e:  # pyarrow raises its own error types
        fh.close()
        raise DataError(f"{m.name} is not a readable Parquet file ({e})") from None
    try:
        return _parquet_rows(m, pf, column, time_column, add, dr)
    finally:
        fh.close()


def _parquet_rows(m, pf, column, time_column, add, dr):
    names = list(pf.schema_arrow.names)
    first = next(pf.iter_batches(batch_size=200), None)
    if first is None or first.num_rows == 0:
        raise DataError(f"{m.name} has no rows: give at least two rows of time and frequency")
    tab = first.to_pandas()
    tcol, fcol, how = pick_columns(tab, column, time_column, m.name)
    lay = _Layout("", names, names.index(tcol), names.index(fcol), tcol, fcol, ".", 1, how,
                  ",".join(names))
    row0 = 1
    for batch in pf.iter_batches(batch_size=1 << 21, columns=[tcol, fcol]):
        b = batch.to_pandas()
        lines = np.arange(row0, row0 + len(b), dtype=np.int64)
        ns, kind, alt = _block_times(b[tcol], tcol, lines, m.name, dr)
        vals, _ = column_values(b[fcol], fcol, lines)
        add(_Part(ns, vals, lines.astype(np.int32), kind, alt=alt))
        row0 += len(b)
    return lay, dict(rows="Parquet rows (line = row number from 1)")


def column_names(m: Member) -> list:
    """The column names of a member (for choosing a column)."""
    if m.kind == "parquet":
        need("pyarrow", "parquet", f"the Parquet file {m.name}")
        import pyarrow.parquet as pq

        with m.open() as fh:
            return list(pq.ParquetFile(fh).schema_arrow.names)
    fh = open_binary(m)
    try:
        names, _ = _header_and_layout(m, fh, None, None, names_only=True)
    finally:
        fh.close()
    return list(names)


def _read_member(m: Member, mi: int, sink: "Rows", fmt, column, time_column) -> dict:
    info = dict(blank=0, decimal_comma=False, kinds=set(), first_row=sink.n)
    add = lambda p: sink.add(p, mi, info)  # noqa: E731
    if m.kind == "parquet" or fmt == "parquet":
        if m.kind != "parquet":
            raise DataError(f"format='parquet' but {m.name} is not a .parquet file")
        lay, notes = _read_parquet(m, column, time_column, add, sink.dates)
    else:
        lay, notes = _read_text(m, column, time_column, add, sink.dates)
    kinds = info.pop("kinds")
    if len(kinds) > 1:
        raise DataError(f"{m.name}: the time column changes form inside the file "
                        f"({', '.join(sorted(kinds))}): give every time in one form")
    info["end_row"] = sink.n
    return dict(info, layout=lay, notes=notes, kind=kinds.pop() if kinds else "")


def read_all(members, fmt: str, column, time_column, dates: Optional[DateReading] = None
             ) -> tuple[list, "Rows"]:
    """Every member parsed: (per member: its layout, notes, form of its times, rows), the
    rows of all of them; ``dates``: the date format or order asked for, and (on return) the
    one used."""
    sink = Rows(len(members), dates=dates)
    raw = [_read_member(m, i, sink, fmt, column, time_column) for i, m in enumerate(members)]
    resolve(sink.dates, sink.ns[:sink.n])
    return raw, sink
