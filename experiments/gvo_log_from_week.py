"""Write a synthetic GVO log for the README's "Your own plant" example: the guide-vane opening
that a unit with hidden actuator constants would have logged while the shared measured week's
frequency drove it (paper Figure 4: the open-loop governor).

    PYTHONPATH=. python experiments/gvo_log_from_week.py OUT.csv [--start ISO] [--hours 2]

How the log is made (the numbers the README quotes):
- the frequency: the shared week (``govjax.data.shared_data_path()``), read by the command
  line's reader (``read_frequency``) over [start - 30 min, start + hours) (the governor starts
  at rest at the first sample; the log starts 30 min later, in the state a running unit has),
  read between change points as ``calibrate`` reads these ~10 s staircase data (the auto
  reading of a ``Study``);
- the unit: settings in service Kp 2, Ki 10/12, bp 0.04 (``IN_SERVICE``), hidden actuator
  constants Ty 0.45 s, By 0.0007 pu, Td 0.13 s (``HIDDEN``); exact mode, dt 0.01 s, GVO at
  0.2 s (``simulate_gvo``);
- the log: 58 % opening plus the simulated movement, a setpoint change of +3 % after the first
  hour, white noise of 2e-5 pu, quantised to 0.01 % and written in percent with UTC stamps
  every 0.2 s (columns ``time``, ``gvo_percent``).
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from govjax.data import shared_data_path
from govjax.data.readers import read_frequency
from govjax.model.governor import GovernorParams, Mechanics
from govjax.sim.drivers import simulate_gvo
from govjax.sim.study import Study

IN_SERVICE = GovernorParams(kp=2.0, ki=10 / 12, bp=0.04)
HIDDEN = Mechanics(ty=0.45, by=0.0007, td=0.13)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--start", default="2015-01-02 08:00")
    ap.add_argument("--hours", type=float, default=2.0)
    args = ap.parse_args(argv)
    t0 = pd.Timestamp(args.start, tz="UTC")
    warm = 1800.0
    rec = read_frequency(shared_data_path(), start=t0 - pd.Timedelta(seconds=warm),
                         end=t0 + pd.Timedelta(hours=args.hours))
    study = Study(rec)
    nu, used = study.numerics, study.reading.used
    y = np.asarray(simulate_gvo(study.inputs[0], IN_SERVICE, interval_s=rec.interval_s,
                                numerics=nu, mech=HIDDEN))
    t = np.arange(y.size) * nu.output_step - warm
    y, t = y[t >= 0], t[t >= 0]
    y = 0.58 + y + np.where(t >= 3600.0, 0.03, 0.0)
    y = y + 2e-5 * np.random.default_rng(1).standard_normal(y.size)
    y = np.round(y / 1e-4) * 1e-4
    stamps = (t0 + pd.to_timedelta(t, unit="s")).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    pd.DataFrame({"time": stamps, "gvo_percent": 100 * y}).to_csv(args.out, index=False,
                                                                  float_format="%.2f")
    print(f"wrote {args.out}: {y.size} samples from {t0} ({used} input, "
          f"{rec.interval_s:g} s frequency)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
