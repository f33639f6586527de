"""One exact setting on half a synthetic day: CPU ns per integration step, best of 3.

Run it once per source tree to compare two commits side by side, alternating:

    for i in 1 2 3; do
      PYTHONPATH=/path/to/old/checkout python benchmarks/compare/one_setting.py
      PYTHONPATH=. python benchmarks/compare/one_setting.py
    done

dt 0.01 s, linear input between the 1 s samples, GVO at 0.2 s, defaults (Table 1); the
distance printed beside the time shows whether the two trees compute the same thing.
"""

import time

import govjax
from govjax import GovernorParams, Numerics
from govjax.data import synthetic_nordic

df = synthetic_nordic(days=0.5, seed=3).df
nu = Numerics(input_interp="linear")
govjax.simulate(df[:7201], GovernorParams(), numerics=nu)  # compile
best = float("inf")
for _ in range(3):
    t0 = time.process_time()
    r = govjax.simulate(df, GovernorParams(), numerics=nu)
    best = min(best, time.process_time() - t0)
print(f"{best / ((df.size - 1) * 100) * 1e9:.2f} ns/step, distance {r.distance_pu!r}")
