"""The names and defaults of govjax, in one place, with nothing heavy imported.

Every layer takes its vocabularies (the setting names, the reader's rules, the FCR products,
the tuner's box) and its defaults (the integration step, the output step, the gap limit, the
tuner's iterations ...) from here, and so does the command line: its ``--help`` shows these
very values without importing JAX, NumPy or pandas, and no copy can drift from the library.

Physical defaults (Tables 1-2 of the paper) stay with their pytrees (``model.governor``,
``model.grid``); only their names are here.
"""

from __future__ import annotations

# ---------------------------------------------------------------- settings and constants
TABLE1_SETTINGS = dict(kp=1.0, ki=5.0 / 12.0, bp=0.04, tf=0.0, dead_zone=0.0,
                       floating_dead_zone=0.0)
"""The paper's default settings (Table 1; every filter off): ``GovernorParams()``."""
TABLE1_ACTUATOR = dict(ty=0.25, by=0.00029, td=0.097)
"""The paper's actuator (Table 1): ``Mechanics()``."""
TABLE2_GRID = dict(k=0.4, tw=1.5, m=13.0, d=0.5, tp=0.1)
"""The paper's plant and grid (Table 2; tp is govjax's noise pole): ``GridParams()``."""
SETTING_NAMES = ("kp", "ki", "bp", "tf", "dead_zone", "floating_dead_zone")
"""Fields of ``GovernorParams``, in order: the settings a plant owner can change."""
ACTUATOR_NAMES = ("ty", "by", "td")
"""Fields of ``Mechanics``: servo lag, backlash, delay."""
GRID_NAMES = ("k", "tw", "m", "d", "tp")
"""Fields of ``GridParams``: plant gain, water time constant, inertia, damping, noise pole."""
UNITS = {"kp": "pu/pu", "ki": "1/s", "bp": "pu/pu", "tf": "s", "dead_zone": "pu",
         "floating_dead_zone": "pu", "ty": "s", "by": "pu", "td": "s", "tw": "s", "k": "pu",
         "m": "s", "d": "pu", "tp": "s"}
"""The unit of every setting and constant."""

# ---------------------------------------------------------------- numerics
DT_S = 0.01
"""Integration step [s]."""
OUTPUT_STEP_S = 0.2
"""Step at which the GVO is sampled for the movement indicators [s]."""
INPUT_INTERPS = ("auto", "hold", "linear", "change-point")
"""Readings of a record between its samples; ``auto`` decides on the record."""
INPUT_INTERP = "auto"
THRESHOLD_PU = 0.0
"""Movements shorter than this [pu] are noise (``simulate``)."""
PAPER_THRESHOLD_PU = 1e-4
"""The threshold of the paper's tables and of a measured GVO's sweep [pu]."""
MODES = ("exact", "smooth")
TEMPERATURE_PU = 1e-6
"""Corner width of smooth mode [pu]."""
GRAD_METHODS = ("forward", "reverse")
GRAD_WRT = ("kp", "ki", "tf", "dead_zone", "floating_dead_zone")
"""What ``--grad`` differentiates with respect to by default."""
WEAR_EXPONENTS = (1.0, 3.0, 5.0)
"""S-N exponents m of the rainflow damage sums."""

# ---------------------------------------------------------------- records
FORMATS = ("auto", "fingrid", "dtu", "statnett", "csv", "parquet")
DUPLICATE_RULES = ("refuse", "first", "last", "mean")
ORDER_RULES = ("refuse", "sort")
LONG_GAP_RULES = ("split", "refuse", "interpolate")
SPIKE_BAND_HZ = (47.5, 52.5)
"""Plausible band [Hz]: outside it a sample is a spike (Nordic grid code: generators may trip
below 47.5 Hz and above 51.5-52.5 Hz, so a measured value outside is a glitch)."""
MAX_GAP_S = 300.0
"""Gaps up to this [s] are interpolated; longer ones split the record."""
MIN_SEGMENT_S = 60.0
"""Segments shorter than this [s] are not simulated by default: the start from steady state
would dominate them (the PI integrator's time constant is Kp / Ki = 2.4 s, the grid's
M / D = 26 s)."""
SYNTHETIC_DAYS = 31.0
"""Length of the embedded synthetic record [days]."""
FREQUENCY_UNITS = ("hz", "hz-deviation", "mhz-deviation")
"""Units of a frequency column (``auto``: detected from the values)."""
GVO_UNITS = ("auto", "pu", "percent")
GVO_MAX_GAP_S = 10.0
"""GVO gaps up to this [s] are interpolated."""

# ---------------------------------------------------------------- tuning
TUNABLE = ("kp", "ki", "tf", "dead_zone", "floating_dead_zone", "bp")
"""Parameters the tuner can change (``bp`` only when asked: it sets the regulating strength)."""
DEFAULT_PARAMS = ("kp", "ki", "tf", "floating_dead_zone")
DEFAULT_BOUNDS = {"kp": (0.0, 10.0), "ki": (0.05, 5.0), "tf": (0.0, 5.0),
                  "dead_zone": (0.0, 0.0005), "floating_dead_zone": (0.0, 0.001),
                  "bp": (0.02, 0.08)}
"""Default box [lo, hi] of each tuned parameter, in its own units."""
TUNE_ITERATIONS = 40
PARETO_ITERATIONS = 30
PARETO_POINTS = 12
PROXY_DT_S = 0.05
PROXY_DAYS = 3.0
PROXY_WINDOW_S = 6 * 3600.0
OBJECTIVES = ("distance", "amount", "damage:M")

# ---------------------------------------------------------------- calibration
FIT_NAMES = ("ty", "by", "td", "kp", "ki", "bp", "tf", "dead_zone", "floating_dead_zone")
FIT_BOUNDS = dict(ty=(0.02, 2.0), by=(0.0, 0.005), td=(0.0, 0.5), kp=(0.0, 10.0),
                  ki=(0.01, 5.0), bp=(0.005, 0.2), tf=(0.0, 10.0), dead_zone=(0.0, 0.001),
                  floating_dead_zone=(0.0, 0.002))
FIT_STARTS = 3
FIT_ITERATIONS = 40
FIT_SETTLE_S = 300.0
"""Time left out after the GVO's start and after each setpoint jump [s]."""
FIT_JUMP_PU = 0.005
"""A GVO step larger than this between samples [pu] is a setpoint change."""

# ---------------------------------------------------------------- FCR
FCR_PRODUCTS = ("fcr-d-down", "fcr-d-up", "fcr-n")
RAMP_READINGS = ("rate", "printed")
"""Tab. 4's ramp times: "rate" (reading A, each ramp from its rate and target) or "printed"
(reading B, the printed end times, i.e. rates 0.145, 0.375, 0.475 Hz/s for ramps 1, 7, 8)."""
REQ4_INTEGRANDS = ("signed", "positive")
"""Req. 4's integrand: "signed" (the formula, the digest's reading) or "positive" (the prose:
only the energy exceeding the reference)."""
T_FME_S = 1.0
"""T_FME, the frequency-measurement lag F_FME = 1/(1 + s T_FME) of an internally injected test
signal (§4.4, Eq. 33; the document's default 1 s) [s]."""
FCR_LOG_TESTS = ("sine", "steps", "ramps")
