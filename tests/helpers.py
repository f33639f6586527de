"""Test inputs shared by several test folders (on sys.path through conftest.py)."""

import numpy as np


def random_frequency(seconds, seed=0, std_hz=0.04):
    """A deterministic, Nordic-like test signal: an AR(1) wander plus a 60 s oscillation [pu]."""
    rng = np.random.default_rng(seed)
    n = seconds + 1
    a = np.exp(-1 / 120.0)
    x = np.zeros(n)
    noise = rng.standard_normal(n)
    for i in range(1, n):
        x[i] = a * x[i - 1] + noise[i]
    x = x / x.std() * std_hz
    t = np.arange(n)
    x += 0.015 * np.sin(2 * np.pi * t / 60.0) + 0.002 * rng.standard_normal(n)
    return x / 50.0


def plant_of(mech=None, grid=None, reference=None):
    """A Plant with the given actuator (Mechanics), grid (GridParams) and settings in service
    (GovernorParams); the paper's (Tables 1-2) where not given."""
    from govjax.model.plant import Plant

    p = Plant()
    return p._replace(**{k: v for k, v in (("actuator", mech), ("grid", grid),
                                           ("settings", reference)) if v is not None})


def study(df, *, mech=None, grid=None, reference=None, numerics=None, interval_s=1.0):
    """The Study of an array of deviations [pu] as these tests use it: read linearly between
    its samples unless ``numerics`` asks otherwise, every length simulated (no min segment)."""
    from govjax import Numerics, Study

    nu = Numerics(input_interp="linear") if numerics is None else numerics
    return Study(df, plant_of(mech, grid, reference), nu, interval_s=interval_s,
                 min_segment_s=0.0)


def simulate(df, params=None, *, mech=None, grid=None, reference=None, numerics=None,
             interval_s=1.0, **kw):
    """``Study.simulate`` of ``study(df, ...)`` (``kw``: mode, temperature, wear, ...)."""
    from govjax import GovernorParams

    st = study(df, mech=mech, grid=grid, reference=reference, numerics=numerics,
               interval_s=interval_s)
    return st.simulate(GovernorParams() if params is None else params, **kw)


def trace(df, params=None, *, mech=None, grid=None, reference=None, numerics=None,
          interval_s=1.0, start_s=0.0, duration_s=3600.0, **kw):
    """``Study.trace`` of ``study(df, ...)``."""
    from govjax import GovernorParams

    st = study(df, mech=mech, grid=grid, reference=reference, numerics=numerics,
               interval_s=interval_s)
    return st.trace(GovernorParams() if params is None else params, start_s=start_s,
                    duration_s=duration_s, **kw)
