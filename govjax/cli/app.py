"""The ``govjax`` command line. Every command takes ``--json``; long runs show a progress bar on
stderr (so stdout stays clean JSON).

    govjax simulate   [--data PATH] [settings] [numerics] [--json]
    govjax reproduce  --table 3|4 [--data PATH] [numerics] [--out DIR] [--json]
    govjax spectrum   [--data PATH] [--out PNG] [--json]
    govjax trace      [--data PATH] [settings] [--at S] [--duration S] [--out PNG] [--json]
    govjax fcr        [settings] [--tw S] [--product fcr-n|fcr-d-up|fcr-d-down] [--plot PNG] [--json]
    govjax data inspect FILE... [--column NAME] [--unit hz|hz-deviation|mhz-deviation] [--json]
    govjax gvo        GVO_FILE [--plot PNG] [--data PATH --compare-plot PNG] [--json]
    govjax calibrate  GVO_FILE --data FREQ_FILE --fit ty,by,td [--out PLANT.toml] [--plot PNG]
    govjax report     [--data PATH] [--out DIR] [--quick] [--format-out html|md] [--pareto JSON]
    govjax plant show [--plant FILE] [--ty S ...] [--out FILE.toml] [--json]

Every command that simulates takes ``--plant FILE`` (docs/plant.md) and the flags ``--ty``,
``--by``, ``--td``, ``--tw``, ``--turbine-k``, ``--grid-m``, ``--grid-d``.

``--data`` takes a file (CSV/CSV.gz/Parquet), a folder of daily files, a .zip/.7z archive or a
quoted glob pattern, read by :func:`govjax.data.readers.read_frequency` (layouts: Fingrid, DTU,
Statnett, generic; see ``govjax data inspect``). Gaps longer than ``--max-gap`` split the
record into segments, simulated separately from steady state and summed.

Without ``--data`` the embedded synthetic Nordic month is used (seeded, calibrated to the
measured week of ``../shared/data``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from . import (calibrate, data, fcr, gvo, pareto, plant, report, reproduce, simulate,
               spectrum, trace, tune)
from .._json import jsonable
from .options import CLIError, NotMetError, UnstableError, cli_words, common_options

# one module per command, in the order ``govjax --help`` lists them; each has register(sub, common)
COMMANDS = (simulate, reproduce, spectrum, trace, fcr, data, gvo, report, tune, pareto, plant,
            calibrate)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="govjax", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="exit status: 0 done; 2 a bad input (the message names "
                                        "it and the fix); 3 unstable settings; 4 a bound or "
                                        "requirement that no setting found meets (the best found "
                                        "is still given); 1 an internal error (--debug shows "
                                        "it); 130 interrupted")
    ap.add_argument("--debug", action="store_true",
                    help="show the Python traceback of an unexpected error (any position)")
    ap.add_argument("--no-cache", action="store_true",
                    help="do not use the compilation cache for this run (folder: "
                         "$GOVJAX_CACHE_DIR, 'off' turns it off; default "
                         "$XDG_CACHE_HOME/govjax/jax or ~/.cache/govjax/jax)")
    sub = ap.add_subparsers(dest="command", required=True)
    for mod in COMMANDS:
        mod.register(sub, common_options)
    return ap


GLOBAL_FLAGS = ("--debug", "--no-cache")


def _cli_words(msg: str) -> str:
    """Error messages of the library name Python arguments; say the command-line flags."""
    return cli_words(msg)


def _one_line(msg: str) -> str:
    return " ".join(msg.split())


def _global_flags(argv):
    """(argv without the global flags, the flags given): they are read at any position."""
    argv = list(sys.argv[1:] if argv is None else argv)
    given = {f for f in GLOBAL_FLAGS if f in argv}
    return [a for a in argv if a not in GLOBAL_FLAGS], given


def main(argv=None) -> int:
    argv, flags = _global_flags(argv)
    ap = build_parser()
    args = ap.parse_args(argv)
    args.debug, args.no_cache = "--debug" in flags, "--no-cache" in flags
    from .cache import cache_dir, enable

    enable(None if args.no_cache else cache_dir())
    try:
        args.func(args)
    except UnstableError as e:
        if getattr(args, "json", False) in (True, "-"):
            print(json.dumps(jsonable(e.result), indent=2, allow_nan=False))
        print(f"govjax {args.command}: {_one_line(str(e))}", file=sys.stderr)
        return 3
    except NotMetError as e:
        if getattr(args, "json", False) in (True, "-"):
            print(json.dumps(jsonable(e.result), indent=2, allow_nan=False))
        print(f"govjax {args.command}: not met: {_one_line(str(e))}", file=sys.stderr)
        return 4
    except BrokenPipeError:     # the reader of stdout (e.g. head) has gone: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (ValueError, OSError, CLIError, ImportError) as e:
        if args.debug:
            raise
        print(f"govjax {args.command}: error: {_one_line(_cli_words(str(e)))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"govjax {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:   # noqa: BLE001 -- the one place that turns any failure into a line
        if args.debug:
            raise
        print(f"govjax {args.command}: internal error: {type(e).__name__}: {_one_line(str(e))} "
              "(run again with --debug to see the traceback, and report it)", file=sys.stderr)
        return 1
    return 0
