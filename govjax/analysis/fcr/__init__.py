"""Nordic FCR-N and FCR-D prequalification checks.

Reference: "Technical Requirements for Frequency Containment Reserve Provision in the Nordic
Synchronous Area" v1.1 (2025-03-28; in force since 2023-09-01), cited by section, equation and
table (every requirement's JSON entry names its ``source``). Where the text is ambiguous the
reading chosen is written next to the code and in docs/fcr.md; where a reading changes verdicts
it is an option (``assess``'s ``ramp_reading``, ``req4_integrand``).

What is checked, for any ``GovernorParams`` (plus ``Mechanics`` and a turbine model):

- FCR-N  Req. 1 (§3.1.1, Eq. 1-2, Tab. 3): the step sequence 50.0 / 49.95 / 50.0 / 49.9 / 50.1 /
  50.0 Hz; dP_ss,1,2 against the baseline 1/2 (P_ss,0 + P_ss,3) within -5 % / +20 %.
- FCR-D  the ramp sequence of Tab. 4 (``ramps``): Req. 1 on ramps 3-4, Req. 1b (FCR-N + FCR-D)
  on ramps 6-8, Req. 2 and 3 (Eq. 4) on ramp 5 (to 49.0 / 51.0 Hz), Req. 4 (Fig. 5) on ramps 1-2.
- Both   Req. 8 (§3.2, Eq. 10): min |1 + F F_FME G_stab| >= 0.43 x 0.95, every crossing of the
  negative real axis at Re > -0.5915, and no unstable closed-loop pole (encirclements of -1 of
  the whole Nyquist curve, and the unit's own droop loop, ``model.linear.stability``).
- Both   Req. 9 (§3.3, Eq. 11): 0.95 |G_perf / (1 + (F F_FME / K_dyn) G_perf)| < |1/D(jw)|,
  D(s) = 1/(70 s + 1); FCR-N over 10 ... 300 s, FCR-D over 10 ... 70 s (300 s with mode shifting).
- Both   Req. 10 (§3.4.1): the sine fit's residual / sine norm ratio < 1 at every period.
- The reduction factors K_ss, K_dyn and the capacity C = min(K) dP_th (Eq. 3, 5).

F_FME = 1/(1 + s T_FME) (§4.4, Eq. 33; T_FME 1 s by default, 0 switches it off) is applied once,
to the frequency-domain checks, on top of the unit's F.

Two routes to the normalised unit response F(jw), side by side:

- *simulated* sine tests with govjax's exact non-linear step functions (backlash, dead zone,
  floating dead zone, linear filter, delay), i.e. what a real test would see, with gain and phase
  from a least-squares sine fit; and
- the *linear* analytic F(jw) of the same settings without the mechanical backlash: PI with droop
  feedback, servo lag, delay exp(-jw Td), the linear filter 1/(Tf s + 1) and the turbine. The dead
  zone and the floating dead zone enter as their describing function at the test's own amplitude
  (0.1 Hz) and centre (``filters_mode="describing"``, default) or are left out
  (``filters_mode="ignore"``).

Normalisation (stated once, used everywhere)
--------------------------------------------
Governor units as in docs/model.md: error e = -(f - 50)/50 pu, GVO y in pu of stroke, static gain
dy = e / bp. The turbine's static gain is 1, so the unit's theoretical activation is

    dP_ss,theoretical = (df_FCR / 50) / bp    [pu of rated power]

(0.05 pu for FCR-N and 0.2 pu for FCR-D at bp = 0.04). No power or stroke limits are modelled.

Reading: the frequency fed to the governor. FCR-N tests stay inside 49.9 ... 50.1 Hz. The FCR-D
ramp sequence runs the unit as one droop for FCR-N and FCR-D (§3.6.1: the same droop in both
parameter sets; steady state = N + D), the frequency not clipped (LFSM without a separate
controller, §3.6.2): ramps 6-8 need FCR-N active, and ramp 5 goes on to 49.0 Hz.

Layout
------
- ``products``: the products, the tests' constants, the grid models (Tab. 7), the ramp table;
- ``linear``: describing functions, the analytic F(jw), F_FME, the frequency grid, Req. 8 / 9
  curves, axis crossings, encirclements, margins (``fcr_margins``, differentiable);
- ``signals``: the sine and step profiles, the simulated response (``sim.unit``), the sine fit
  (``fit_sine``: F and Req. 10) and the Req. 1 step sequence;
- ``ramps``: the FCR-D ramp sequence and its requirements;
- ``assessment``: each requirement's verdict (``assess``), the capacity and the paper's
  settings (``paper_summary``).

Example
-------
>>> import govjax
>>> from govjax.analysis import fcr
>>> m = fcr.fcr_margins(govjax.GovernorParams(kp=5.0, ki=10 / 12), t_fme=0.0)   # Table 3, row 4
>>> round(float(m.stability), 3), round(float(m.performance), 3)     # both pass (>= 0)
(0.088, 0.373)
>>> m = fcr.fcr_margins(govjax.GovernorParams(kp=5.0, ki=10 / 12))   # with T_FME 1 s: Req. 8 fails
>>> round(float(m.stability), 3), round(float(m.performance), 3)
(-0.084, 0.372)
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
