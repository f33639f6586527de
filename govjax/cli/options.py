"""Options shared by the commands, and the one way a command reads its record, builds its
settings and numerics, and prints its result."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from typing import Optional

from .._json import jsonable
from .. import defaults as D
from ..defaults import DUPLICATE_RULES, FORMATS, GVO_UNITS, ORDER_RULES, SPIKE_BAND_HZ


class CLIError(Exception):
    pass


class NotMetError(CLIError):
    """A bound or a requirement that no setting found meets (exit status 4); ``result`` is what
    --json prints: the best setting found, and why it falls short."""

    def __init__(self, message: str, result: dict):
        super().__init__(message)
        self.result = result


class UnstableError(CLIError):
    """Settings whose closed loop is unstable (exit status 3); ``result`` is what --json prints."""

    def __init__(self, message: str, result: dict):
        super().__init__(message)
        self.result = result


def _progress_default() -> bool:
    return sys.stderr.isatty()


def add_data_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("data")
    g.add_argument("--data", metavar="PATH",
                   help="frequency record: a CSV/CSV.gz/Parquet file, a folder of daily files, a "
                        ".zip/.7z archive or a quoted glob pattern (see govjax data inspect); "
                        "default: the embedded synthetic Nordic month")
    g.add_argument("--column", help="frequency column to use (wide files: one column per site; "
                                    "default: detected)")
    g.add_argument("--unit", choices=("auto",) + D.FREQUENCY_UNITS,
                   default="auto", help="unit of the frequency column (default: detected and reported)")
    g.add_argument("--start", help="start of the period to use (timestamp, or seconds from the start)")
    g.add_argument("--end", help="end of the period to use (timestamp, or seconds from the start)")
    g.add_argument("--max-gap", type=float, default=D.MAX_GAP_S, metavar="S",
                   help="interpolate gaps up to S seconds; longer ones split the record into "
                        f"segments simulated separately and summed (default {D.MAX_GAP_S:g})")
    g.add_argument("--allow-long-gaps", action="store_true",
                   help="interpolate longer gaps too instead of splitting (reported)")
    g.add_argument("--min-segment", type=float, default=D.MIN_SEGMENT_S, metavar="S",
                   help="segments shorter than S seconds are not simulated (listed; default "
                        f"{D.MIN_SEGMENT_S:g})")
    add_reader_options(g)
    g.add_argument("--days", type=float, default=D.SYNTHETIC_DAYS,
                   help="length of the synthetic record when no --data is given (default "
                        f"{D.SYNTHETIC_DAYS:g})")
    g.add_argument("--seed", type=int, default=None, help="seed of the synthetic record")


def add_settings_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("governor settings (default: the plant's in service; without "
                             "--plant, Table 1)")
    g.add_argument("--kp", type=float, help=f"proportional gain Kp [pu/pu] (Table 1: {D.TABLE1_SETTINGS['kp']:g})")
    g.add_argument("--ki", type=float, help=f"integral gain Ki [1/s] (Table 1: 5/12 = {D.TABLE1_SETTINGS['ki']:.4g})")
    g.add_argument("--bp", type=float, help=f"permanent droop bp [pu/pu] (Table 1: {D.TABLE1_SETTINGS['bp']:g})")
    g.add_argument("--tf", type=float,
                   help="linear filter time constant Tf [s] (0 = off; Table 1: 0)")
    g.add_argument("--dead-zone", type=float,
                   help="dead-zone HALF width E_dz [pu of 50 Hz] (0 = off; 0.0001 = +-5 mHz)")
    g.add_argument("--floating-dead-zone", type=float,
                   help="floating-dead-zone TOTAL band width E_fdz [pu] (0 = off; 0.0002 = "
                        "2x0.01 %%)")


def add_plant_options(p: argparse.ArgumentParser, *, has_by_tw: bool = False) -> None:
    """--plant FILE and the flags that override its constants for one run (``has_by_tw``: the
    parser already defines --by and --tw, e.g. ``govjax fcr``)."""
    g = p.add_argument_group("plant (default: the paper's, Tables 1-2; see docs/plant.md)")
    g.add_argument("--plant", metavar="FILE",
                   help="plant file (TOML): the unit's settings in service and its actuator, "
                        "turbine and grid constants (e.g. data/plants/paper.toml)")
    g.add_argument("--ty", type=float, metavar="S", help=f"servo-motor lag Ty [s] ({D.TABLE1_ACTUATOR['ty']:g})")
    if not has_by_tw:
        g.add_argument("--by", type=float, metavar="PU",
                       help="backlash total width By [pu of stroke] "
                            f"({D.TABLE1_ACTUATOR['by']:g})")
    g.add_argument("--td", type=float, metavar="S", help=f"pure delay Td [s] ({D.TABLE1_ACTUATOR['td']:g})")
    if not has_by_tw:
        g.add_argument("--tw", type=float, metavar="S", help="water time constant Tw [s] "
                       f"({D.TABLE2_GRID['tw']:g})")
    g.add_argument("--turbine-k", type=float, metavar="PU",
                   help=f"plant gain K of the lumped system [pu] ({D.TABLE2_GRID['k']:g})")
    g.add_argument("--grid-m", type=float, metavar="S", help=f"system inertia M [s] ({D.TABLE2_GRID['m']:g})")
    g.add_argument("--grid-d", type=float, metavar="PU", help=f"load damping D [pu] ({D.TABLE2_GRID['d']:g})")


def plant_from(args):
    """The plant of a command: --plant FILE (or Table 1-2) with the flags' overrides."""
    from ..model.plant import DEFAULT_PLANT, read_plant, with_overrides

    path = getattr(args, "plant", None)
    if path:
        import os

        if not os.path.isfile(path):
            raise CLIError(f"--plant {path}: " + ("that is a folder" if os.path.isdir(path)
                                                   else "no such file")
                           + ": give a plant file (TOML), e.g. data/plants/paper.toml, or "
                             "write one with govjax plant show --out FILE.toml")
    plant = read_plant(path) if path else DEFAULT_PLANT
    return with_overrides(plant, ty=getattr(args, "ty", None), by=getattr(args, "by", None),
                          td=getattr(args, "td", None), tw=getattr(args, "tw", None),
                          turbine_k=getattr(args, "turbine_k", None),
                          grid_m=getattr(args, "grid_m", None),
                          grid_d=getattr(args, "grid_d", None))


def settings_from(args, plant=None):
    """The settings under study: each settings option given, else the plant's in service."""
    from ..model.governor import GovernorParams

    base = (plant if plant is not None else plant_from(args)).settings
    return GovernorParams(*[getattr(base, k) if getattr(args, k, None) is None
                            else getattr(args, k) for k in GovernorParams._fields])


def add_numerics_options(p: argparse.ArgumentParser, *, threshold: float = 0.0) -> None:
    g = p.add_argument_group("numerics")
    g.add_argument("--dt", type=float, default=D.DT_S, metavar="S",
                   help=f"integration step ({D.DT_S:g} s)")
    g.add_argument("--input-interp", choices=D.INPUT_INTERPS, default=D.INPUT_INTERP,
                   help="input between samples: hold, linear, or linear between change points "
                        "(for data that hold each value ~10 s); auto picks change-point for such "
                        "data, else linear (default auto)")
    g.add_argument("--output-step", type=float, default=D.OUTPUT_STEP_S, metavar="S",
                   help=f"GVO sampling step for the movement indicators ({D.OUTPUT_STEP_S:g} s)")
    g.add_argument("--threshold", type=float, default=threshold, metavar="PU",
                   help=f"movements shorter than this are noise ({threshold:g} pu)")


def numerics_from(args):
    """The numerics options as the library's ``Numerics`` (the reading requested included;
    a command without an option takes the library's default)."""
    from ..model.numerics import Numerics

    return Numerics(dt=getattr(args, "dt", D.DT_S),
                    output_step=getattr(args, "output_step", D.OUTPUT_STEP_S),
                    input_interp=getattr(args, "input_interp", D.INPUT_INTERP),
                    threshold=getattr(args, "threshold", D.THRESHOLD_PU))


def load_record(args):
    """The record the command works on: a measured source read by
    :func:`govjax.data.readers.read_frequency` (a FrequencyRecord, or a SegmentedRecord when
    long gaps split it), or the embedded synthetic month."""
    from ..data import readers
    from ..data.synthetic import synthetic_nordic

    if args.data:
        # --start/--end are applied while reading, before gaps are examined: a period
        # without a long gap is one uninterrupted record
        return readers.read_frequency(args.data, start=args.start, end=args.end,
                                      **read_options(args))
    kw = {} if args.seed is None else {"seed": args.seed}
    rec = synthetic_nordic(days=args.days, **kw)
    if args.start is not None or args.end is not None:
        rec = rec.slice(args.start, args.end)
    return rec


def study_from(args, record=None, plant=None):
    """The command's ``Study``: its record (``load_record``, or ``record``), its plant
    (``plant_from``, or ``plant``), its numerics and --min-segment. The reading of the record
    is decided here, once, for everything the command computes."""
    from ..sim.study import Study

    ms = getattr(args, "min_segment", D.MIN_SEGMENT_S)
    if not (math.isfinite(ms) and ms >= 0):
        raise CLIError(f"--min-segment {ms:g}: give a length of 0 s or more (segments shorter "
                       "than it are left out; 0 simulates every segment)")
    plant = plant_from(args) if plant is None else plant
    numerics = numerics_from(args)
    return Study(load_record(args) if record is None else record, plant, numerics,
                 min_segment_s=ms)


def plant_dict(plant) -> dict:
    """The ``plant`` object of a JSON result (``model.plant.plant_dict``)."""
    from ..model.plant import plant_dict as d

    return d(plant)


def say(args, line: str) -> None:
    """One line on stderr (what a long run is about to do), unless --json prints to stdout
    only and no progress was asked for."""
    if getattr(args, "progress", False) or not getattr(args, "json", False):
        print(line, file=sys.stderr)


def emit(args, result: dict, text: Optional[str] = None) -> None:
    """Print a command's result: JSON with --json, else its text (or the JSON)."""
    if args.json:
        print(json.dumps(jsonable(result), indent=2, allow_nan=False))
    else:
        print(text if text is not None else json.dumps(jsonable(result), indent=2))


def _long_gaps_flag(value: str) -> str:
    return {"interpolate": "--allow-long-gaps", "split": "the default (no --allow-long-gaps)"
            }.get(value, "--max-gap")


FREQUENCY_FLAGS = dict(
    column="--column", time_column="--time-column", unit="--unit", tz="--tz",
    max_gap_s="--max-gap", allow_long_gaps=lambda v: "--allow-long-gaps",
    long_gaps=_long_gaps_flag, start="--start", end="--end", order="--order",
    duplicates="--duplicates", format="--format", resample="--resample",
    spike_band_hz="--spike-band", dayfirst=lambda v: "--dayfirst", date_format="--date-format",
    days="--days", min_segment_s="--min-segment", interp="--input-interp")
"""The command-line flag of each argument of :func:`govjax.data.readers.read_frequency` (a
callable: the words for the argument's value)."""
GVO_FLAGS = dict(
    column="--gvo-column", time_column="--gvo-time-column", unit="--gvo-unit",
    max_gap_s="--gvo-max-gap", start="--gvo-start", end="--gvo-end", stroke="--stroke",
    allow_long_gaps=None, long_gaps=None, tz=None, order=None, duplicates=None, format=None,
    resample=None, spike_band_hz=None, dayfirst=None, date_format=None)
"""The same for :func:`govjax.data.gvo.read_gvo` in ``govjax gvo`` / ``calibrate`` (None: the
command has no flag for it; the hint is dropped)."""
_KWARG = re.compile(r"(?<![\w\-.])([a-z][a-z_]*)=('[^']*'|\"[^\"]*\"|[^\s,;:)(/'\"]+)?")


def cli_words(msg: str, flags: dict = FREQUENCY_FLAGS) -> str:
    """A data-layer message with each Python argument it names (``unit='hz'``, ``column=``)
    said as the command's flag (``--unit hz``, ``--column``); an argument the command has no
    flag for (``flags[name] is None``) is dropped with its parentheses."""
    def sub(m):
        name, val = m.group(1), m.group(2)
        if name not in flags:
            return m.group(0)
        f = flags[name]
        if f is None:
            return "\0"
        v = (val or "").strip("'\"")
        if callable(f):
            return f(v)
        return f"{f} {v}" if v else f

    if None in flags.values():        # another reader's flags in the library's text: not ours
        msg = re.sub(r"\s*\(--[^()]*\)", "", msg)
    out = _KWARG.sub(sub, msg)
    out = re.sub(r"\(([^()]*--[^()]*)\)", lambda m: "(" + ", ".join(dict.fromkeys(
        p.strip() for p in m.group(1).split(","))) + ")", out)      # "(--x, --x)": once
    out = re.sub(r"(--[\w-]+(?: [\w./+-]+)?) \(\1\)", r"\1", out)   # "--x v (--x v)": once
    out = re.sub(r"\s*\([^()]*\0[^()]*\)", "", out)
    return out.replace("\0", "")


def add_reader_options(g) -> None:
    """The reader options beyond --column/--unit (shared by every command that reads data)."""
    g.add_argument("--format", choices=list(FORMATS), default="auto",
                   help="layout of the data (default: detected; see govjax data inspect)")
    g.add_argument("--time-column", help="time column to use (default: detected)")
    g.add_argument("--tz", help="time zone of times without an offset (default: UTC; Finnish "
                                "local time for the Fingrid layout)")
    g.add_argument("--dayfirst", action="store_true", default=False,
                   help="dates with day and month before the year are day first (02/01/2015 = "
                        "2 January); without it the data must decide (a day above 12), else "
                        "they are refused")
    g.add_argument("--date-format", metavar="FMT",
                   help="format of every time, as for strftime (e.g. '%%m/%%d/%%Y %%H:%%M:%%S' "
                        "for month first; default: ISO 8601, or detected and reported)")
    g.add_argument("--duplicates", choices=list(DUPLICATE_RULES), default="refuse",
                   help="rule for a time given twice with different values (default refuse)")
    g.add_argument("--order", choices=list(ORDER_RULES), default="refuse",
                   help="times that jump back: refuse (default) or sort")
    g.add_argument("--spike-band", type=float, nargs=2, metavar=("LO", "HI"),
                   default=list(SPIKE_BAND_HZ),
                   help="values outside LO..HI Hz are spikes, taken out (default 47.5 52.5)")
    g.add_argument("--resample", default="auto", metavar="S|auto|none",
                   help="resample faster data to S seconds, anti-aliased (auto: to 1 s when "
                        "sampled faster)")


def read_options(args) -> dict:
    """Keyword arguments of :func:`read_frequency` from parsed CLI options."""
    from ..data.records import DataError

    res = getattr(args, "resample", "auto")
    if isinstance(res, str) and res.lower() not in ("auto", "none", "no"):
        try:
            res = float(res)
        except ValueError:
            raise DataError(f"--resample {res!r}: give seconds, 'auto' or 'none'") from None
    return dict(format=getattr(args, "format", "auto"), column=getattr(args, "column", None),
                time_column=getattr(args, "time_column", None),
                unit=getattr(args, "unit", "auto") or "auto", tz=getattr(args, "tz", None),
                max_gap_s=getattr(args, "max_gap", 300.0),
                long_gaps="interpolate" if getattr(args, "allow_long_gaps", False) else "split",
                duplicates=getattr(args, "duplicates", "refuse"),
                order=getattr(args, "order", "refuse"),
                spike_band_hz=tuple(getattr(args, "spike_band", SPIKE_BAND_HZ)),
                resample=res, dayfirst=bool(getattr(args, "dayfirst", False)),
                date_format=getattr(args, "date_format", None))


def common_options(p: argparse.ArgumentParser) -> None:
    """--json and the progress bar switches, on every command."""
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--progress", dest="progress", action="store_true",
                   default=_progress_default(), help="show a progress bar (default: on a terminal)")
    p.add_argument("--no-progress", dest="progress", action="store_false")


def add_gvo_options(p: argparse.ArgumentParser):
    """The measured-GVO reading options (``gvo``, ``calibrate``); returns their group."""
    g = p.add_argument_group("measured GVO")
    g.add_argument("--gvo-column", help="GVO column (default: by name, e.g. 'gvo', 'opening')")
    g.add_argument("--gvo-time-column", help="time column of the GVO file")
    g.add_argument("--gvo-unit", choices=list(GVO_UNITS), default="auto",
                   help="pu (0..1 of stroke) or percent (default: detected, reported)")
    g.add_argument("--stroke", type=float, help="full stroke in the file's unit (e.g. mm)")
    g.add_argument("--gvo-max-gap", type=float, default=D.GVO_MAX_GAP_S, metavar="S",
                   help="interpolate GVO gaps up to S s; longer ones split it (default "
                        f"{D.GVO_MAX_GAP_S:g})")
    g.add_argument("--gvo-start", help="start of the GVO period (timestamp or seconds)")
    g.add_argument("--gvo-end", help="end of the GVO period")
    return g


def add_alignment_options(g) -> None:
    """How a measured GVO is put beside the simulation (``gvo --data``, ``calibrate``)."""
    g.add_argument("--settle", type=float, default=D.FIT_SETTLE_S, metavar="S",
                   help="settling time left out: the simulation starts S s before the GVO when "
                        "the frequency covers it, and its first S s are not compared "
                        f"(default {D.FIT_SETTLE_S:g})")
    g.add_argument("--jump", type=float, default=D.FIT_JUMP_PU, metavar="PU",
                   help="a GVO step larger than this in one output step is a setpoint change: "
                        f"a new offset from there (default {D.FIT_JUMP_PU:g} pu)")


def check_alignment_options(args) -> None:
    """--settle >= 0 s and --jump > 0 pu, named before any reading or simulating."""
    if not (math.isfinite(args.settle) and args.settle >= 0):
        raise CLIError(f"--settle {args.settle:g} must be >= 0 s (the settling time left out; "
                       f"default {D.FIT_SETTLE_S:g})")
    if not (math.isfinite(args.jump) and args.jump > 0):
        raise CLIError(f"--jump {args.jump:g} must be > 0 pu (a setpoint change is a GVO step "
                       f"larger than it; default {D.FIT_JUMP_PU:g})")


IMAGE_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg")


def add_force_option(p: argparse.ArgumentParser) -> None:
    """--force on every command that writes files."""
    p.add_argument("--force", action="store_true",
                   help="overwrite files that exist already (default: refuse, so that an "
                        "earlier run's results are never lost)")


def _check_parent(flag: str, path: str, create: bool = False) -> None:
    """The folder that will hold ``path`` exists (or, with ``create``, the first existing one
    above it) and is writable."""
    import os

    parent = os.path.dirname(os.path.abspath(path))
    if not create and not os.path.isdir(parent):
        raise CLIError(f"{flag} {path}: the folder {parent} does not exist: create it "
                       f"(mkdir -p {parent}) or choose another path")
    while not os.path.exists(parent):       # folders are created; the first existing one
        parent = os.path.dirname(parent)    # must be a writable folder
    if not os.path.isdir(parent):
        raise CLIError(f"{flag} {path}: {parent} is a file, not a folder: choose another path")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CLIError(f"{flag} {path}: cannot write into {parent} (no permission): choose a "
                       "folder you can write to")


def check_outputs(args, files=None, images=None, dirs=None) -> None:
    """Check every output path of a command BEFORE it computes (raises CLIError naming the
    option, the problem and the fix).

    ``files``: {flag: path} of single files; ``images``: the same for plots (the path must end
    in an image suffix, or the plotting library would add one); ``dirs``: {flag: (folder, names of the files the command writes into it)}. A path
    that is the wrong kind (a folder given for a file or the reverse) is refused; one that
    exists already is refused unless --force; the folder that would hold it must be writable."""
    import os

    force = bool(getattr(args, "force", False))
    items = [(f, p, False) for f, p in (files or {}).items()]
    items += [(f, p, True) for f, p in (images or {}).items()]
    for flag, path, image in items:
        if not path or path == "-":
            continue
        if os.path.isdir(path):
            raise CLIError(f"{flag} {path}: that is a folder; give a file name inside it "
                           f"(e.g. {os.path.join(path, 'out.png' if image else 'out')})")
        if image and os.path.splitext(path)[1].lower() not in IMAGE_SUFFIXES:
            raise CLIError(f"{flag} {path}: give an image file name ending in "
                           f"{', '.join(IMAGE_SUFFIXES)} (e.g. {path}.png)")
        if os.path.exists(path) and not force:
            raise CLIError(f"{flag} {path} exists already (an earlier result?): pass --force to "
                           "overwrite it, or choose another name")
        _check_parent(flag, path)
    for flag, (folder, names) in (dirs or {}).items():
        if not folder:
            continue
        if os.path.exists(folder) and not os.path.isdir(folder):
            raise CLIError(f"{flag} {folder}: that is a file, not a folder: give a folder")
        there = [n for n in names if os.path.exists(os.path.join(folder, n))]
        if there and not force:
            raise CLIError(f"{flag} {folder} holds {', '.join(there[:4])}"
                           + (f" and {len(there) - 4} more" if len(there) > 4 else "")
                           + " from an earlier run: pass --force to overwrite, or choose "
                             "another folder")
        _check_parent(flag, os.path.join(folder, "x"), create=True)
