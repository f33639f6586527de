"""How a run is discretised and counted: the integration step (docs/model.md section 4), the
input between samples (section 5), the output step, threshold and stop tolerance of the movement
indicators (section 6). Settings of the method, not of the plant: every figure govjax prints
says them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..defaults import DT_S, INPUT_INTERP, OUTPUT_STEP_S

TD_MAX_S = 1.0
"""The largest actuator delay T_d [s] accepted without saying so (ten times Table 1's
0.097 s): ``Numerics.max_delay`` raises it. The delay buffer's length is static (it fixes the
compiled scan's shapes) and the delay's value traced; by default the buffer is sized to the
actuator's delay, rounded up to a power of two of steps (``governor.buffer_len_for``), so that
every delay up to that length reuses the compiled scan while a short delay costs a short
buffer (a 101-entry buffer for 1 s made the plain loop 2.4x slower than the 10-entry one)."""

STOP_TOL = 1e-12
"""A GVO step of at most this [pu of stroke] between output samples is a stop, which ends a
movement (docs/model.md section 6)."""


@dataclass(frozen=True)
class Numerics:
    """How a run is discretised and counted. Static (hashable): part of a compiled scan's key."""

    dt: float = DT_S
    """Integration step [s]."""
    output_step: float = OUTPUT_STEP_S
    """Step at which the GVO is sampled for the movement indicators [s]."""
    input_interp: str = INPUT_INTERP
    """How the record is read between its samples: ``auto`` (decided on the record: between
    change points for a ~10 s staircase, else linear), ``hold``, ``linear`` or
    ``change-point`` (``govjax.data.reading``). A Study decides it once; the scan itself runs
    ``hold`` or ``linear`` (``Study.numerics``)."""
    threshold: float = 0.0
    """Movements shorter than this [pu of stroke] are noise, left out of amount and distance."""
    stop_tol: float = STOP_TOL
    """A GVO step of at most this [pu] is a stop, which ends a movement."""
    max_delay: "float | None" = None
    """The largest actuator delay T_d the delay buffer holds [s]: the buffer's length is
    static, the delay's value traced. None: sized to the actuator's delay (see ``TD_MAX_S``);
    give a value to fit or vary the delay up to it (e.g. calibration) without recompiling."""
    chunk_intervals: int = 3600
    """Input intervals per compiled call (progress granularity; 1 h of 1 s data)."""

    def as_dict(self) -> dict:
        return dict(dt_s=self.dt, output_step_s=self.output_step, input_interp=self.input_interp,
                    threshold_pu=self.threshold, stop_tol_pu=self.stop_tol,
                    integration="exact discretisation for inputs held over each step (ZOH); "
                                "the plant for a GVO linear between samples (first-order hold)",
                    delay="linear interpolation between buffered steps")
