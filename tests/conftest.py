import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))

REQUIRE_SHARED = os.environ.get("GOVJAX_REQUIRE_SHARED") == "1"

# the command line's compilation cache stays out of the user's home during the tests
os.environ["GOVJAX_CACHE_DIR"] = "off"


@pytest.fixture(scope="session")
def shared_week_path():
    """Path of the measured week in $GOVJAX_SHARED/data (when set), else <repo>/../shared/data.

    Skips when it is absent; fails instead when GOVJAX_REQUIRE_SHARED=1 (CI)."""
    from govjax.data import SHARED_WEEK, shared_data_path

    p = shared_data_path()
    if p is None:
        msg = (f"shared data {SHARED_WEEK} not found (looked in "
               + (f"$GOVJAX_SHARED={os.environ['GOVJAX_SHARED']}" if os.environ.get("GOVJAX_SHARED")
                  else "<repo>/../shared/data and <cwd>/../shared/data")
               + "); set GOVJAX_SHARED to the folder holding data/")
        if REQUIRE_SHARED:
            pytest.fail(msg + " -- GOVJAX_REQUIRE_SHARED=1 requires it")
        pytest.skip(msg)
    return p


@pytest.fixture(scope="session")
def shared_week(shared_week_path):
    """The measured week, read once per session as the command line reads it (FrequencyRecord)."""
    from govjax.data import read_frequency

    return read_frequency(shared_week_path)
