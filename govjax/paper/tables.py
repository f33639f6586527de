"""The settings and printed values of the paper's Tables 3 and 4 (Yang et al. 2016).

Table 3 prints K_i to three decimals; the formula columns come out to the printed digits only
with the exact twelfths (0.417 = 5/12, 0.833 = 10/12, 2.083 = 25/12), which are used here.
Percentages are relative to the default row (Table 1 settings, no filter).
"""

from __future__ import annotations

from typing import NamedTuple, Optional

from ..model.governor import GovernorParams


class PaperRow(NamedTuple):
    label: str
    settings: GovernorParams
    formula_pct: Optional[float]        # Table 3: D_y-2 (16); Table 4: (10)/(11)/(12)
    formula_df_pct: Optional[float]     # Table 4: (13)/(15); None where the paper prints none
    response_time_s: Optional[float]    # Table 3: T_r (17), first row absolute, others in %
    response_time_pct: Optional[float]
    distance_pct: float
    movements_pct: float
    mean_offset_pct: float
    std_pct: float


P = GovernorParams

# Absolute values of the default row (both tables)
DEFAULT_ABS = dict(formula_distance_table3=243.7, formula_distance_table4=696.3,
                   response_time_s=60.0, distance_pu=245.8, movements=73710,
                   freq_mean_offset_hz=1.552e-4, freq_std_hz=0.0429)

TABLE3 = [
    PaperRow("1: Kp 1.0, Ki 0.417", P(kp=1.0, ki=5 / 12), 100.00, None, 60.0, 100.00,
             100.00, 100.00, 100.00, 100.00),
    PaperRow("2: Kp 2.0, Ki 0.833", P(kp=2.0, ki=10 / 12), 186.89, None, None, 49.88,
             177.28, 122.12, 99.40, 96.39),
    PaperRow("3: Kp 5.0, Ki 2.083", P(kp=5.0, ki=25 / 12), 365.34, None, None, 19.64,
             322.58, 167.28, 99.04, 94.87),
    PaperRow("4: Kp 5.0, Ki 0.833", P(kp=5.0, ki=10 / 12), 194.13, None, None, 49.10,
             186.40, 179.89, 99.40, 95.28),
    PaperRow("5: Kp 5.0, Ki 0.417", P(kp=5.0, ki=5 / 12), 135.37, None, None, 98.20,
             130.22, 210.81, 99.98, 97.71),
    PaperRow("6: Kp 1.0, Ki 0.833", P(kp=1.0, ki=10 / 12), 189.11, None, None, 50.00,
             178.39, 110.75, 99.40, 98.37),
]

TABLE4 = [
    PaperRow("No filter", P(), 100.0, 100.0, None, None, 100.0, 100.0, 100.00, 100.0),
    PaperRow("Dead zone +-0.01 %", P(dead_zone=0.0001), 90.00, 87.29, None, None,
             90.4, 98.3, 156.92, 108.9),
    PaperRow("Dead zone +-0.02 %", P(dead_zone=0.0002), 80.00, 74.71, None, None,
             81.5, 95.6, 211.42, 117.9),
    PaperRow("Dead zone +-0.05 %", P(dead_zone=0.0005), 50.00, 39.10, None, None,
             56.8, 77.0, 385.53, 145.8),
    PaperRow("Floating dead zone 2x0.01 %", P(floating_dead_zone=0.0002), 90.00, 95.49, None, None,
             93.8, 81.4, 101.85, 103.7),
    PaperRow("Floating dead zone 2x0.02 %", P(floating_dead_zone=0.0004), 80.00, 88.15, None, None,
             81.4, 63.7, 98.80, 109.7),
    PaperRow("Floating dead zone 2x0.05 %", P(floating_dead_zone=0.0010), 50.00, 59.27, None, None,
             41.0, 19.6, 91.10, 133.8),
    PaperRow("Linear filter Tf 1.0 s", P(tf=1.0), 99.46, None, None, None, 99.3, 92.0, 100.02, 101.0),
    PaperRow("Linear filter Tf 2.0 s", P(tf=2.0), 97.88, None, None, None, 98.1, 88.4, 100.05, 102.8),
    PaperRow("Linear filter Tf 3.0 s", P(tf=3.0), 95.40, None, None, None, 96.5, 84.9, 100.09, 106.9),
]

TABLES = {3: TABLE3, 4: TABLE4}
