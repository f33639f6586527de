"""The calibration figure: measured against fitted GVO over a window and the residual (in the
style of paper Figure 4)."""

from __future__ import annotations

from typing import Optional

import numpy as np

from .figures import pyplot, save


def _window(t, window):
    if window is None:
        lo = t[0]
        hi = min(t[-1], lo + 600.0)
    else:
        lo, hi = t[0] + window[0], t[0] + window[0] + window[1]
    keep = (t >= lo) & (t <= hi)
    if not keep.any():
        raise ValueError(f"the plot window {window} s lies outside the fitted data "
                         f"(0 to {t[-1] - t[0]:g} s): choose a window inside it")
    return keep


def plot_calibration(result: dict, path, window: Optional[tuple] = None, title: str = "") -> str:
    """Measured and fitted GVO [% of stroke] and their difference over ``window`` = (start,
    length) [s] from the first fitted sample (default: its first 10 minutes). ``result``: a
    calibration result with ``traces`` (t_s, measured, fitted, before)."""
    plt = pyplot()
    tr = result["traces"]
    t = np.asarray(tr["t_s"], float)
    keep = _window(t, window)
    tt = t[keep] - t[0]
    unit, sc = ("min", 60.0) if tt[-1] - tt[0] > 900 else ("s", 1.0)
    x = tt / sc
    ym, yf = np.asarray(tr["measured"])[keep] * 100, np.asarray(tr["fitted"])[keep] * 100
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True,
                                 gridspec_kw=dict(height_ratios=[1.6, 1]))
    a1.plot(x, ym, lw=2.2, color="#98df8a", label="measured GVO")
    if "before" in tr:
        a1.plot(x, np.asarray(tr["before"])[keep] * 100, lw=0.7, color="#999999", ls="--",
                label=f"starting constants (RMS {result['rms_before_pu'] * 100:.4f} %)")
    fitted = ", ".join(f"{k} {v:.4g}" for k, v in result["fitted"].items())
    a1.plot(x, yf, lw=0.9, color="#d62728",
            label=f"fitted: {fitted} (RMS {result['rms_residual_pu'] * 100:.4f} %)")
    a1.set_ylabel("GVO [% of stroke]")
    a1.legend(fontsize=8, loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=3,
              frameon=False)
    a2.plot(x, ym - yf, lw=0.8, color="#555555")
    a2.axhline(0, color="k", lw=0.5)
    a2.set_ylabel("measured - fitted [% of stroke]")
    a2.set_xlabel(f"time from {tr.get('start') or 'the first fitted sample'} [{unit}]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    period = result.get("data", {})
    head = (f"{title}\n" if title else "") + (
        f"calibration on {period.get('fitted_from', '')} + {period.get('fitted_s', 0) / 60:.0f}"
        f" min (window shown: {tt[0]:g}-{tt[-1]:g} s)")
    fig.suptitle(head, fontsize=10, y=0.995)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return save(fig, path)
