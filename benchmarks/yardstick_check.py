"""The yardstick (benchmarks/yardstick.py, numba) against govjax.simulate on 3 h of the tests'
random frequency (tests/helpers.random_frequency, seed 3), at Table 1-2 and at a non-default
setting and plant (Kp 3, Ki 0.8, Tf 1 s, FDZ 2e-4 pu; Tw 2 s, M 8 s, D 0.8); dt 0.01 s, linear
input, GVO at 0.2 s, threshold 0. Prints each indicator's relative difference.

    PYTHONPATH=.:benchmarks:benchmarks/.deps python benchmarks/yardstick_check.py
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import yardstick  # noqa: E402
from govjax import GovernorParams, GridParams  # noqa: E402
from helpers import random_frequency, simulate  # noqa: E402

CASES = (({}, {}), (dict(kp=3.0, ki=0.8, floating_dead_zone=2e-4, tf=1.0),
                    dict(tw=2.0, m=8.0, d=0.8)))


def main() -> int:
    df = np.asarray(random_frequency(3 * 3600, seed=3))
    worst = 0.0
    for s, g in CASES:
        y = yardstick.run(df, s, **g)
        r = simulate(df, GovernorParams(**s), grid=GridParams(**g))
        for k in ("distance_pu", "freq_std_hz", "movements", "freq_mean_offset_hz"):
            a, b = float(getattr(r, k)), y[k]
            rel = abs(a / b - 1) if b else abs(a - b)
            worst = max(worst, rel)
            print(f"{str(s) or 'Table 1'} {str(g) or 'Table 2'} {k}: govjax {a!r} yardstick "
                  f"{b!r} rel {rel:.2e}")
    print(f"largest relative difference {worst:.2e}")
    return 0 if worst <= 1e-9 else 1


if __name__ == "__main__":
    raise SystemExit(main())
