"""Tuning experiments on the measured week : fronts, single tunings, baselines, hold-out.

    PYTHONPATH=. python experiments/run_week.py --what both  [--baselines random]
    PYTHONPATH=. python experiments/run_week.py --what pi
    PYTHONPATH=. python experiments/run_week.py --what filters

``--what`` picks the tuned parameters: ``pi`` = kp, ki (PI settings alone, Table 3's knobs);
``filters`` = tf, floating_dead_zone (filters alone on Table 1's PI); ``filters-dz`` adds the
dead zone (all of Table 4's knobs: the dead zone sits inside the closed loop, where the exact
frequency std is very sensitive to it and the smooth proxy is a poor guide, see the results);
``both`` = kp, ki, tf, floating_dead_zone (the CLI's default). For each it writes to
experiments/results/<what>_*:

- ``front.json`` / ``front.png``: the 12-point Pareto front (``govjax pareto``'s result), the
  paper's settings, and (with --baselines) random search at the front's number of
  full simulations, with hypervolumes;
- ``tune_week.json``: ``govjax tune --max-freq-std default`` on the whole week;
- ``tune_holdout.json``: the same tuned on the first five days, with the exact figures of the
  tuned and the default settings on the last two (never used for tuning).

Numerics of every reported figure: exact mode, dt 0.01 s, the data's staircase interpolated
between change points (auto), GVO counted at 0.2 s, threshold 0, frequency std over the 1 s
samples. The optimiser's proxy: smooth mode, dt 0.05 s, 3 days in 6 h windows.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from govjax import cli

OUT = Path(__file__).resolve().parent / "results"
PARAMS = {"pi": "kp,ki", "filters": "tf,floating_dead_zone",
          "filters-dz": "tf,dead_zone,floating_dead_zone", "both": "kp,ki,tf,floating_dead_zone"}


def run_cli(argv):
    """Run one govjax command in-process (compiled functions are shared) and time it."""
    import contextlib
    import io

    t = time.time()
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = cli.main(argv)
    text = buf.getvalue()
    print(text, flush=True)
    if rc:
        raise SystemExit(f"govjax {' '.join(argv)} failed ({rc})")
    return text, time.time() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--what", choices=sorted(PARAMS), default="both")
    ap.add_argument("--data", default=None, help="measured week (default: the shared week)")
    ap.add_argument("--baselines", default="", help="random (for the front)")
    ap.add_argument("--skip", default="", help="comma list of steps to skip: front,week,holdout")
    args = ap.parse_args(argv)
    from govjax.data import shared_data_path

    data = args.data or str(shared_data_path())
    OUT.mkdir(parents=True, exist_ok=True)
    stem = OUT / args.what
    skip = set(s for s in args.skip.split(",") if s)
    common = ["--data", data, "--params", PARAMS[args.what], "--progress"]
    log = {}
    if "front" not in skip:
        argv_f = ["pareto", *common, "--points", "12", "--json", f"{stem}_front.json",
                  "--plot", f"{stem}_front.png"]
        if args.baselines:
            argv_f += ["--baselines", args.baselines]
        _, log["front_wall_s"] = run_cli(argv_f)
    if "week" not in skip:
        text, log["tune_week_wall_s"] = run_cli(["tune", *common, "--max-freq-std", "default",
                                                 "--json"])
        Path(f"{stem}_tune_week.json").write_text(text)
    if "holdout" not in skip:
        text, log["tune_holdout_wall_s"] = run_cli(["tune", *common, "--max-freq-std", "default",
                                                    "--holdout-days", "2", "--json"])
        Path(f"{stem}_tune_holdout.json").write_text(text)
    print(json.dumps(log), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
