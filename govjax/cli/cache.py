"""JAX's persistent compilation cache for the command line: a command repeated on data of
the same shape loads its compiled scans instead of compiling them again.

The folder is ``$GOVJAX_CACHE_DIR`` when set ("off", "none", "0" or empty turn the cache off),
else ``$XDG_CACHE_HOME/govjax/jax``, else ``~/.cache/govjax/jax``; ``--no-cache`` turns it off
for one run. Nothing here imports JAX: the settings are handed to it through its environment
variables, read when a command first imports it (or set directly if it is already imported).
"""

from __future__ import annotations

import os
import sys
from typing import Mapping, Optional

ENV = "GOVJAX_CACHE_DIR"
OFF = ("", "off", "none", "0", "no")
MIN_COMPILE_S = 0.0
"""Programs that compile faster than this are not cached. JAX's default (1 s) caches only the
scan itself, and a second run still spends seconds on the many small programs around it;
caching all of them (a few MB for a command) is what makes the second run fast."""


def cache_dir(env: Optional[Mapping[str, str]] = None) -> Optional[str]:
    """The folder of the cache, or None when it is turned off."""
    env = os.environ if env is None else env
    if ENV in env:
        v = env[ENV].strip()
        return None if v.lower() in OFF else os.path.expanduser(v)
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "govjax", "jax")


def enable(path: Optional[str]) -> Optional[str]:
    """Point JAX's persistent cache at ``path`` (created if needed); returns the folder used,
    or None when ``path`` is None or cannot be created (the run then compiles as usual)."""
    if path is None:
        return None
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return None
    if not os.access(path, os.W_OK):
        return None
    settings = {"jax_compilation_cache_dir": path,
                "jax_persistent_cache_min_compile_time_secs": MIN_COMPILE_S}
    if "jax" in sys.modules:
        for k, v in settings.items():
            sys.modules["jax"].config.update(k, v)
    else:
        for k, v in settings.items():
            os.environ.setdefault(k.upper(), str(v))
    return path
