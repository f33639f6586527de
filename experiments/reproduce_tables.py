"""Reproduce the paper's Tables 3 and 4 on the measured week of ../shared/data.

    python experiments/reproduce_tables.py

Writes into experiments/results/: tableN_<interp>.md / .json / .png for N = 3, 4 and the input
interpolations ``change-point`` (the default for these ~10 s staircase data) and ``linear``
(between the 1 s samples), and tables.md, all of them together; the same as
``python experiments/make_results.py --only tables`` (which also rewrites README.md's tables).

Numerics: exact mode, dt 0.01 s, GVO counted at 0.2 s, movement threshold 1e-4 pu, frequency
statistics at the 1 s input samples (govjax.paper.reproduce.REPRODUCE_NUMERICS).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from make_results import RESULTS, produce_tables  # noqa: E402

if __name__ == "__main__":
    produce_tables(RESULTS, quick=False)
