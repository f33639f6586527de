"""Measured prequalification test logs: read, check against the logging rules, and evaluate by the
same code as the simulated tests; and write the simulated tests in the same format.

A log is a CSV file with a header row and the columns ``time_s``, ``frequency_hz`` and either
``power_mw`` (with the unit's rated power) or ``power_pu`` (pu of rated power). The power is
normalised by the droop bp (dP_th = (df_FCR / 50) / bp) and the rated power; only differences of
power count, so the offset (the operating point) may be anything.
"""

from __future__ import annotations

import os
from typing import NamedTuple, Optional

import numpy as np

from .assessment import (frequency_requirements, linearity_requirement, ramp_requirements,
                         step_requirements)
from .linear import frequency_grid
from .products import F0, PERIODS, RAMP_START_HZ, STATIONARY_PERIODS, T_FME_S, Product, product
from .ramps import evaluate_ramps, ramp_times
from .signals import evaluate_sines, evaluate_step_sequence, fit_sine, interpolate_response
from ...defaults import FCR_LOG_TESTS as TESTS

MIN_RATE_HZ = {"fcr-n": 5.0, "fcr-d-up": 10.0, "fcr-d-down": 10.0}
"""Logging (§4.3): at least 5 samples/s for FCR-N, 10 for FCR-D."""
FREQUENCY_RESOLUTION_HZ = 0.005
"""Logging (§4.1-4.2): frequency resolution 5 mHz or finer."""
PERIOD_SNAP = 0.02
"""A period estimated from the frequency within 2 % of a period of Tab. 6 is taken as that one."""


class TestLog(NamedTuple):
    """One log file, power in pu of rated power."""

    path: str
    t: np.ndarray
    """time [s]"""
    f_hz: np.ndarray
    """frequency [Hz] (the test signal)"""
    p_pu: np.ndarray
    """active power [pu of rated power]"""


def read_log(path: str, rated_mw: Optional[float] = None) -> TestLog:
    """A CSV test log (``time_s``, ``frequency_hz``, ``power_mw`` or ``power_pu``)."""
    with open(path) as fh:
        header = [h.strip().lower() for h in fh.readline().strip().split(",")]
    need = {"time_s", "frequency_hz"}
    if not need <= set(header) or not ({"power_mw", "power_pu"} & set(header)):
        raise ValueError(f"{path}: the header must name time_s, frequency_hz and power_mw or "
                         f"power_pu (found {', '.join(header)})")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    col = {h: data[:, k] for k, h in enumerate(header)}
    if "power_pu" in col:
        p = col["power_pu"]
    else:
        if rated_mw is None or not rated_mw > 0:
            raise ValueError(f"{path} logs power in MW: give the unit's rated power (--rated-mw)")
        p = col["power_mw"] / rated_mw
    t = col["time_s"]
    if t.size < 3 or not np.all(np.diff(t) > 0):
        raise ValueError(f"{path}: time_s must increase strictly (at least 3 samples)")
    return TestLog(path, t, col["frequency_hz"], p)


def write_log(path: str, t, f_hz, p_pu, rated_mw: Optional[float] = None) -> str:
    """Write a log in ``read_log``'s format (17 significant digits: read back exactly)."""
    if rated_mw is None:
        cols, head = (t, f_hz, p_pu), "time_s,frequency_hz,power_pu"
    else:
        cols, head = (t, f_hz, np.asarray(p_pu) * rated_mw), "time_s,frequency_hz,power_mw"
    np.savetxt(path, np.column_stack(cols), delimiter=",", header=head, comments="", fmt="%.17g")
    return path


def logging_findings(log: TestLog, prod, test: str = "sine") -> list:
    """The logging rules a log breaks (§4.1-4.3): sampling rate and frequency resolution.

    The resolution is the smallest spacing of the distinct logged frequencies; a step sequence
    (a few levels only) cannot show it and is not judged."""
    pr = product(prod)
    out = []
    rate = 1.0 / float(np.median(np.diff(log.t)))
    if rate < MIN_RATE_HZ[pr.name] - 1e-9:
        out.append(f"{log.path}: sampled at {rate:.3g} Hz, the rules ask for >= "
                   f"{MIN_RATE_HZ[pr.name]:g} Hz for {pr.name.upper()} (§4.3)")
    spacing = np.diff(np.unique(log.f_hz))
    spacing = spacing[spacing > 1e-9]
    if test != "steps" and spacing.size and float(np.min(spacing)) > FREQUENCY_RESOLUTION_HZ + 1e-9:
        out.append(f"{log.path}: the logged frequency takes values {float(np.min(spacing)) * 1e3:.3g}"
                   " mHz apart or more, coarser than the 5 mHz resolution (§4.1-4.2)")
    return out


# ----------------------------------------------------------------------------- sine tests
_SINE_FIX = ("give a log of a sine test (several whole periods of one test period, Tab. 6) of "
             "this product, or name the test the logs hold (--test, --product)")

def sine_segments(log: TestLog, pr: Product) -> list:
    """[(period, i0, i1), ...]: the sine tests in a log, each period estimated from the upward
    crossings of the control error through its centre (snapped to Tab. 6 within 2 %), fitted
    over its last stationary periods (5/3/2 as in Tab. 6; 5 for other periods)."""
    e = -(log.f_hz - pr.centre_hz)
    k = np.nonzero((e[:-1] < 0) & (e[1:] >= 0))[0]
    tc = log.t[k] - e[k] * (log.t[k + 1] - log.t[k]) / (e[k + 1] - e[k])
    if tc.size < 3:
        raise ValueError(f"{log.path}: fewer than two whole sine periods around "
                         f"{pr.centre_hz:g} Hz in the frequency: {_SINE_FIX}")
    d = np.diff(tc)
    cuts = [0] + [i for i in range(1, d.size) if abs(d[i] / d[i - 1] - 1) > 0.05] + [d.size]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        period = float(np.mean(d[a:b]))
        if b - a < 2 or not PERIODS[0] / 2 <= period <= 2 * PERIODS[-1]:
            continue          # noise crossing the centre, not a test sine
        near = min(PERIODS, key=lambda q: abs(q / period - 1))
        if abs(near / period - 1) < PERIOD_SNAP:
            period = near
        n_fit = STATIONARY_PERIODS[PERIODS.index(period)] if period in PERIODS else 5
        end_t = log.t[-1] if b == d.size else tc[b]
        i1 = int(np.searchsorted(log.t, end_t, side="right"))
        dt = float(np.median(np.diff(log.t)))
        i0 = max(0, i1 - int(round(n_fit * period / dt)))
        out.append((period, i0, i1))
    if not out:
        raise ValueError(f"{log.path}: no sine test in the frequency: it crosses "
                         f"{pr.centre_hz:g} Hz at no steady period between {PERIODS[0] / 2:g} and "
                         f"{2 * PERIODS[-1]:g} s: {_SINE_FIX}")
    return out


def evaluate_sine_logs(logs, pr: Product, bp) -> dict:
    """F(jw) and Req. 10 of the sine tests in the logs (``evaluate_sines``), the amplitude and
    phase of each against the logged control error's own fitted sine."""
    recs, refs = [], []
    for log in logs:
        for period, i0, i1 in sine_segments(log, pr):
            t = log.t[i0:i1]
            recs.append((period, t, log.p_pu[i0:i1]))
            e = fit_sine(t, -(log.f_hz[i0:i1] - pr.centre_hz), period)
            refs.append((e.amplitude, e.phase))
    order = np.argsort([r[0] for r in recs], kind="stable")       # shortest period first
    recs, refs = [recs[k] for k in order], [refs[k] for k in order]
    if len({r[0] for r in recs}) != len(recs):
        raise ValueError("two sine tests of the same period in the logs: give each period once")
    out = evaluate_sines(recs, pr, float(pr.capacity_pu(bp)), refs)
    out["amplitude_hz"] = np.asarray([r[0] for r in refs])
    return out


# ----------------------------------------------------------------------------- steps and ramps
def step_ends(log: TestLog) -> np.ndarray:
    """Ends (sample indices) of the six holds of the FCR-N step sequence (Tab. 3), found from the
    frequency on a 5 mHz grid: the 50.0 Hz hold before 49.9 Hz, 49.9, 50.1 and 50.0 Hz."""
    level = np.round((log.f_hz - F0) / FREQUENCY_RESOLUTION_HZ).astype(int)
    change = np.nonzero(np.diff(level))[0] + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [level.size]])
    lv = level[starts]
    for k in range(1, len(lv) - 2):
        if lv[k] == -20 and lv[k + 1] == 20 and lv[k - 1] == 0 and lv[k + 2] == 0:
            return np.asarray([starts[k - 1], starts[k - 1], ends[k - 1], ends[k], ends[k + 1],
                               ends[k + 2]])
    raise ValueError(f"{log.path}: no 50.0 / 49.9 / 50.1 / 50.0 Hz hold sequence in the frequency: "
                     "give the log of the FCR-N step test, or name the test the logs hold "
                     "(--test sine, steps or ramps)")


def align_ramps(log: TestLog, pr: Product) -> np.ndarray:
    """Times shifted so that ramp 1 starts at 30 s: its start is extrapolated back at 0.14 Hz/s
    from the first sample 20 mHz away from 49.9 Hz (50.1 Hz)."""
    f0 = RAMP_START_HZ if pr.direction > 0 else 2 * F0 - RAMP_START_HZ
    dev = np.abs(log.f_hz - f0)
    idx = np.nonzero(dev > 0.02)[0]
    if idx.size == 0:
        raise ValueError(f"{log.path}: the frequency never leaves {f0:g} Hz: not a ramp test")
    i = int(idx[0])
    start = log.t[i] - dev[i] / 0.14
    return log.t - start + ramp_times()[0][0]


def evaluate(paths, prod, test: str, bp, *, rated_mw=None, t_fme: float = T_FME_S,
             reading: str = "rate", integrand: str = "signed", n_grid: int = 400) -> dict:
    """Requirements (basis "measured") of test logs: ``test`` "sine" (any number of files),
    "steps" (FCR-N) or "ramps" (FCR-D), one file each; and the logging rules they break."""
    if test not in TESTS:
        raise ValueError(f"test must be one of {TESTS}, got {test!r}")
    pr = product(prod)
    logs = [read_log(p, rated_mw) for p in paths]
    findings = [m for log in logs for m in logging_findings(log, pr, test)]
    out = dict(product=pr.name, test=test, files=list(paths), bp=float(bp), t_fme_s=float(t_fme),
               logging=findings)
    if test == "sine":
        sine = evaluate_sine_logs(logs, pr, bp)
        per = sine["periods"]
        w = frequency_grid(n_grid, (float(min(per)), float(max(per))))
        f = interpolate_response(per, sine["f"], w)
        reqs = frequency_requirements(f, w, pr, "measured", "logged sine tests, F interpolated "
                                      "between the periods", t_fme, None)
        reqs.append(linearity_requirement(sine, "measured"))
        out["sine_tests"] = [dict(period_s=float(T), gain=float(g), phase_deg=float(ph),
                                  linearity=float(lr))
                             for T, g, ph, lr in zip(per, sine["gain"], sine["phase_deg"],
                                                     sine["linearity"])]
    elif len(logs) != 1:
        raise ValueError(f"the {test} test is evaluated from one log file, got {len(logs)}")
    elif test == "steps":
        if pr.direction != 0:
            raise ValueError("the step sequence is the FCR-N test; use --test ramps for FCR-D")
        log = logs[0]
        dt = float(np.median(np.diff(log.t)))
        steps = evaluate_step_sequence(log.p_pu, dt, float(pr.capacity_pu(bp)), step_ends(log))
        reqs = step_requirements(steps, "measured")
        out["step_test"] = steps
    else:
        if pr.direction == 0:
            raise ValueError("the ramp sequence is the FCR-D test; use --test steps for FCR-N")
        log = logs[0]
        ramps = evaluate_ramps(align_ramps(log, pr), log.p_pu * pr.direction, pr, bp, reading,
                               integrand)
        reqs = ramp_requirements(ramps, "measured")
        out["ramp_tests"] = ramps
    out["requirements"] = [r.as_dict() for r in reqs]
    out["passed"] = all(r.passed for r in reqs)
    return out


def write_simulated_logs(rep, directory: str, rated_mw: Optional[float] = None) -> list:
    """Write the simulated tests of an ``assess(..., keep_series=True)`` report as logs:
    sine_T<period>s.csv (one per period), steps.csv (FCR-N) or ramps.csv (FCR-D)."""
    os.makedirs(directory, exist_ok=True)
    files = []
    if rep.sine is not None and "series" in rep.sine:
        s = rep.sine["series"]
        for k, period in enumerate(rep.sine["periods"]):
            path = os.path.join(directory, f"sine_T{int(round(period)):03d}s.csv")
            files.append(write_log(path, s["t"], s["f_hz"][k], s["dp"][k], rated_mw))
    if rep.steps is not None and "series" in rep.steps:
        s = rep.steps["series"]
        files.append(write_log(os.path.join(directory, "steps.csv"), s["t"], s["f_hz"], s["dp"],
                               rated_mw))
    if rep.ramps is not None and "series" in rep.ramps:
        s = rep.ramps["series"]
        pr = product(rep.product)
        files.append(write_log(os.path.join(directory, "ramps.csv"), s["t"], s["f_hz"],
                               s["dp_act"] * pr.direction, rated_mw))
    if not files:
        raise ValueError("the report keeps no test series: assess with keep_series=True")
    return files


__all__ = ["TESTS", "MIN_RATE_HZ", "FREQUENCY_RESOLUTION_HZ", "TestLog", "read_log", "write_log",
           "logging_findings", "sine_segments", "evaluate_sine_logs", "step_ends", "align_ramps",
           "evaluate", "write_simulated_logs"]
