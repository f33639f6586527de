"""The vocabularies and defaults that the parser shows, kept here (no JAX, pandas or
matplotlib) so that ``govjax --help`` and every command's help start fast.

Each is a copy of the library's own constant named beside it; tests/cli/test_startup.py checks
that every copy equals the library's, so the two cannot drift apart."""

FORMATS = ("auto", "fingrid", "dtu", "statnett", "csv", "parquet")   # data.pipeline.FORMATS
DUPLICATE_RULES = ("refuse", "first", "last", "mean")    # data.pipeline.DUPLICATE_RULES
ORDER_RULES = ("refuse", "sort")                          # data.pipeline.ORDER_RULES
SPIKE_BAND_HZ = (47.5, 52.5)                              # data.readers.SPIKE_BAND_HZ
GVO_UNITS = ("auto", "pu", "percent")                     # data.gvo.GVO_UNITS

FCR_PRODUCTS = ("fcr-d-down", "fcr-d-up", "fcr-n")        # sorted(analysis.fcr.PRODUCTS)
RAMP_READINGS = ("rate", "printed")                       # analysis.fcr.RAMP_READINGS
REQ4_INTEGRANDS = ("signed", "positive")                  # analysis.fcr.REQ4_INTEGRANDS
T_FME_S = 1.0                                             # analysis.fcr.T_FME_S
FCR_LOG_TESTS = ("sine", "steps", "ramps")                # analysis.fcr.logs.TESTS
BACKLASH_PU = 0.00029                                     # model.governor.Mechanics().by

TUNABLE = ("kp", "ki", "tf", "dead_zone", "floating_dead_zone", "bp")  # analysis.tuning
DEFAULT_PARAMS = ("kp", "ki", "tf", "floating_dead_zone")              # analysis.tuning
DEFAULT_BOUNDS = {"kp": (0.0, 10.0), "ki": (0.05, 5.0), "tf": (0.0, 5.0),   # analysis.tuning
                  "dead_zone": (0.0, 0.0005), "floating_dead_zone": (0.0, 0.001),
                  "bp": (0.02, 0.08)}

FIT_NAMES = ("ty", "by", "td", "kp", "ki", "bp", "tf", "dead_zone",         # analysis.calibrate
             "floating_dead_zone")
FIT_BOUNDS = dict(ty=(0.02, 2.0), by=(0.0, 0.005), td=(0.0, 0.5), kp=(0.0, 10.0),  # .BOUNDS
                  ki=(0.01, 5.0), bp=(0.005, 0.2), tf=(0.0, 10.0), dead_zone=(0.0, 0.001),
                  floating_dead_zone=(0.0, 0.002))
FIT_STARTS = 3                                            # analysis.calibrate.FitOptions
FIT_ITERATIONS = 40                                       # analysis.calibrate.FitOptions
PAPER_THRESHOLD = 1e-4                                    # analysis.gvo.PAPER_THRESHOLD

LIBRARY = {   # name here: (library module, name there, how to compare)
    "FORMATS": ("govjax.data.pipeline", "FORMATS", tuple),
    "DUPLICATE_RULES": ("govjax.data.pipeline", "DUPLICATE_RULES", tuple),
    "ORDER_RULES": ("govjax.data.pipeline", "ORDER_RULES", tuple),
    "SPIKE_BAND_HZ": ("govjax.data.readers", "SPIKE_BAND_HZ", tuple),
    "GVO_UNITS": ("govjax.data.gvo", "GVO_UNITS", tuple),
    "FCR_PRODUCTS": ("govjax.analysis.fcr", "PRODUCTS", lambda v: tuple(sorted(v))),
    "RAMP_READINGS": ("govjax.analysis.fcr", "RAMP_READINGS", tuple),
    "REQ4_INTEGRANDS": ("govjax.analysis.fcr", "REQ4_INTEGRANDS", tuple),
    "T_FME_S": ("govjax.analysis.fcr", "T_FME_S", float),
    "FCR_LOG_TESTS": ("govjax.analysis.fcr.logs", "TESTS", tuple),
    "BACKLASH_PU": ("govjax.model.governor", "Mechanics", lambda m: float(m().by)),
    "TUNABLE": ("govjax.analysis.tuning", "TUNABLE", tuple),
    "DEFAULT_PARAMS": ("govjax.analysis.tuning", "DEFAULT_PARAMS", tuple),
    "DEFAULT_BOUNDS": ("govjax.analysis.tuning", "DEFAULT_BOUNDS", dict),
    "FIT_NAMES": ("govjax.analysis.calibrate", "FIT_NAMES", tuple),
    "FIT_BOUNDS": ("govjax.analysis.calibrate", "BOUNDS", dict),
    "FIT_STARTS": ("govjax.analysis.calibrate", "FitOptions", lambda f: f().starts),
    "FIT_ITERATIONS": ("govjax.analysis.calibrate", "FitOptions", lambda f: f().iterations),
    "PAPER_THRESHOLD": ("govjax.analysis.gvo", "PAPER_THRESHOLD", float),
}
