"""The stability check of the commands that simulate settings the user gave: the linearised
discretised closed loop before running (``model.linear``), and divergence of the indicators
after. An unstable setting ends the command with exit status 3, one line on stderr and, with
--json, ``{"stable": false, "slowest_mode": ...}`` on stdout."""

from __future__ import annotations

import math

from .options import UnstableError

DIVERGED_HZ = 1.0
"""A closed-loop frequency std or mean offset above this [Hz] means the simulated grid left any
operating range (the spike band is +-2.5 Hz; measured Nordic std is ~0.05 Hz): diverged."""


def _mode_text(m: dict) -> str:
    osc = f", period {m['period_s']:.1f} s" if m.get("period_s") else ""
    if not m["growth_rate_per_s"] > 0:
        return f"its {m['loop']} has a mode that does not decay (marginally stable{osc})"
    return (f"its {m['loop']} has a mode growing at {m['growth_rate_per_s']:.3g} 1/s "
            f"(doubling every {math.log(2) / m['growth_rate_per_s']:.3g} s{osc})")


FIX_SETTINGS = ("choose settings whose loop settles (e.g. the default kp 1, ki 0.4167; govjax "
                "fcr shows a setting's stability margins)")


def check_linear(p, plant, dt: float, what: str = "the settings", fix: str = FIX_SETTINGS) -> dict:
    """The linear stability of ``p`` on ``plant`` at step ``dt``: a dict for the result
    (``stable``, ``slowest_mode``); raises UnstableError (its message ending in ``fix``) when
    a mode grows."""
    from ..model.governor import validate_settings
    from ..model.linear import least_damped_mode
    from ..paper.reproduce import settings_dict

    validate_settings(p, plant.actuator)     # NaN, bp 0 ... named before any linearisation
    m = least_damped_mode(p, dt, plant.actuator, plant.grid)
    info = dict(stable=bool(m["growth_rate_per_s"] < 0), slowest_mode=m,
                linearisation=f"one step at dt {dt:g} s, backlash and dead zones at zero width")
    if not info["stable"]:
        raise UnstableError(
            f"{what} (kp {p.kp:g}, ki {p.ki:g}, bp {p.bp:g}) are unstable: {_mode_text(m)}; "
            + fix,
            dict(info, settings=settings_dict(p)))
    return info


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



TABLE_FIX = ("the paper's settings are fixed, so check the plant's constants (--plant file, --ty, "
             "--td, --grid-m ...): on the paper's plant every row is stable")


def check_tables(tables, plant, dt: float) -> None:
    """:func:`check_linear` for every row of the paper's Tables ``tables`` on ``plant`` at step
    ``dt`` (the settings that ``govjax report`` simulates): the first unstable row ends the
    command, named with its table."""
    from ..paper import TABLES

    for t in tables:
        for row in TABLES[t]:
            check_linear(row.settings, plant, dt, f"the settings of Table {t}'s row "
                         f"{row.label!r}", TABLE_FIX)


def unstable_rows(table: int, plant, dt: float) -> list:
    """The rows of the paper's Table ``table`` whose closed loop is unstable on ``plant`` at
    step ``dt`` (what ``govjax reproduce`` marks and warns about): each a dict with ``row``,
    ``slowest_mode`` and ``message``."""
    from ..paper import TABLES

    out = []
    for row in TABLES[table]:
        try:
            check_linear(row.settings, plant, dt, f"the settings of Table {table}'s row "
                         f"{row.label!r}", TABLE_FIX)
        except UnstableError as e:
            out.append(dict(row=row.label, slowest_mode=e.result["slowest_mode"],
                            message=str(e)))
    return out
