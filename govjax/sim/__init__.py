"""Simulation layer: the one scan over the model's blocks (``engine``), the indicators it
accumulates (``indicators``), and the drivers on top of it: ``simulate`` (simulate, trace,
simulate_traced), ``batch``, ``parallel`` (time-parallel runs), ``segments``, ``sensitivity``.
``scan`` re-exports the engine's configuration and the drivers under their older name."""
