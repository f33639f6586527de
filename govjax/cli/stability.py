"""The stability check of the commands that simulate settings the user gave: the study's
linearised discretised closed loop before running (``Study.require_stable``), and divergence of
the indicators after. An unstable setting ends the command with exit status 3, one line on
stderr and, with --json, ``{"stable": false, "slowest_mode": ...}`` on stdout."""

from __future__ import annotations

import math

from .options import UnstableError

DIVERGED_HZ = 1.0
"""A closed-loop frequency std or mean offset above this [Hz] means the simulated grid left any
operating range (the spike band is +-2.5 Hz; measured Nordic std is ~0.05 Hz): diverged."""

FIX_SETTINGS = ("choose settings whose loop settles (e.g. the default kp 1, ki 0.4167; govjax "
                "fcr shows a setting's stability margins)")


def check_linear(study, p, what: str = "the settings", fix: str = FIX_SETTINGS) -> dict:
    """The linear stability of ``p`` on the study's plant at its step: a dict for the result
    (``stable``, ``slowest_mode``, ...); raises UnstableError (its message ending in ``fix``)
    when a mode grows."""
    from ..sim.study import UnstableSettings

    try:
        return study.require_stable(p, what)
    except UnstableSettings as e:
        raise UnstableError(f"{e}; {fix}",
                            dict(e.stability, settings={k: float(v) for k, v in
                                                        p._asdict().items()})) from None


def check_result(res: dict, what: str = "the settings") -> None:
    """Raise UnstableError when a simulated result diverged: a non-finite indicator, or the
    closed-loop frequency std or mean offset above ``DIVERGED_HZ``."""
    keys = ("distance_pu", "movements", "freq_std_hz", "freq_mean_offset_hz")
    bad = [k for k in keys if k in res and res[k] is not None
           and not math.isfinite(float(res[k]))]
    big = [k for k in ("freq_std_hz", "freq_mean_offset_hz") if k in res and k not in bad
           and res[k] is not None and abs(float(res[k])) > DIVERGED_HZ]
    if bad or big:
        why = (f"{', '.join(bad)} not finite" if bad else "") + \
              ("; " if bad and big else "") + \
              (", ".join(f"{k} {float(res[k]):.3g} Hz" for k in big) if big else "")
        raise UnstableError(
            f"the simulation of {what} diverged ({why}): the closed loop is unstable at these "
            "settings or this step; lower ki, raise kp/bp, or use a smaller --dt",
            dict(stable=False, diverged=why))


def check_tables(tables, study) -> None:
    """The first row of the paper's Tables ``tables`` whose closed loop is unstable on the
    study's plant (what ``govjax report`` simulates) ends the command, named with its table."""
    from ..paper.reproduce import unstable_rows

    for t in tables:
        bad = unstable_rows(t, study)
        if bad:
            raise UnstableError(bad[0]["message"], dict(stable=False,
                                                        slowest_mode=bad[0]["slowest_mode"]))
