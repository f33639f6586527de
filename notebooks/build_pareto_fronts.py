"""Write notebooks/pareto_fronts.ipynb (cells only) and optionally execute it in place.

    python notebooks/build_pareto_fronts.py [--execute]

The notebook shows the fronts computed on the measured week by experiments/run_week.py (read
from experiments/results/, committed) and runs a small live example (6 h of the synthetic
record, coarse numerics) so that the test suite can execute it in seconds.
"""

import sys
from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).resolve().parent
NB = HERE / "pareto_fronts.ipynb"

cells = []
md = lambda s: cells.append(nbf.v4.new_markdown_cell(s.strip()))  # noqa: E731
code = lambda s: cells.append(nbf.v4.new_code_cell(s.strip()))  # noqa: E731

md("""
# Pareto fronts: guide-vane travel against frequency quality

`govjax pareto` traces the trade-off between the **GV movement distance** (strokes, the governor
driven by the measured grid frequency, paper Section 2.1) and the **standard deviation of the
closed-loop Nordic frequency** (Hz, the grid model driven by the grid-inverse load disturbance,
paper Section 2.1.3), by gradient-based optimisation of the settings; `govjax tune` gives the
single best setting under a bound. Every figure below is from the **exact** simulator on the
whole record (dt 0.01 s, input interpolated between the data's change points, GVO counted at
0.2 s, frequency std over the 1 s samples); the optimiser itself works on a smooth, coarser proxy.

The first part reads the fronts that `experiments/run_week.py` computed on the measured week
(Statnett, 2015-01-01..07) and committed under `experiments/results/`. The last part runs a small
live example (6 h of the synthetic record) so that the notebook executes in seconds.
""")

code("""
import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

RESULTS = next((p / "experiments" / "results" for p in [Path.cwd(), *Path.cwd().parents]
                if (p / "experiments" / "results").is_dir()), None)
runs = {}
for what in ("pi", "filters", "filters-dz", "both"):
    f = RESULTS / f"{what}_front.json" if RESULTS else None
    if f is not None and f.exists():
        runs[what] = json.loads(f.read_text())
print("fronts found:", ", ".join(runs) or "none (run experiments/run_week.py)")
""")

md("""
## The fronts on the measured week

Four tunings: the PI gains alone (`kp, ki`, the knobs of the paper's Table 3), the filters alone
on Table 1's PI (`tf, floating_dead_zone`; and with the dead zone too, all of Table 4's knobs) and
PI and filters together (`kp, ki, tf, floating_dead_zone`, the CLI's default). The paper's
settings are marked on the same axes. Lower and to the left is better on both counts.
""")

code("""
LABELS = {"pi": "PI gains (kp, ki)", "filters": "filters (tf, fdz)",
          "filters-dz": "filters (tf, dz, fdz)", "both": "kp, ki, tf, fdz"}
COLORS = {"pi": "tab:red", "filters": "tab:orange", "filters-dz": "tab:brown",
          "both": "tab:blue"}
if runs:
    fig, ax = plt.subplots(figsize=(9, 6))
    for what, r in runs.items():
        x = [p["distance_pu"] for p in r["points"]]
        y = [p["freq_std_hz"] for p in r["points"]]
        ax.plot(x, y, "-o", ms=4, color=COLORS[what], label=f"front: {LABELS[what]}")
    r = next(iter(runs.values()))
    for q in r["paper"]:
        m = "*" if q["short"] == "default" else ("s" if q["table"] == 3 else "^")
        ax.scatter(q["distance_pu"], q["freq_std_hz"], marker=m, s=120 if m == "*" else 40,
                   color="black" if m == "*" else "gray", zorder=5)
        ax.annotate(q["short"], (q["distance_pu"], q["freq_std_hz"]), fontsize=7,
                    xytext=(4, -9), textcoords="offset points")
    d = r["default"]
    ax.axhline(d["freq_std_hz"], ls=":", color="k", lw=0.7)
    ax.axvline(d["distance_pu"], ls=":", color="k", lw=0.7)
    ax.set_xlabel("GV movement distance [strokes] (one week)")
    ax.set_ylabel("frequency standard deviation [Hz]")
    ax.set_title("Measured week: exact re-evaluation of every point (squares: Table 3, "
                 "triangles: Table 4, star: default)", fontsize=9)
    ax.set_xlim(0, 230)
    ax.set_ylim(0.041, 0.066)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    plt.show()
""")

md("""
### The points of the combined front, and what a user would pick

Each row is a setting you can deploy (`govjax simulate --kp ... --ki ... --tf ...
--floating-dead-zone ...` reproduces its figures). *Chosen* is the least GV travel among the
points whose frequency std is no worse than today's (the default's): same frequency quality,
less wear. Moving along the front to the left buys more wear reduction with a worse std.
""")

code("""
def table(r):
    rows = []
    for i, p in enumerate(r["points"]):
        s = p["settings"]
        rows.append(dict(point=i + 1, kp=s["kp"], ki=s["ki"], tf_s=s["tf"],
                         dead_zone_pu=s["dead_zone"], fdz_pu=s["floating_dead_zone"],
                         distance_strokes=p["distance_pu"], distance_pct=p["distance_pct"],
                         movements=p["movements"], freq_std_hz=p["freq_std_hz"],
                         freq_std_pct=p["freq_std_pct"], response_time_s=p["response_time_s"]))
    return pd.DataFrame(rows).set_index("point")

if "both" in runs:
    r = runs["both"]
    pd.set_option("display.precision", 4)
    display(table(r))
    c = r["chosen"]
    if c:
        print(f"chosen: {c['settings']}\\n  distance {c['distance_pct'] - 100:+.1f} %, "
              f"std {c['freq_std_pct'] - 100:+.2f} %, response time {c['response_time_s']:.0f} s")
""")

md("""
### Which paper settings does the front dominate?

A paper setting is *dominated* when a front point has no more travel and no worse std. Settings
outside the tuned space (e.g. the dead zone when it is not tuned) are compared all the same.
""")

code("""
if "both" in runs:
    r = runs["both"]
    rows = []
    for q, c in zip(r["paper"], r["paper_comparison"]):
        rows.append(dict(setting=q["short"], distance_pct=q["distance_pct"],
                         freq_std_pct=q["freq_std_pct"], in_space=q["in_space"],
                         dominated_by=",".join(str(i + 1) for i in c["dominated_by"]) or "-",
                         note=c.get("why_not_dominated", "")))
    display(pd.DataFrame(rows).set_index("setting"))
""")

md("""
### Baselines at the same number of full simulations

Random search and NSGA-II (pymoo) on the exact simulator got as many full simulations as the
gradient front used (its proxy work counted in full-simulation equivalents). Hypervolume in
relative units (distance and std as fractions of the default's), in the front's std range.
""")

code("""
for what, r in runs.items():
    hv = r.get("hypervolume", {}).get("values", {})
    if len(hv) > 1:
        cost = r["cost"]
        print(f"{LABELS[what]}: gradient front {hv['gradient']:.4f} "
              f"({cost['full_simulation_equivalents']:.0f} full-simulation equivalents, "
              f"{r['time_s']['front']:.0f} s)")
        for k, b in r["baselines"].items():
            print(f"  {b['method']}: {b['hypervolume']:.4f} ({b['simulations']} full simulations,"
                  f" {b['time_s']:.0f} s)")
""")

md("""
### Does a tuning carry over to other days?

`govjax tune --max-freq-std default --holdout-days 2` tunes on the first five days (the std bound
is the default's std on those days) and reports the exact figures of the tuned and the default
settings on the last two days, which the tuner never saw.
""")

code("""
rows = []
for what in ("pi", "filters", "filters-dz", "both"):
    f = RESULTS / f"{what}_tune_holdout.json" if RESULTS else None
    if f is None or not f.exists():
        continue
    t = json.loads(f.read_text())
    h = t["holdout"]
    rows.append(dict(tuned=LABELS[what],
                     tuning_distance_pct=100 + t["change_pct"]["distance"],
                     tuning_std_pct=100 + t["change_pct"]["freq_std"],
                     heldout_distance_pct=h["tuned"]["distance_pct"],
                     heldout_std_pct=h["tuned"]["freq_std_pct"]))
if rows:
    display(pd.DataFrame(rows).set_index("tuned"))
""")

md("""
## A live example (small data)

The same API on 6 h of the embedded synthetic record with coarse numerics (dt 0.05 s), a
6-point front with few iterations, whose point at the default's std is `govjax tune`'s: seconds
instead of minutes, and a rougher front than the week's above. The figures are not the week's.
""")

code("""
from govjax import Numerics, Study
from govjax.analysis import pareto
from govjax.analysis import tuning as tune
from govjax.data import synthetic_nordic
from govjax.report.figures import pareto_front

study = Study(synthetic_nordic(days=0.25, seed=7), numerics=Numerics(dt=0.05))
problem = tune.Problem(study, space=tune.Space.make(("kp", "ki", "floating_dead_zone")),
                       proxy=tune.Proxy(days=None, window_s=3 * 3600))
res = pareto.pareto(problem, n_points=6, iterations=16)
res["numerics"] = study.numerics_info()
import tempfile
png = Path(tempfile.mkdtemp()) / "live_front.png"
pareto_front(res, str(png), title="Live example: 6 h synthetic")
from IPython.display import Image
display(Image(str(png)))
# the chosen point is tune's (least travel with the std at most the default's, the same
# procedure as `govjax tune --max-freq-std default`): pareto ran it as the front's point there
best, ref = res["chosen"], res["default"]
if best:
    print("tuned:", {k: round(v, 5) for k, v in best["settings"].items()})
    print(f"distance {best['distance_pu']:.4f} strokes ({best['distance_pct'] - 100:+.2f} %), "
          f"std {best['freq_std_hz']:.6f} Hz ({best['freq_std_pct'] - 100:+.3f} %) against the "
          f"default's {ref['distance_pu']:.4f} strokes, {ref['freq_std_hz']:.6f} Hz on these 6 h")
""")

nb = nbf.v4.new_notebook()
nb["cells"] = cells
nb["metadata"]["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nb["metadata"]["language_info"] = {"name": "python"}

if __name__ == "__main__":
    if "--execute" in sys.argv:
        from nbclient import NotebookClient

        NotebookClient(nb, timeout=900, kernel_name="python3",
                       resources={"metadata": {"path": str(HERE)}}).execute()
    nbf.write(nb, NB)
    print(f"wrote {NB}")
