"""Rank correlation of the smooth damage proxy against the exact rainflow damage sum.

Random settings inside the tuner's default box (kp, ki log-scaled, tf, floating dead zone;
govjax.analysis.tuning.space.DEFAULT_BOUNDS) on a few hours of the shared measured week:

- exact: exact mode, dt 0.01 s, rainflow of the open-loop GVO at the output step 0.2 s,
  threshold 0 (``simulate(..., wear=True)``);
- proxy: smooth mode, temperature 1e-6 pu, dt 0.05 s (the tuner's proxy step), output step
  0.2 s, ``damage_exponent`` M (``SimResult.damage_proxy``).

Both on the change-point-interpolated input. Prints Spearman's rho (scipy.stats.spearmanr) of
proxy against exact for M = 1, 3, 5 and writes the figures to experiments/results/.

    PYTHONPATH=. python experiments/wear_proxy_rank.py --hours 3 --settings 50
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

from govjax import GovernorParams, Study
from govjax.analysis.tuning.space import DEFAULT_BOUNDS
from govjax.data import read_frequency, shared_data_path

EXPONENTS = (1.0, 3.0, 5.0)


def random_settings(n: int, seed: int = 0) -> list:
    rng = np.random.default_rng(seed)
    b = DEFAULT_BOUNDS
    u = rng.uniform(0.02, 1.0, size=(n, 4))
    ki = np.exp(np.log(b["ki"][0]) + u[:, 1] * np.log(b["ki"][1] / b["ki"][0]))
    return [GovernorParams(kp=float(b["kp"][1] * u[i, 0]), ki=float(ki[i]),
                           tf=float(b["tf"][1] * u[i, 2]),
                           floating_dead_zone=float(b["floating_dead_zone"][1] * u[i, 3]))
            for i in range(n)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=3.0)
    ap.add_argument("--start", default="2015-01-02T06:00")
    ap.add_argument("--settings", type=int, default=50)
    ap.add_argument("--out", default="experiments/results/wear_proxy_rank.json")
    a = ap.parse_args(argv)
    rec = read_frequency(shared_data_path())
    t0 = rec.slice(a.start).start
    rec = rec.slice(a.start, str(t0 + np.timedelta64(int(a.hours * 3600), "s")))
    exact = Study(rec)
    proxy, why = exact.with_numerics(dt=0.05), exact.reading.why
    rows, t_start = [], time.time()
    for p in random_settings(a.settings):
        w = exact.simulate(p, closed_loop=False, wear=True).wear["gvo"]
        row = dict(settings=p._asdict(), exact={k: w["damage_sum"][f"{m:g}"]
                                               for k, m in zip("135", EXPONENTS)},
                   cycles=w["cycles"], proxy={})
        for m in EXPONENTS:
            r = proxy.simulate(p, closed_loop=False, mode="smooth", temperature=1e-6,
                               damage_exponent=m)
            row["proxy"][f"{m:g}"] = r.damage_proxy
        rows.append(row)
    rho = {f"{m:g}": float(spearmanr([r["exact"][f"{m:g}"] for r in rows],
                                     [r["proxy"][f"{m:g}"] for r in rows]).statistic)
           for m in EXPONENTS}
    out = dict(spearman=rho, settings=len(rows), period=[str(rec.start), str(rec.end)],
               input_interp=why, exact=dict(dt_s=0.01, output_step_s=0.2, threshold_pu=0.0,
                                            mode="exact", counting="rainflow"),
               proxy=dict(dt_s=0.05, output_step_s=0.2, mode="smooth", temperature_pu=1e-6),
               seconds=round(time.time() - t_start, 1), rows=rows)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=1))
    print(json.dumps({k: out[k] for k in ("spearman", "settings", "period", "seconds")}))


if __name__ == "__main__":
    main()
