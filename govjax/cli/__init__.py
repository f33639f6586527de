"""The ``govjax`` command line (the only place that imports argparse)."""

from .app import main  # noqa: F401
