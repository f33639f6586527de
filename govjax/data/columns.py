"""Which columns of a table hold the time and the values, and the values as numbers."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .records import DataError

TIME_NAMES = ("time_utc", "timestamp_utc", "datetime_utc", "utc", "time", "timestamp",
              "datetime", "date_time", "date", "t", "time_s", "seconds", "t_s", "ts")
FREQ_NAMES = ("frequency_hz", "frequency", "freq_hz", "freq", "f_hz", "f", "hz", "value",
              "frequency_mhz", "deviation_mhz", "df_mhz", "deviation_hz", "df_hz", "deviation",
              "df", "mhz", "grid_frequency", "measurement")


def _norm(name) -> str:
    return str(name).strip().lower().replace(" ", "_").replace("-", "_")


def looks_like_data(names) -> bool:
    """True when every header cell parses as a number or a timestamp (a header-less file)."""
    for n in names:
        s = str(n).strip()
        try:
            float(s)
            continue
        except ValueError:
            pass
        if not s or not any(ch.isdigit() for ch in s):
            return False
        try:
            pd.Timestamp(s)
        except (ValueError, TypeError):
            return False
    return True


def pick_columns(tab: pd.DataFrame, column, time_column, path) -> tuple[str, str, dict]:
    """(time column, value column, how each was chosen) of a sample of the table: as given,
    else by name, else the first column of timestamps and the single numeric column."""
    cols = list(tab.columns)
    listing = ", ".join(repr(str(c)) for c in cols)
    norm = {c: _norm(c) for c in cols}

    def find(name, what, kwarg):
        if name in cols:
            return name
        for c in cols:
            if norm[c] == _norm(name):
                return c
        raise DataError(f"{path} has no {what} column {name!r} (columns: {listing}): pass "
                        f"{kwarg}= one of those")

    how = {}
    if time_column is not None:
        tcol = find(time_column, "time", "time_column")
        how["time_column"] = "given"
    else:
        tcol, how["time_column"] = _time_column(tab, cols, norm, column, listing, path)
    rest = [c for c in cols if c != tcol]
    if column is not None:
        fcol = find(column, "frequency", "column")
        if fcol == tcol:
            raise DataError(f"column={column!r} is also the time column: pass time_column= "
                            "for the other one")
        how["frequency_column"] = "given"
    elif not rest:
        raise DataError(f"{path} has only the time column {str(tcol)!r}: it needs a frequency "
                        "column too")
    else:
        fcol, how["frequency_column"] = _value_column(tab, rest, norm, path)
    return tcol, fcol, how


def _time_column(tab, cols, norm, column, listing, path) -> tuple[str, str]:
    for name in TIME_NAMES:
        hits = [c for c in cols if norm[c] == name and c != column]
        if hits:
            return hits[0], f"by name ({name!r})"
    for c in cols:
        if c == column or pd.api.types.is_numeric_dtype(tab[c]):
            continue
        sample = tab[c].dropna().astype(str).head(20)
        if len(sample) and pd.to_datetime(sample, errors="coerce", utc=True,
                                          format="mixed").notna().all():
            return c, "first column that parses as timestamps"
    raise DataError(f"{path}: found no time column (columns: {listing}); name it 'time' "
                    "or pass time_column= (timestamps, or seconds)")


def _value_column(tab, rest, norm, path) -> tuple[str, str]:
    if len(rest) == 1:
        return rest[0], "the only other column"
    for c in rest:
        if "freq" in norm[c]:
            return c, "by name (contains 'freq')"
    for name in FREQ_NAMES:
        hits = [c for c in rest if norm[c] == name]
        if hits:
            return hits[0], f"by name ({name!r})"
    numeric = [c for c in rest if pd.api.types.is_numeric_dtype(tab[c]) and tab[c].notna().any()]
    if len(numeric) == 1:
        return numeric[0], "the single numeric column"
    cand = ", ".join(repr(str(c)) for c in (numeric or rest))
    raise DataError(f"{path}: cannot tell which column is the frequency (candidates: {cand}): "
                    "pass column= one of those")


def column_values(s: pd.Series, name, lines: np.ndarray) -> tuple[np.ndarray, dict]:
    """Float values of the frequency column (NaN where empty); text is an error with its line."""
    notes = {}
    if pd.api.types.is_numeric_dtype(s):
        return s.to_numpy(np.float64, na_value=np.nan), notes
    v = pd.to_numeric(s, errors="coerce")
    present = s.notna() & (s.astype(str).str.strip() != "")
    bad = present & v.isna()
    if bad.any():
        # decimal commas ("49,95")?
        alt = pd.to_numeric(s.astype(str).str.strip().str.replace(",", ".", regex=False),
                            errors="coerce")
        if not (present & alt.isna()).any():
            notes["decimal_comma"] = True
            v, bad = alt, present & alt.isna()
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        n_bad = int(bad.sum())
        raise DataError(
            f"column {str(name)!r} holds text at line {lines[i]} ({str(s.iloc[i])!r})"
            + (f" and {n_bad - 1} more lines" if n_bad > 1 else "")
            + ": the frequency must be numbers; fix or delete those lines (empty cells are "
              "treated as gaps), or pass column= for another column")
    return v.to_numpy(np.float64, na_value=np.nan), notes

