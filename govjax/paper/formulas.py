"""The theoretical formulas of the paper's Section 2.2, equations (5)-(17).

For a sinusoidal frequency deviation df = A_f sin(2 pi t / T_f) [pu], the accumulated guide-vane
movement distance over T_total seconds is estimated by eq. (16):

    D_y-2 = 4 (T_total / T_f) A_f G_f G_PI        [strokes = pu]

with the PI gain (6) and the filter gains (10)-(15). (17) is the response time.

>>> round(distance(), 1)                      # Table 3, default row
243.7
>>> round(distance(amplitude=0.001), 1)       # Table 4, no filter
696.3
>>> round(response_time(), 1)
60.0
"""

from __future__ import annotations

import math

import numpy as np

T_TOTAL = 2_678_400.0
"""The paper's record: December 2012, 31 days [s]."""
PERIOD = 60.0
"""T_f, the dominant period of the Nordic frequency (paper Figure 9) [s]."""
AMPLITUDE_TABLE3 = 0.00035
"""A_f for Table 3 [pu] (0.0175 Hz), tuned in the paper to the simulations."""
AMPLITUDE_TABLE4 = 0.001
"""A_f for Table 4 [pu] (0.05 Hz)."""


def omega(period: float = PERIOD) -> float:
    return 2.0 * math.pi / period


def gain_pi(kp=1.0, ki=5.0 / 12.0, bp=0.04, period: float = PERIOD):
    """G_PI, eq. (6) [pu/pu]: gain from frequency error to GVO of the PI with droop."""
    w = omega(period)
    num = 1.0 + (w * kp / ki) ** 2
    den = 1.0 + (w * (1.0 + bp * kp) / (bp * ki)) ** 2
    return np.sqrt(num / den) / bp


def gain_pi_2(kp=1.0, ki=5.0 / 12.0, bp=0.04, gm=1.0, period: float = PERIOD):
    """G_PI-2, eq. (9): the PI gain with the mechanical gain G_m inside the feedback loop."""
    w = omega(period)
    num = 1.0 + (w * kp / ki) ** 2
    den = 1.0 + (w * (1.0 / gm + bp * kp) / (bp * ki)) ** 2
    return np.sqrt(num / den) / bp


def gain_backlash(by, amplitude_in):
    """G_backlash, eq. (7): 1 - B_y / (2 A_in), valid for A_in >= B_y / 2 (else 0)."""
    return np.where(amplitude_in >= by / 2.0, 1.0 - by / (2.0 * amplitude_in), 0.0)


def gain_lag(ty, period: float = PERIOD):
    """G_lag, eq. (8): 1 / sqrt(1 + T_y^2 w^2)."""
    return 1.0 / np.sqrt(1.0 + (ty * omega(period)) ** 2)


def gain_mechanical(ty=0.25, by=0.00029, amplitude_in=AMPLITUDE_TABLE3, period: float = PERIOD):
    """G_m = G_backlash * G_lag, the product of the mechanical gains (Section 2.2)."""
    return gain_backlash(by, amplitude_in) * gain_lag(ty, period)


def gain_dead_zone(e_dz, amplitude_in):
    """G_dz, eq. (10): 1 - |E_dz / A_in| for |A_in| >= |E_dz| (else 0). E_dz is the half width."""
    r = np.abs(np.asarray(e_dz, float) / amplitude_in)
    return np.where(r <= 1.0, 1.0 - r, 0.0)


def gain_floating_dead_zone(e_fdz, amplitude_in):
    """G_fdz, eq. (11): 1 - E_fdz / (2 A_in), E_fdz the total band width (else 0)."""
    g = 1.0 - np.asarray(e_fdz, float) / (2.0 * amplitude_in)
    return np.where(g >= 0.0, g, 0.0)


def gain_linear_filter(tf, period: float = PERIOD):
    """G_l, eq. (12): 1 / sqrt(1 + T_f^2 w^2)."""
    return 1.0 / np.sqrt(1.0 + (np.asarray(tf, float) * omega(period)) ** 2)


def describing_dead_zone(e_dz, amplitude_in):
    """N_dz, eq. (13): describing function of the dead zone (real); 0 when E_dz >= A_in."""
    r = np.clip(np.abs(np.asarray(e_dz, float) / amplitude_in), 0.0, 1.0)
    return (math.pi - 2.0 * np.arcsin(r) - 2.0 * r * np.sqrt(1.0 - r * r)) / math.pi


def describing_floating_dead_zone(e_fdz, amplitude_in):
    """N_fdz(A) = a + b j, eq. (14), with r = E_fdz / A_in (E_fdz the total band width).

    Valid for r <= 2 (beyond it the output never moves and N = 0).
    """
    r = np.asarray(e_fdz, float) / amplitude_in
    rr = np.clip(r, 0.0, 2.0)
    q = 1.0 - rr
    a = (math.pi / 2.0 + np.arcsin(q) + q * np.sqrt(np.maximum(2.0 * rr - rr * rr, 0.0))) / math.pi
    b = -(2.0 * rr - rr * rr) / math.pi
    n = a + 1j * b
    return np.where(r < 2.0, n, 0.0 + 0.0j)


def gain_floating_dead_zone_2(e_fdz, amplitude_in):
    """G_fdz-2, eq. (15): |N_fdz| = sqrt(a^2 + b^2)."""
    return np.abs(describing_floating_dead_zone(e_fdz, amplitude_in))


def distance_5(kp=1.0, ki=5.0 / 12.0, bp=0.04, gm=1.0, amplitude=AMPLITUDE_TABLE3,
               period: float = PERIOD, t_total: float = T_TOTAL):
    """D_y, eq. (5): 4 (T_total / T_f) G_PI G_m A_f (the governor structure of [3])."""
    return 4.0 * (t_total / period) * gain_pi(kp, ki, bp, period) * gm * amplitude


def distance(kp=1.0, ki=5.0 / 12.0, bp=0.04, gf=1.0, amplitude=AMPLITUDE_TABLE3,
             period: float = PERIOD, t_total: float = T_TOTAL):
    """D_y-2, eq. (16): 4 (T_total / T_f) A_f G_f G_PI [strokes]; G_f = 1 without a filter."""
    return 4.0 * (t_total / period) * amplitude * gf * gain_pi(kp, ki, bp, period)


def filter_gains(dead_zone=0.0, floating_dead_zone=0.0, tf=0.0, amplitude=AMPLITUDE_TABLE4,
                 period: float = PERIOD):
    """(G_f by (10)/(11)/(12), G_f by (13)/(15)/(12)) of the filter settings (filters in series).

    The amplitude at the filter's input is A_f (the filters act on the frequency error).
    """
    g1 = (gain_dead_zone(dead_zone, amplitude) * gain_floating_dead_zone(floating_dead_zone, amplitude)
          * gain_linear_filter(tf, period))
    g2 = (describing_dead_zone(dead_zone, amplitude)
          * gain_floating_dead_zone_2(floating_dead_zone, amplitude) * gain_linear_filter(tf, period))
    return float(g1), float(g2)


def response_time(kp=1.0, ki=5.0 / 12.0, bp=0.04):
    """T_r, eq. (17) [s]: time for the GVO to reach 63.2 % of its final value after a step."""
    return (1.0 + bp * kp) / (bp * ki) * (1.0 - np.log(1.0 + bp * kp))
