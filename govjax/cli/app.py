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
import sys

from . import (calibrate, data, fcr, gvo, pareto, plant, report, reproduce, simulate,
               spectrum, trace, tune)
from .options import CLIError, cli_words, common_options

# one module per command, in the order ``govjax --help`` lists them; each has register(sub, common)
COMMANDS = (simulate, reproduce, spectrum, trace, fcr, data, gvo, report, tune, pareto, plant,
            calibrate)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="govjax", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    for mod in COMMANDS:
        mod.register(sub, common_options)
    return ap


def _cli_words(msg: str) -> str:
    """Error messages of the library name Python arguments; say the command-line flags."""
    return cli_words(msg)


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        args.func(args)
    except (ValueError, OSError, CLIError, ImportError) as e:
        print(f"govjax {args.command}: error: {_cli_words(str(e))}", file=sys.stderr)
        return 2
    return 0


