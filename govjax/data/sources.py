"""Where records come from: a file, a folder of daily files, a ``.zip`` or ``.7z`` archive
(``.7z`` needs ``py7zr``: ``pip install 'govjax[7z]'``), a glob pattern or a list of files,
each resolved to its data files (:class:`Member`); and the shared measured week."""

from __future__ import annotations

import contextlib
import glob
import gzip
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

from .records import DataError

TEXT_SUFFIXES = (".csv", ".txt", ".tsv", ".dat")
PARQUET_SUFFIXES = (".parquet", ".pq")
SHARED_WEEK = "nordic_2015-01-01_to_07_statnett_1s.csv.gz"


class MissingSource(DataError, FileNotFoundError):
    """A source that does not exist (a :class:`DataError` and a ``FileNotFoundError``)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass
class Member:
    """One data file of a source: a display name, how to open it (binary), its kind."""

    name: str
    open: Callable[[], Any]
    kind: str  # "text" or "parquet"


def member_kind(name: str) -> Optional[str]:
    """``text`` or ``parquet`` by the file name (gzipped or not); None for other files."""
    n = name.lower()
    if n.endswith(".gz"):
        n = n[:-3]
    if n.endswith(PARQUET_SUFFIXES):
        return "parquet"
    if n.endswith(TEXT_SUFFIXES):
        return "text"
    return None


def need(module: str, extra: str, what: str):
    """The optional module, or a DataError that says how to install it."""
    try:
        return __import__(module)
    except ImportError:
        raise DataError(f"reading {what} needs the optional package {module!r}, which is not "
                        f"installed: pip install 'govjax[{extra}]' (or pip install {module})") \
            from None


def _file_member(p: Path) -> Member:
    k = member_kind(p.name) or "text"
    return Member(str(p), lambda p=p: open(p, "rb"), k)


def _expand(item, stack: contextlib.ExitStack, notes: dict) -> list:
    p = Path(item)
    s = str(item)
    if not p.exists() and any(ch in s for ch in "*?["):
        hits = sorted(glob.glob(s))
        if not hits:
            raise MissingSource(f"no file matches the pattern {s!r}: check the path")
        notes.setdefault("patterns", []).append(dict(pattern=s, files=len(hits)))
        return [m for h in hits for m in _expand(h, stack, notes)]
    if not p.exists():
        raise MissingSource(f"{p} does not exist (no such file or folder): check the path")
    if p.is_dir():
        files = sorted(q for q in p.iterdir() if q.is_file() and (
            member_kind(q.name) or q.suffix.lower() in (".zip", ".7z")))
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
        names = sorted(n for n in zf.namelist() if not n.endswith("/") and member_kind(n))
        if not names:
            raise DataError(f"the zip archive {p} holds no data files (.csv, .csv.gz, .txt, "
                            f".parquet); it holds: {', '.join(zf.namelist()[:10]) or 'nothing'}")
        notes.setdefault("archives", []).append(dict(archive=str(p), members=len(names)))
        return [Member(f"{p.name}:{n}", lambda n=n, zf=zf: zf.open(n), member_kind(n))
                for n in names]
    if suf == ".7z":
        py7zr = need("py7zr", "7z", f"the 7z archive {p}")
        tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="govjax7z-"))
        try:
            with py7zr.SevenZipFile(p, "r") as z:
                z.extractall(path=tmp)
        except (py7zr.exceptions.Bad7zFile, OSError, ValueError) as e:
            raise DataError(f"{p} is not a readable 7z archive ({e}): download it again") \
                from None
        files = sorted(q for q in Path(tmp).rglob("*") if q.is_file() and member_kind(q.name))
        if not files:
            raise DataError(f"the 7z archive {p} holds no data files (.csv, .csv.gz, .txt, "
                            ".parquet)")
        notes.setdefault("archives", []).append(dict(archive=str(p), members=len(files)))
        return [Member(f"{p.name}:{q.relative_to(tmp)}", lambda q=q: open(q, "rb"),
                       member_kind(q.name)) for q in files]
    return [_file_member(p)]


def resolve_source(source, stack: contextlib.ExitStack) -> tuple[list, dict]:
    """The data files of ``source`` (file, folder, archive, glob pattern or list), in the
    order given (folders and archives: by name), and notes for the report."""
    if source is None:
        raise DataError("no source given: pass a file, a folder, a .zip/.7z archive or a list "
                        "of files (govjax.data.shared_data_path() finds the shared week when "
                        "../shared is there)")
    items = list(source) if isinstance(source, (list, tuple)) else [source]
    if not items:
        raise DataError("the list of files is empty: give at least one file")
    notes: dict = {}
    members = [m for it in items for m in _expand(it, stack, notes)]
    return members, notes


def os_error(e: OSError, name: str = "") -> DataError:
    """An operating-system error on reading a file, in plain words with its path."""
    path = e.filename or name
    if isinstance(e, PermissionError):
        return DataError(f"{path} cannot be read: permission denied (the file's permissions "
                         "do not let this user read it); check them (e.g. chmod u+r) or read a "
                         "copy")
    if isinstance(e, IsADirectoryError):
        return DataError(f"{path} is a folder, not a file: give a data file (or the folder "
                         "itself, for its daily files)")
    if isinstance(e, FileNotFoundError):
        return MissingSource(f"{path} does not exist (no such file or folder): check the path")
    if isinstance(e, NotADirectoryError):
        return DataError(f"{path}: a part of the path is a file, not a folder: check the path")
    return DataError(f"{path} cannot be read ({e.strerror or type(e).__name__}): check the file "
                     "and its permissions")


def open_binary(m: Member):
    """The member opened for reading bytes, gunzipped when it is gzipped."""
    fh = m.open()
    head = fh.read(2)
    fh.close()
    fh = m.open()
    if head == b"\x1f\x8b":
        g = gzip.GzipFile(fileobj=fh)
        g.myfileobj = fh              # closed with the GzipFile
        return g
    return fh


# ============================================================================ shared data
def shared_dir() -> Optional[Path]:
    """The shared folder holding ``data/``: ``$GOVJAX_SHARED`` when set (only there; it may
    also name the ``data`` folder itself), else ``<repo>/../shared`` or ``<cwd>/../shared``.
    None when absent."""
    env = os.environ.get("GOVJAX_SHARED")
    if env:
        cands = [Path(env)]
    else:
        repo = Path(__file__).resolve().parents[2]
        cands = [repo.parent / "shared", Path.cwd().resolve().parent / "shared"]
    for c in cands:
        if (c / "data").is_dir():
            return c
        if c.name == "data" and c.is_dir():
            return c.parent
    return None


def shared_data_path() -> Optional[Path]:
    """Path of the measured week (``<shared>/data/nordic_2015-01-01_to_07_statnett_1s.csv.gz``)
    or None when it is not there."""
    d = shared_dir()
    if d is None:
        return None
    p = d / "data" / SHARED_WEEK
    return p if p.is_file() else None
