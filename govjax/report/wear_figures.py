"""Figures of the wear figures: distance, amount and rainflow damage sums across settings."""

from __future__ import annotations

import numpy as np

from .figures import pyplot, save

MEASURES = ("distance", "amount", "D1", "D3", "D5")
"""The columns drawn, each in % of the default setting's."""
LABELS = {"distance": "distance", "amount": "amount (movements)", "D1": "damage m=1",
          "D3": "damage m=3", "D5": "damage m=5"}


def wear_across_settings(groups: dict, front: list, path, period: str):
    """Bars of each measure [% of the defaults] for each setting of each group (e.g. Table 3,
    Table 4: {name: [(label, {measure: pct})]}), and the front's points: each damage sum
    against the distance [% of the defaults]. ``period``: the data actually used (title)."""
    plt = pyplot()
    n = len(groups) + (1 if front else 0)
    fig, axes = plt.subplots(1, n, figsize=(6.2 * n, 5.2), squeeze=False)
    colours = dict(zip(MEASURES, ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd")))
    for ax, (name, rows) in zip(axes[0], groups.items()):
        x = np.arange(len(rows))
        w = 0.8 / len(MEASURES)
        for j, m in enumerate(MEASURES):
            ax.bar(x + (j - 2) * w, [r[1][m] for r in rows], w, color=colours[m], label=LABELS[m])
        ax.axhline(100, color="k", lw=0.6)
        ax.set_xticks(x, [r[0] for r in rows], rotation=35, ha="right", fontsize=8)
        ax.set_ylabel("% of the default setting's")
        ax.set_title(name)
        top = max(max(r[1][m] for m in MEASURES) for r in rows)
        ax.set_ylim(0, top * 1.3)
        ax.legend(fontsize=8, ncol=3, loc="upper left")
    if front:
        ax = axes[0][-1]
        d = np.array([p["distance"] for p in front])
        order = np.argsort(d)
        for m in MEASURES[1:]:
            ax.plot(d[order], np.array([p[m] for p in front])[order], "o-", ms=4,
                    color=colours[m], label=LABELS[m])
        lim = [0, max(d.max(), 100) * 1.1]
        ax.plot(lim, lim, color="0.6", lw=0.8, ls="--", label="= distance")
        ax.set_xlabel("distance [% of the default setting's]")
        ax.set_ylabel("% of the default setting's")
        ax.set_title("along the Pareto front (travel against frequency std)")
        ax.legend(fontsize=8, loc="upper left")
    fig.suptitle(f"GV wear across settings, {period}", fontsize=11)
    return save(fig, path)
