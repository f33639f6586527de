"""Smooth mode against exact mode, and the cost and memory of gradients, over a month.

    python benchmarks/smooth_mode.py [--days 31] [--repeats 3] [--out benchmarks/results/smooth_mode.json]

Each case runs in its own subprocess (so that its peak resident memory, ru_maxrss, is its own),
on the same input: the embedded synthetic Nordic month (1 s samples, linear input), dt 0.01 s,
GVO at 0.2 s, open loop (distance, amount) and closed loop (frequency std) in one scan:

- exact: govjax.simulate, exact mode;
- smooth: the same in smooth mode (piecewise-quadratic relaxation, T = 1e-6 pu); also the
  square-root and softplus relaxations, to show why the quadratic one is the default;
- forward: value and the 3 x 5 Jacobian (distance, freq std, movements by kp, ki, tf, dead_zone,
  floating_dead_zone), forward mode;
- reverse: the same by checkpointed reverse mode;
- forward-scalar, reverse-scalar: the gradient of one scalar objective (distance + 1000 x freq
  std, what an optimiser differentiates) by the 5 settings.

Times are the median of --repeats runs after a first (compiling) run; compile time is reported
separately. Ratios are taken within one invocation (this machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CASES = ["exact", "smooth", "smooth-sqrt", "smooth-softplus", "forward", "reverse",
         "forward-scalar", "reverse-scalar"]


def child(case: str, days: float, repeats: int) -> dict:
    sys.path.insert(0, ROOT)
    import govjax
    from govjax import GovernorParams, data

    rec = data.synthetic_nordic(days=days)
    study = govjax.Study(rec, numerics=govjax.Numerics(input_interp="linear"))
    df, nu = study.inputs[0], study.numerics
    p = GovernorParams(kp=2.0, ki=10 / 12, tf=1.0, dead_zone=0.0001, floating_dead_zone=0.0002)

    if case.startswith(("forward", "reverse")):
        method = case.split("-")[0]
        # '-scalar': the gradient of one objective, distance + 1000 x freq std (an optimiser's)
        weights = {"distance_pu": 1.0, "freq_std_hz": 1000.0} if case.endswith("scalar") else None

        def run():
            return study.gradients(p, temperature=1e-6, method=method,
                                   weights=weights)["values"]
    else:
        mode = "exact" if case == "exact" else case

        def run():
            r = study.simulate(p, mode=mode, temperature=1e-6)
            return dict(distance_pu=r.distance_pu, freq_std_hz=r.freq_std_hz, movements=r.movements)

    t0 = time.perf_counter()
    values = run()
    first = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    steps = (df.size - 1) * round(1.0 / nu.dt)
    return dict(case=case, seconds=med, first_call_s=first, compile_s=max(first - med, 0.0),
                ns_per_step=med / steps * 1e9, steps=steps, values=values,
                peak_rss_gib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--days", type=float, default=31.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cases", nargs="+", default=CASES)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "smooth_mode.json"))
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.child, args.days, args.repeats)))
        return
    rows = []
    for case in args.cases:
        out = subprocess.run([sys.executable, __file__, "--child", case, "--days", str(args.days),
                              "--repeats", str(args.repeats)], capture_output=True, text=True,
                             check=True)
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
        r = rows[-1]
        print(f"{case:16s} {r['seconds']:8.2f} s  {r['ns_per_step']:7.1f} ns/step  compile "
              f"{r['compile_s']:5.1f} s  peak {r['peak_rss_gib']:.2f} GiB", flush=True)
    by = {r["case"]: r for r in rows}
    ratios = {}
    if "exact" in by and "smooth" in by:
        ratios["smooth_over_exact"] = by["smooth"]["seconds"] / by["exact"]["seconds"]
    for m in ("forward", "reverse", "forward-scalar", "reverse-scalar"):
        if m in by and "smooth" in by:
            ratios[f"{m}_gradient_over_smooth"] = by[m]["seconds"] / by["smooth"]["seconds"]
    for k, v in ratios.items():
        print(f"{k}: {v:.2f}")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(dict(days=args.days, repeats=args.repeats, dt_s=0.01, output_step_s=0.2,
                       input="synthetic Nordic month, linear between 1 s samples",
                       temperature_pu=1e-6, rows=rows, ratios=ratios), fh, indent=2)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
