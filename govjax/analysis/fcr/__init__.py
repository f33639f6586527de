"""Nordic FCR-N and FCR-D prequalification checks.

Reference: the Nordic TSOs' "Technical Requirements for Frequency Containment Reserve Provision in
the Nordic Synchronous Area" (in force from 2023-09-01, updated 2025-03-28). The requirement
numbers (Req. 1, 2, 3, 4, 8, 9) and the constants (``products``) are those quoted to govjax
when this check was written; the published document itself was not at hand, so where it is
ambiguous the reading chosen here is written next to the code (search for "Reading:").

What is checked, for any ``GovernorParams`` (plus ``Mechanics`` and a turbine model):

- FCR-N  Req. 1: stationary activation in the step sequence 50.0 / 49.95 / 50.0 / 49.9 / 50.1 /
  50.0 Hz, within -5 % / +20 % of the theoretical activation (mirrored for 50.1 Hz).
- FCR-D  Req. 2: activated power 7.5 s after the start of a 0.24 Hz/s ramp >= 0.86 of the
  theoretical steady state; Req. 3: activated energy in those 7.5 s >= 3.2 s times it;
  Req. 4: deactivation (mirror of Req. 2 and 3 on the ramp back).
- Both   Req. 8 (stability): min over w of |1 + F(jw) G_stab(jw)| >= 0.43 * 0.95.
- FCR-N  Req. 9 (performance): 0.95 |G_perf / (1 + F G_perf)| < |1 / D(jw)|, D(s) = 1/(70 s + 1).

Two routes to the normalised unit response F(jw), side by side:

- *simulated* sine tests with govjax's exact non-linear step functions (backlash, dead zone,
  floating dead zone, linear filter, delay), i.e. what a real test would see, with gain and phase
  from a least-squares sine fit; and
- the *linear* analytic F(jw) of the same settings without the mechanical backlash: PI with droop
  feedback, servo lag, delay exp(-jw Td), the linear filter 1/(Tf s + 1) and the turbine. The dead
  zone and the floating dead zone have no linear part; they enter as their describing function at
  the test's own amplitude (0.1 Hz) and centre (``filters_mode="describing"``, default) or are
  left out (``filters_mode="ignore"``). Both filters act on the test signal itself (they are
  first in the chain), so the describing function is then the *exact* first harmonic of what
  the simulated test sees; only the backlash in the loop is approximated away. Their difference is what the
  backlash costs; the difference between "describing" and "ignore" is what the dead zones cost.

Normalisation (stated once, used everywhere)
--------------------------------------------
Governor units as in docs/model.md: error e = -(f - 50)/50 pu, GVO y in pu of stroke, static gain
dy = e / bp. The turbine's static gain is 1 (dP in pu of rated power per pu of stroke), so the
unit's FCR capacity for a product with activation df_FCR (0.1 Hz FCR-N, 0.4 Hz FCR-D) is

    dP_ss,theoretical = (df_FCR / 50) / bp    [pu of rated power]

(0.05 pu for FCR-N and 0.2 pu for FCR-D at bp = 0.04). No power or stroke limits are modelled.
F(jw) = (A_P / A_f) (df_FCR / dP_ss,theoretical) e^(j phase) is then bp * (y/e)(jw) * turbine(jw),
1 at w -> 0, independent of the product (only the dead zone's describing function depends on the
test's centre frequency).

Reading: the FCR-D input band. A unit delivers FCR-D in a band (49.9 ... 49.5 Hz upwards,
50.1 ... 50.5 Hz downwards) and is fully activated at its far edge. govjax's governor has one
droop around 50 Hz and no limiter, so every test here clips the frequency fed to the governor to
the product's band (FCR-N 49.9 ... 50.1 Hz; no FCR-N test leaves it). Only the ramp to 49.0 Hz
(51.0 Hz) is affected: with the clip its activation equals the ramp to 49.5 Hz (50.5 Hz).
Each test starts in the steady state at its initial frequency (``steady_state``), with the play
operators (floating dead zone, backlash) engaged as if the unit had come there from 50 Hz.

Readings (where the quoted requirements leave room; each is also at its code)
-----------------------------------------------------------------------------
- The 0.95 factors of Req. 8 and 9 are leniencies: min |1 + F G| >= 0.95 x 0.43 and
  0.95 |G/(1 + F G)| < |1/D|. Margins: Req. 8 min |1 + F G| - 0.4085;
  Req. 9 1 - max 0.95 |D G/(1 + F G)|.
- Req. 8 and 9 are assessed over the tested periods 10 ... 300 s (400 log-spaced points); the
  simulated F is interpolated between the ten tested periods (log gain and phase linear in log w).
- Sine tests: 1200 s per period, the last 5/5/.../3/2 periods fitted (sine + constant + linear
  drift); the >= 600 s before them let the start transient (droop-loop time constant ~60-70 s for
  Table 3's settings) die out. Phase: of dP against the control error -df, unwrapped from 300 s.
- Req. 1: each level is the mean of the last 60 s of its 5 min hold, relative to the 50.0 Hz level
  after the 49.95 Hz pre-step; 49.9 Hz must give 0.95 ... 1.20 of the capacity, 50.1 Hz -1.20 ...
  -0.95. Req. 1 is checked on the simulated test only.
- Req. 2, 3: 7.5 s counted from the start of the ramp, energy = integral of the activated power
  from the ramp's start (the hydro turbine's initial inverse response counts against it); both
  ramps (to 49.5 and 49.0 Hz) are run and the worse counts.
- Req. 4 (deactivation): Req. 2 and 3 mirrored on the ramp back to 49.9 Hz after 600 s at
  49.5 Hz: power given back within 7.5 s >= 0.86 capacity, its energy >= 3.2 s capacity.
- Req. 9 is FCR-N only; FCR-D's performance is Req. 2-4. FCR-D's Req. 8 uses G_stab with
  dP 1450 MW, df 0.4 Hz.

Layout
------
- ``products``: the products (FCR-N, FCR-D up / down), the tests' constants, the grid models;
- ``linear``: describing functions, the analytic F(jw), the frequency grid, Req. 8 / 9 margins
  (``fcr_margins``, differentiable: the tuner's constraint);
- ``signals``: the tests' frequency profiles, the simulated response (``sim.unit``), the sine
  fit and the evaluation of the step sequence and the ramps;
- ``assessment``: each requirement's verdict (``assess``) and the paper's settings
  (``paper_summary``). The turbine is ``model.turbine.HydroTurbine``; text output is
  ``report.fcr_text``, plots ``report.fcr_figures``.

Example
-------
>>> import govjax
>>> from govjax.analysis import fcr
>>> m = fcr.fcr_margins(govjax.GovernorParams(kp=5.0, ki=10 / 12))   # Table 3, row 4
>>> round(float(m.stability), 3), round(float(m.performance), 3)     # both pass (>= 0)
(0.088, 0.373)
>>> m = fcr.fcr_margins(govjax.GovernorParams())                     # Table 1: both fail
>>> round(float(m.stability), 3), round(float(m.performance), 3)
(-0.047, -0.377)
"""

from ...model.turbine import HydroTurbine
from .assessment import (FcrReport, Requirement, assess, capacity, closed_loop_check,
                         largest_k_dyn, paper_settings, paper_summary)
from .linear import (FILTER_MODES, WIDE_GRID, FcrMargins, axis_crossings, describing_dead_zone,
                     describing_play, disturbance_response, encirclements, fcr_margins,
                     frequency_grid, margins_from_response, measurement_response,
                     performance_curve, stability_curve, unit_response)
from .products import (CROSSING_LIMIT, D_TIME_CONSTANT, F0, FCR_D_PERFORMANCE, FCR_D_PERIODS,
                       FCR_D_STABILITY, FCR_N_PERFORMANCE, FCR_N_STABILITY, K_MIN, KF,
                       MARGIN_FACTOR, PERIODS, PRODUCTS, RAMP_RATE_HZ_S, RAMP_READINGS,
                       RAMP_SEQUENCE, RAMP_START_HZ, REQ1_BAND, REQ10_LIMIT, REQ2_FRACTION,
                       REQ2_TIME_S, REQ3_ENERGY_S, REQ4_DELAY_S, REQ4_ENERGY_S, REQ4_WINDOW_S,
                       SINE_AMPLITUDE_HZ, STABILITY_RADIUS, STATIONARY_PERIODS, T_FME_S,
                       GridModel, Product, product)
from .ramps import (REQ4_INTEGRANDS, evaluate_activation, evaluate_deactivation, evaluate_ramps,
                    evaluate_req1, ramp_profile, ramp_tests, ramp_times, stationary_levels)
from .signals import (STEADY_WINDOW_S, STEP_SEQUENCE, SineFit, evaluate_sines,
                      evaluate_step_sequence, fit_sine, interpolate_response, simulate_response,
                      sine_fit, sine_profiles, sine_tests, step_profile, unwrap_from_longest)

__all__ = [name for name in dir() if not name.startswith("_")]
