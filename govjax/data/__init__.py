"""Data layer: reading measured frequency and GVO records, the synthetic month, spectra.

Knows nothing of the model or the simulation; everything above reads records through here.

- :mod:`.records`: :class:`FrequencyRecord`, :class:`DataError`, resolution, spectra;
- :mod:`.reading`: how a record is read between its samples, decided once (:func:`decide`);
- :mod:`.readers`: :func:`read_frequency` (and its strict form :func:`load_frequency`), one
  pipeline for every source and quantity: :mod:`.sources` (files, folders, archives),
  :mod:`.parse` and :mod:`.columns` (text and Parquet), :mod:`.dates`, :mod:`.units`,
  :mod:`.layouts`, :mod:`.timezones`,
  :mod:`.pipeline` (the cleaning);
- :mod:`.gvo`: the guide-vane opening reader; :mod:`.inspect`: what ``data inspect`` prints;
- :mod:`.synthetic`: the embedded synthetic Nordic month.
"""

from .gvo import GVORecord, read_gvo  # noqa: F401
from .inspect import summary, summary_text  # noqa: F401
from .readers import header_names, load_frequency, read_frequency, read_series  # noqa: F401
from ..defaults import INPUT_INTERPS  # noqa: F401
from .reading import Reading, decide  # noqa: F401
from .records import (F0, OSCILLATION_BAND_S, DataError, FrequencyRecord,  # noqa: F401
                      UniformSeries, amplitude_spectrum, change_point_interpolate,
                      change_points, dominant_period_s, effective_resolution_s,
                      spectrum_peaks)
from .segments import SegmentedRecord  # noqa: F401
from .sources import SHARED_WEEK, shared_data_path, shared_dir  # noqa: F401
from .synthetic import (LINE_BAND_S, RESOURCE, fit_synthetic_coefficients,  # noqa: F401
                        synthesize, synthetic_coefficients, synthetic_nordic)
from .units import UNITS, detect_unit  # noqa: F401
