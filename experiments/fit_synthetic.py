"""Regenerate govjax/data/resources/nordic_synthetic.json from the shared measured week.

    PYTHONPATH=. python experiments/fit_synthetic.py [--path CSV] [--dry-run]

The week (Statnett, 1 s stamps, values published about every 10 s and held) is loaded with
govjax.data.load_frequency (its six short gaps interpolated) and change-point interpolated
(the change-point reading, ``govjax.data.decide(rec, "change-point")``) before the fit: the raw staircase would put
its 10 s steps into the spectrum. Only the fitted coefficients are written, never the data.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


from govjax import data

OUT = Path(__file__).resolve().parents[1] / "govjax" / "data" / "resources" / data.RESOURCE


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--path", help="measured week (default: govjax.data.shared_data_path())")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--dry-run", action="store_true", help="print, do not write")
    args = ap.parse_args(argv)
    path = Path(args.path) if args.path else data.shared_data_path()
    if path is None:
        print("no shared data: set GOVJAX_SHARED or pass --path", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    rec = data.load_frequency(path)
    t_load = time.perf_counter() - t0
    reading = data.decide(rec, "change-point")
    df_cp, used = reading.input_of(rec), reading.why
    hz_cp = data.F0 + data.F0 * df_cp
    src = (f"{path.name} (Statnett via glavind/GridFrequency, 2015-01-01..07 UTC, 1 s stamps, "
           "change-point interpolated)")
    coef = data.fit_synthetic_coefficients(hz_cp, rec.interval_s, f_lo=1.0 / (7 * 86400.0),
                                           source=src)
    print(f"loaded {rec.n} samples in {t_load:.2f} s; {used}")
    print(f"raw week:   mean offset {rec.hz.mean() - 50:+.6f} Hz, std {rec.hz.std():.6f} Hz, "
          f"dominant period {data.dominant_period_s(rec):.1f} s "
          f"(band {data.OSCILLATION_BAND_S} s); up to 1000 s: "
          f"{data.dominant_period_s(rec, band_s=(10, 1000)):.1f} s")
    print(f"fitted (change-point week): mean offset {coef['mean_offset_hz']:+.6f} Hz, std "
          f"{coef['std_hz']:.6f} Hz, dominant period {coef['dominant_period_s']:.1f} s")
    print(f"continuum: {len(coef['psd'])} non-empty of {coef['n_bins']} log bins, "
          f"{coef['band_edges_hz'][0]:.3g}..{coef['band_edges_hz'][1]:.3g} Hz")
    print(f"lines (> {coef['line_factor']:g} x continuum, periods {coef['line_band_s']} s):")
    for ln in coef["lines"]:
        print(f"  {ln['period_s']:8.2f} s  {ln['amplitude_hz'] * 1000:.3f} mHz")
    syn = data.synthetic_nordic(days=31, seed=2012) if Path(args.out).exists() else None
    if not args.dry_run:
        Path(args.out).write_text(json.dumps(coef, indent=1) + "\n")
        print(f"wrote {args.out}")
        syn = data.synthetic_nordic(days=31, seed=2012)
    if syn is not None:
        print(f"synthetic month (seed 2012): std {syn.hz.std():.6f} Hz, mean offset "
              f"{syn.hz.mean() - 50:+.6f} Hz, dominant period {data.dominant_period_s(syn):.1f} s"
              f"; up to 1000 s: {data.dominant_period_s(syn, band_s=(10, 1000)):.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
