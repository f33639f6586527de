"""Distance, amount and rainflow damage sums (m = 1, 3, 5) of the GVO across the Table 3 and
Table 4 settings and along a Pareto front, on the shared measured week (or a part of it).

Numerics: exact mode, dt 0.01 s, input interpolated between change points (auto), GVO at the
output step 0.2 s, threshold 1e-4 pu (the tables' threshold: movements and reversals smaller
than this are left out), open loop (the governor under study driven by the measured frequency).
The front: the settings of experiments/results/both_front.json (a front on the whole week).

    PYTHONPATH=. python experiments/wear_week.py   # the whole week (--start/--end for a part)

Writes experiments/results/wear_week.{json,md,png}.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from govjax import GovernorParams, Numerics, Study
from govjax.data import read_frequency, shared_data_path
from govjax.paper.tables import TABLE3, TABLE4
from govjax.report.wear_figures import MEASURES, wear_across_settings
from govjax.sim.wear import WearSpec

RESULTS = Path(__file__).resolve().parent / "results"


def figures(study, p, spec) -> dict:
    r = study.simulate(p, closed_loop=False, wear=spec)
    g = r.wear["gvo"]
    return dict(distance=r.distance_pu, amount=r.movements, cycles=g["cycles"],
                D1=g["damage_sum"]["1"], D3=g["damage_sum"]["3"], D5=g["damage_sum"]["5"],
                power_cycles=r.wear["power"]["cycles"], power_D3=r.wear["power"]["damage_sum"]["3"])


def pct(row: dict, ref: dict) -> dict:
    return {m: 100 * row[m] / ref[m] for m in MEASURES}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", default="2015-01-01")
    ap.add_argument("--end", default="2015-01-08")
    ap.add_argument("--front", default=str(RESULTS / "both_front.json"))
    ap.add_argument("--out", default=str(RESULTS / "wear_week"))
    a = ap.parse_args(argv)
    t0 = time.time()
    rec = read_frequency(shared_data_path()).slice(a.start, a.end)
    study = Study(rec, numerics=Numerics(threshold=1e-4))
    nu, why = study.numerics, study.reading.why
    spec = WearSpec(threshold=1e-4)
    ref = figures(study, GovernorParams(), spec)
    groups = {}
    for name, table in (("Table 3 (PI gains)", TABLE3), ("Table 4 (filters)", TABLE4)):
        groups[name] = [(r.label, figures(study, r.settings, spec)) for r in table]
    front = []
    if a.front and Path(a.front).exists():
        for pt in json.loads(Path(a.front).read_text())["points"]:
            f = figures(study, GovernorParams(**pt["settings"]), spec)
            front.append(dict(settings=pt["settings"], **f))
    period = f"{rec.start:%Y-%m-%d %H:%M} to {rec.end:%Y-%m-%d %H:%M} UTC"
    out = dict(period=period, input_interp=why,
               numerics=dict(dt_s=nu.dt, output_step_s=nu.output_step, threshold_pu=nu.threshold,
                             mode="exact", loop="open (measured frequency)"),
               default=ref, tables={k: [dict(label=l, **f, pct=pct(f, ref)) for l, f in v]
                                    for k, v in groups.items()},
               front=[dict(p, pct=pct(p, ref)) for p in front], seconds=round(time.time() - t0))
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out + ".json").write_text(json.dumps(out, indent=1))
    lines = [f"Wear across settings, {period}; dt 0.01 s, {why}, GVO at 0.2 s, threshold "
             "1e-4 pu, open loop. % of the default setting's.", "",
             "| setting | distance | amount | D1 | D3 | D5 | cycles |", "|---|---|---|---|---|---|---|"]
    for name, rows in out["tables"].items():
        lines.append(f"| **{name}** | | | | | | |")
        for r in rows:
            lines.append(f"| {r['label']} | " + " | ".join(f"{r['pct'][m]:.1f}" for m in MEASURES)
                         + f" | {r['cycles']:.0f} |")
    lines.append("| **front** | | | | | | |")
    for p in sorted(out["front"], key=lambda p: p["distance"]):
        s = p["settings"]
        lines.append(f"| Kp {s['kp']:.2f} Ki {s['ki']:.3f} Tf {s['tf']:.2f} fdz {s['floating_dead_zone']:.5f} | "
                     + " | ".join(f"{p['pct'][m]:.1f}" for m in MEASURES) + f" | {p['cycles']:.0f} |")
    lines.append("")
    lines.append(f"Default absolute: distance {ref['distance']:.3f} strokes, {ref['amount']:.0f} "
                 f"movements, {ref['cycles']:.0f} cycles, D1 {ref['D1']:.4g}, D3 {ref['D3']:.4g} "
                 f"pu^3, D5 {ref['D5']:.4g} pu^5.")
    Path(a.out + ".md").write_text("\n".join(lines) + "\n")
    wear_across_settings({k: [(l, pct(f, ref)) for l, f in v] for k, v in groups.items()},
                         [pct(p, ref) for p in front], a.out + ".png", period)
    print("\n".join(lines))
    print(f"{out['seconds']} s")


if __name__ == "__main__":
    main()
