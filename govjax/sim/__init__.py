"""Simulation layer: the one scan over the model's blocks, the indicators it accumulates, and
the drivers on top of it (simulate, trace, batches, time-parallel runs, segments,
sensitivities)."""
