"""Time ``govjax calibrate`` on two hours of 1 s frequency and 0.2 s GVO (the target: under
2 minutes on a 2-core machine).

The case: a Nordic-like frequency (an AR(1) wander, a 60 s oscillation and white noise, std
0.04 Hz), the GVO the open-loop governor makes of it with hidden constants (Ty 0.4 s, By
0.0008 pu, Td 0.15 s; exact mode, dt 0.01 s, linear input interpolation, output step 0.2 s),
plus a 62 % offset, white noise 2e-5 pu and 0.01 % quantisation, written as CSV (percent) and
calibrated through the command line (``--fit ty,by,td``, default search), timed end to end
and for the fit alone.

    PYTHONPATH=. python benchmarks/calibrate.py [--hours 2] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

HIDDEN = dict(ty=0.40, by=0.0008, td=0.15)


def frequency(seconds: int, seed: int = 0) -> np.ndarray:
    """Frequency deviation [pu] every 1 s."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    a = np.exp(-1 / 120.0)
    x = lfilter([1.0], [1.0, -a], rng.standard_normal(seconds + 1))
    x = x / x.std() * 0.04
    t = np.arange(seconds + 1)
    x += 0.015 * np.sin(2 * np.pi * t / 60.0) + 0.002 * rng.standard_normal(t.size)
    return x / 50.0


def write_case(folder: Path, hours: float):
    from govjax.model.governor import GovernorParams, Mechanics
    from govjax.sim.drivers import simulate_gvo

    df = frequency(int(hours * 3600))
    y = 0.62 + np.asarray(simulate_gvo(df, GovernorParams(), mech=Mechanics(**HIDDEN)))  # linear
    y = y + 2e-5 * np.random.default_rng(1).standard_normal(y.size)
    y = np.round(y / 1e-4) * 1e-4
    t0 = pd.Timestamp("2024-03-01 08:00", tz="UTC")
    fp, gp = folder / "frequency.csv", folder / "gvo.csv"
    pd.DataFrame({"time": (t0 + pd.to_timedelta(np.arange(df.size), unit="s")).strftime(
        "%Y-%m-%dT%H:%M:%SZ"), "frequency_hz": 50 * (1 + df)}).to_csv(fp, index=False,
                                                                        float_format="%.5f")
    pd.DataFrame({"time": (t0 + pd.to_timedelta(np.arange(y.size) * 0.2, unit="s")).strftime(
        "%Y-%m-%dT%H:%M:%S.%fZ"), "gvo_percent": y * 100}).to_csv(gp, index=False,
                                                                  float_format="%.2f")
    return gp, fp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=2.0)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    from govjax.cli.app import main as govjax

    with tempfile.TemporaryDirectory() as d:
        gp, fp = write_case(Path(d), a.hours)
        buf = io.StringIO()
        t = time.perf_counter()
        with contextlib.redirect_stdout(buf):
            rc = govjax(["calibrate", str(gp), "--data", str(fp), "--fit", "ty,by,td", "--json"])
        wall = time.perf_counter() - t
    if rc != 0:
        raise SystemExit(rc)
    res = json.loads(buf.getvalue())
    out = dict(hours=a.hours, wall_s=wall, fit_s=res["cost"]["seconds"],
               simulations=res["cost"]["simulations"], hidden=HIDDEN, fitted=res["fitted"],
               ci95=res["ci95"], rms_residual_pu=res["rms_residual_pu"],
               rms_before_pu=res["rms_before_pu"], notes=res["notes"])
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{a.hours:g} h: calibrate {wall:.1f} s end to end ({out['fit_s']:.1f} s fit, "
              f"{out['simulations']} simulations)")
        for k, v in res["fitted"].items():
            print(f"  {k}: {v:.5g} (hidden {HIDDEN[k]:g}; 95 % {res['ci95'][k][0]:.4g} .. "
                  f"{res['ci95'][k][1]:.4g})")


if __name__ == "__main__":
    main()
