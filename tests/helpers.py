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
