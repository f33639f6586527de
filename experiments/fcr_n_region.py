"""Where the linear FCR-N checks hold over (Kp, Ki) (bp 0.04, no filters, Table 1 actuator,
T_FME 1 s): each cell prints Req. 8 stability margin / Req. 9 performance margin / Req. 1
static-activation margin (the closed-form settling of the droop loop over the 5 min holds; >= 0
passes). Encirclements are not shown (the high-Ki corner has unstable poles).

    PYTHONPATH=. python experiments/fcr_n_region.py
"""

from govjax import GovernorParams as P
from govjax.analysis import tuning as T

KPS = [0, 0.5, 1, 2, 3, 4, 5, 6, 8, 10]
KIS = [0.05, 0.1, 0.2, 0.3, 5 / 12, 0.6, 10 / 12, 1.2, 25 / 12, 5.0]


def main() -> int:
    cons = T.Constraints(fcr="fcr-n")
    print("kp\\ki " + " ".join(f"{k:>16.3f}" for k in KIS))
    for kp in KPS:
        row = []
        for ki in KIS:
            lin = T.check_constraints(P(kp=kp, ki=ki), cons, simulated_fcr=False)["fcr"]["linear"]
            row.append(f"{lin['stability_margin']:+.2f}/{(lin['performance_margin'] or 0):+.2f}/"
                       f"{lin['static_activation_margin']:+.3f}")
        print(f"{kp:5.1f} " + " ".join(f"{r:>16}" for r in row))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
