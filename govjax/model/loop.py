"""One integration step of the two loops of docs/model.md section 3, as pure functions.

- ``grid_inverse_step``: the reference governor's plant and the grid inverse, eq. (4): from the
  reference GVO and the measured frequency, the load disturbance dP_L;
- ``plant_grid_step``: the closed loop's plant and grid, eqs. (2)-(3): from the GVO of the
  governor under study and dP_L, the next frequency deviation;
- ``closed_loop_step``: the closed loop's whole step, governor under study -> plant -> grid.

The plain scan (``govjax.sim.engine._substep``) and the linearisation
(``govjax.model.linear.step_matrices``) use ``closed_loop_step``. The scan's fast path
(``govjax.sim.engine._interval_fast``) uses ``plant_grid_step`` and ``grid_inverse_step`` but
not ``closed_loop_step``: it runs the governor under study in one call with the open-loop (and,
in exact mode, the reference) governor, stacked along a last axis, so that call cannot belong
to one loop. Its governor is still ``governor.governor_step`` (or its ring-buffer form), the
plant and grid the functions here: the two paths compute the same operations.
"""

from __future__ import annotations

from . import governor as gv
from . import grid as gr


def plant_grid_step(q, df, y, dpl, g: gr.GridParams, c: gr.GridCoeffs):
    """Plant P(s) on the GVO y [pu], then the grid on dP_m - dP_L held over the step.

    ``q``: the plant's lag state; ``df``: df[k] [pu]. Returns (q, df[k+1])."""
    q, dpm = gr.plant_step(q, y, g, c)
    return q, gr.grid_step(df, dpm - dpl, g, c)


def grid_inverse_step(q_ref, w_f, y_ref, df_now, df_next, g: gr.GridParams, c: gr.GridCoeffs):
    """The reference governor's plant on its GVO ``y_ref``, and the grid inverse on the measured
    df_now -> df_next [pu]. Returns (plant lag state, pole state, dP_L [pu])."""
    q_ref, dpm_ref = gr.plant_step(q_ref, y_ref, g, c)
    w_f, dpl = gr.load_disturbance_step(w_f, df_now, df_next, dpm_ref, g, c)
    return q_ref, w_f, dpl


def closed_loop_step(p: gv.GovernorParams, gc: gv.GovCoeffs, s: gv.GovState, q, df, dpl,
                     cfg: gv.StepConfig, mc: gv.MechCoeffs, g: gr.GridParams, c: gr.GridCoeffs,
                     temperature=0.0):
    """Governor under study on e = -df, its plant, and the grid driven by dP_L.

    Returns (governor state, plant lag state, df[k+1], GVO y[k])."""
    s, y = gv.governor_step(p, gc, s, -df, cfg, mc, temperature)
    q, df = plant_grid_step(q, df, y, dpl, g, c)
    return s, q, df, y
