"""Data layer: reading measured frequency and GVO records, the synthetic month, spectra.

Knows nothing of the model or the simulation; everything above reads records through here.
"""

from .records import *  # noqa: F401,F403
from .records import (DataError, FrequencyRecord, SHARED_WEEK, change_point_interpolate,  # noqa: F401
                      input_for_scan, load_frequency, shared_data_path, shared_dir,
                      synthetic_nordic)
