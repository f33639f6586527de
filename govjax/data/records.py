"""The frequency record and what is computed from one record alone.

Everything here is NumPy/pandas (no JAX): a record is prepared once, then handed to the
simulator as a deviation ``df = (f - 50) / 50`` [pu] on a uniform grid.

- :class:`FrequencyRecord` holds absolute frequency [Hz] on a uniform grid, with a ``report``
  of everything that was done to the data (JSON-serialisable); :class:`DataError` is every
  refusal of the data layer (it names the problem and the fix).
- :func:`effective_resolution_s` and :func:`change_point_interpolate`: much published 1 s data
  is a staircase sampled every ~10 s and held; ``change-point`` interpolation ramps between the
  change points so that the governor does not see steps that the grid never made (which
  reading a record gets is decided once, :mod:`govjax.data.reading`).
- :func:`amplitude_spectrum`, :func:`dominant_period_s`, :func:`spectrum_peaks` (paper Fig. 9).

Records are read by :mod:`govjax.data.readers`; the synthetic month is
:mod:`govjax.data.synthetic`.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np
import pandas as pd

F0 = 50.0
"""Nominal frequency [Hz]."""

OSCILLATION_BAND_S = (10.0, 200.0)
"""Default band [s] for :func:`dominant_period_s`: the grid's low-frequency oscillation (paper
Section 2.2: 60 s is typical). It leaves out the staircase of ~10 s publishing below and the
schedule periods (5, 15, 60 min) above; up to 1000 s the measured week's highest bin is the
15-minute schedule hump (~900 s) on a red continuum, not an oscillation."""


class DataError(ValueError):
    """Frequency data that govjax refuses: the message names the problem and the fix."""


# ============================================================================ the record
class UniformSeries:
    """What every uniformly sampled record has (frequency, GVO): ``n`` samples every
    ``interval_s`` from ``start`` (UTC, or None when the times are only relative).

    Two lengths, the same in every record, result and summary of govjax:

    - ``duration_s``: from the first sample to the last, (n - 1) x interval_s: the time a
      simulation covers (it runs over the n - 1 intervals between the samples);
    - ``span_s``: from the first sample to the end of the last one's interval, n x
      interval_s; ``end`` = start + span_s (an exclusive end, where the next sample would be).
    """

    def _values(self) -> np.ndarray:           # the samples; each record names its own
        raise NotImplementedError

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self._values().size)

    @property
    def duration_s(self) -> float:
        """From the first sample to the last [s]: (n - 1) x interval_s."""
        return (self.n - 1) * self.interval_s

    @property
    def span_s(self) -> float:
        """From the first sample to the end of the last one's interval [s]: n x interval_s."""
        return self.n * self.interval_s

    @property
    def end(self) -> Optional[pd.Timestamp]:
        """Time just after the last sample's interval (exclusive end), or None."""
        if self.start is None:
            return None
        return self.start + pd.Timedelta(seconds=self.span_s)

    def time_s(self) -> np.ndarray:
        """Seconds from the start of each sample."""
        return np.arange(self.n) * self.interval_s

    def _index(self, t, what: str) -> int:
        """First sample at or after t (a timestamp, naive = UTC, or seconds from the start)."""
        sec = as_seconds(t)
        if sec is None:
            if self.start is None:
                raise DataError(f"{what}={t!r} is a timestamp but the record has no start time: "
                                "give seconds from the start instead")
            ts = parse_bound(t, what)
            sec = (ts - self.start).total_seconds()
        return int(math.ceil(sec / self.interval_s - 1e-9))

    def _slice_indices(self, start, end) -> tuple:
        """(first sample, end sample, report entry) of [start, end) (see ``slice``)."""
        i0 = 0 if start is None else self._index(start, "start")
        i1 = self.n if end is None else self._index(end, "end")
        if start is not None and end is not None and i1 <= i0:
            raise DataError(f"start={start!r} is not before end={end!r}, so the slice holds no "
                            "samples: give a start earlier than the end")
        i0, i1 = max(0, i0), min(self.n, i1)
        if i1 <= i0:
            raise DataError(f"the slice start={start!r}, end={end!r} holds no samples of a record "
                            f"of {self.span_s:g} s starting at {self.start}: choose a "
                            "start before the end inside the record")
        entry = dict(start=None if start is None else str(start),
                     end=None if end is None else str(end), first_sample=i0, samples=i1 - i0)
        return i0, i1, entry

    def _sliced_start(self, i0: int):
        return None if self.start is None else self.start + pd.Timedelta(
            seconds=i0 * self.interval_s)


def _checked_samples(x, what: str, fix: str) -> np.ndarray:
    """The samples as a read-only 1-D float64 array, refused when empty or not finite."""
    a = np.array(x, dtype=np.float64, copy=True).reshape(-1)
    if a.size == 0:
        raise DataError(f"a {what} needs at least one sample")
    if not np.all(np.isfinite(a)):
        bad = int(np.flatnonzero(~np.isfinite(a))[0])
        raise DataError(f"the {what} has NaN/inf at sample {bad}: {fix}")
    a.setflags(write=False)
    return a


def _check_interval(interval_s) -> float:
    if isinstance(interval_s, bool) or not (isinstance(interval_s, (int, float, np.integer,
                                                                    np.floating))
                                             and interval_s > 0 and math.isfinite(interval_s)):
        raise DataError(f"interval_s = {interval_s!r} must be a positive number of seconds")
    return float(interval_s)


@dataclass(frozen=True, eq=False)
class FrequencyRecord(UniformSeries):
    """Absolute grid frequency on a uniform grid.

    ``hz``: float64 [Hz], no NaN, one sample every ``interval_s`` seconds starting at ``start``
    (a UTC ``pd.Timestamp``, or None when the times are only relative); ``source``: where the
    data came from; ``report``: a JSON-serialisable account of what was done to the data.
    """

    hz: np.ndarray
    interval_s: float
    start: Optional[pd.Timestamp] = None
    source: str = ""
    report: dict = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "hz", _checked_samples(
            self.hz, "frequency record", "interpolate gaps first (the readers do so up to "
                                         "max_gap_s)"))
        object.__setattr__(self, "interval_s", _check_interval(self.interval_s))
        if self.start is not None:
            object.__setattr__(self, "start", utc(self.start))

    def _values(self) -> np.ndarray:
        return self.hz

    @property
    def df(self) -> np.ndarray:
        """Frequency deviation (f - 50) / 50 [pu]."""
        return (self.hz - F0) / F0

    @property
    def segments(self) -> tuple:
        """The record as its own single segment (see :class:`govjax.data.segments.SegmentedRecord`
        for records split by long gaps)."""
        return (self,)

    def slice(self, start=None, end=None) -> "FrequencyRecord":
        """The samples in [start, end): timestamps, timestamp strings (naive = UTC), or
        seconds from the record's start (numbers or numeric strings)."""
        i0, i1, entry = self._slice_indices(start, end)
        rep = dict(self.report)
        rep["slices"] = list(rep.get("slices", [])) + [entry]
        return FrequencyRecord(self.hz[i0:i1], self.interval_s, self._sliced_start(i0),
                               self.source, rep)

    @classmethod
    def from_deviation(cls, df, interval_s: float = 1.0, start=None,
                       source: str = "an array of deviations") -> "FrequencyRecord":
        """A record from frequency deviations df = (f - 50) / 50 [pu], one every
        ``interval_s`` [s]: what the library makes of an array it is given."""
        x = np.asarray(df)
        if x.dtype.kind not in "biuf":
            raise DataError("df must hold numbers: a 1-D array of frequency deviations [pu], "
                            f"(f - 50) / 50; got an array of {x.dtype}")
        if x.ndim != 1:
            raise DataError(f"df must be 1-D (one frequency deviation per sample); got shape "
                            f"{x.shape}: pass one column, e.g. df[:, 0] or np.ravel(df)")
        x = x.astype(np.float64)
        if x.size and np.all(np.isfinite(x)) and np.max(np.abs(x)) > 0.02:
            raise DataError("df must be a deviation in pu ((f - 50) / 50); got values up to "
                            f"{np.max(np.abs(x)):.3g} pu ({np.max(np.abs(x)) * 50:.3g} Hz): "
                            "did you pass Hz? (a record in Hz: FrequencyRecord(hz, interval_s))")
        return cls(F0 * (1.0 + x), interval_s, start, source)

    def __repr__(self) -> str:
        return (f"FrequencyRecord(n={self.n}, interval_s={self.interval_s:g}, start={self.start}, "
                f"source={self.source!r})")


# ============================================================================ helpers
def utc(t) -> pd.Timestamp:
    """A timestamp in UTC (naive = UTC)."""
    ts = pd.Timestamp(t)
    return ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")


def as_seconds(t) -> Optional[float]:
    """A number or numeric string as seconds; None for anything else (a timestamp)."""
    if isinstance(t, (bool, np.bool_)):
        raise DataError(f"{t!r} is neither a timestamp nor seconds")
    if isinstance(t, (int, float, np.integer, np.floating)):
        return float(t)
    if isinstance(t, str):
        try:
            return float(t)
        except ValueError:
            return None
    return None


def parse_bound(t, what: str) -> pd.Timestamp:
    """A start/end bound given as a timestamp (naive = UTC), or a DataError that says how."""
    try:
        return utc(t)
    except (ValueError, TypeError) as e:
        raise DataError(f"{what}={t!r} is neither a timestamp nor seconds from the start "
                        f"({e}); use e.g. '2015-01-02 00:00' (UTC) or 3600") from None


def runs(mask: np.ndarray):
    """(starts, lengths) of the runs of True in a boolean array."""
    if mask.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    d = np.diff(np.concatenate([[0], mask.view(np.int8), [0]]))
    starts = np.flatnonzero(d == 1)
    return starts, np.flatnonzero(d == -1) - starts


# ============================================================================ resolution
def effective_resolution_s(hz: np.ndarray, interval_s: float) -> float:
    """Median time [s] between changes of value: ~10 s for data sampled every 10 s and held,
    even when stamped every second. ``inf`` when the value changes fewer than twice."""
    x = np.asarray(hz, np.float64)
    ch = np.flatnonzero(np.diff(x) != 0)
    if ch.size < 2:
        return math.inf
    return float(np.median(np.diff(ch)) * interval_s)


def pooled_resolution_s(xs, interval_s: float) -> float:
    """:func:`effective_resolution_s` pooled over several arrays (the segments of a record):
    the median number of samples between value changes, counted in chunks (no array of the
    record's length), times the interval."""
    counts: Counter = Counter()
    step = 1 << 22
    for x in xs:
        last = None
        for c0 in range(0, max(x.size - 1, 0), step):
            e = min(c0 + step, x.size - 1)
            ch = np.flatnonzero(x[c0 + 1:e + 1] != x[c0:e]) + c0
            if ch.size == 0:
                continue
            iv = np.diff(ch) if last is None else np.diff(np.concatenate([[last], ch]))
            last = int(ch[-1])
            u, c = np.unique(iv, return_counts=True)
            counts.update(dict(zip(u.tolist(), c.tolist())))
    total = sum(counts.values())
    if total == 0:
        return math.inf
    keys = sorted(counts)
    cum, half = 0, total / 2.0
    for i, k in enumerate(keys):        # the median of a multiset, as np.median
        cum += counts[k]
        if cum > half:
            return float(k * interval_s)
        if cum == half:
            return float((k + keys[i + 1]) / 2.0 * interval_s)
    return float(keys[-1] * interval_s)


def mean_std(xs) -> tuple[float, float]:
    """Mean and population std over several arrays (two passes, no concatenation)."""
    n = sum(x.size for x in xs)
    mean = sum(float(np.sum(x)) for x in xs) / n
    var = sum(float(np.sum((x - mean) ** 2)) for x in xs) / n
    return mean, math.sqrt(var)


def resolution_note(eff: float, interval_s: float) -> str:
    if eff >= 3 * interval_s:
        return (f"values change only every ~{eff:g} s although sampled every {interval_s:g} s: a "
                "staircase; the auto reading interpolates between change points")
    return f"values change about every sample ({eff:g} s)"


def change_points(x: np.ndarray) -> np.ndarray:
    """Indices of the knots: the first sample, the first sample of each new value, the last."""
    x = np.asarray(x)
    ch = np.flatnonzero(np.diff(x) != 0) + 1
    knots = np.concatenate([[0], ch, [x.size - 1]])
    return np.unique(knots)


def change_point_interpolate(x: np.ndarray) -> np.ndarray:
    """Linear interpolation between change points (see :func:`change_points`): a held staircase
    becomes ramps from each new value to the next, reaching every new value where it appeared."""
    x = np.asarray(x, np.float64)
    if x.size < 2:
        return x.copy()
    knots = change_points(x)
    return np.interp(np.arange(x.size, dtype=np.float64), knots.astype(np.float64), x[knots])


# ============================================================================ spectra
def _values_and_interval(x, interval_s):
    if isinstance(x, FrequencyRecord):
        return x.hz, x.interval_s if interval_s is None else interval_s
    if interval_s is None:
        raise DataError("interval_s is needed for an array (or pass a FrequencyRecord)")
    return np.asarray(x, np.float64), float(interval_s)


def amplitude_spectrum(hz_or_df, interval_s: Optional[float] = None
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum (paper Fig. 9): (frequency [Hz], amplitude).

    The mean is removed; amplitude is 2 |FFT| / N (|FFT| / N at the Nyquist bin), so a sine of
    amplitude A on an FFT bin shows A. Amplitude is in the units of the input (Hz for Hz or a
    Hz deviation, pu for df). The DC bin is left out. Accepts a :class:`FrequencyRecord`.
    """
    x, dt = _values_and_interval(hz_or_df, interval_s)
    n = x.size
    if n < 2:
        raise DataError("a spectrum needs at least two samples")
    X = np.fft.rfft(x - x.mean())
    a = np.abs(X) * (2.0 / n)
    if n % 2 == 0:
        a[-1] /= 2.0
    return np.fft.rfftfreq(n, dt)[1:], a[1:]


def band_mask(f: np.ndarray, band_s: Sequence[float]) -> np.ndarray:
    lo_s, hi_s = float(band_s[0]), float(band_s[1])
    if not (0 < lo_s < hi_s):
        raise DataError(f"band_s={tuple(band_s)} must be (shortest, longest) period, 0 < shortest "
                        "< longest [s]")
    return (f >= 1.0 / hi_s) & (f <= 1.0 / lo_s)


def dominant_period_s(hz_or_df, interval_s: Optional[float] = None,
                      band_s: Sequence[float] = OSCILLATION_BAND_S) -> float:
    """Period [s] of the highest amplitude-spectrum bin with a period inside ``band_s``
    (shortest, longest) [s]; default :data:`OSCILLATION_BAND_S` (10..200 s)."""
    x, dt = _values_and_interval(hz_or_df, interval_s)
    f, a = amplitude_spectrum(x, dt)
    m = band_mask(f, band_s)
    if not m.any():
        raise DataError(f"no spectrum bin has a period within {tuple(band_s)} s for "
                        f"{x.size} samples at {dt:g} s: use a longer record or a wider band_s")
    fb, ab = f[m], a[m]
    return float(1.0 / fb[np.argmax(ab)])


def spectrum_peaks(freq_hz: np.ndarray, amplitude: np.ndarray, n: int = 5,
                   band_s: Sequence[float] = (2.0, 1000.0)) -> list[tuple[float, float]]:
    """The ``n`` highest local maxima of an amplitude spectrum with periods in ``band_s`` [s]:
    [(frequency [Hz], amplitude)], highest first."""
    f, a = np.asarray(freq_hz), np.asarray(amplitude)
    if a.size < 3:
        return [(float(fi), float(ai)) for fi, ai in zip(f, a)]
    loc = np.zeros(a.size, bool)
    loc[1:-1] = (a[1:-1] >= a[:-2]) & (a[1:-1] > a[2:])
    idx = np.flatnonzero(loc & band_mask(f, band_s))
    idx = idx[np.argsort(a[idx])[::-1][:n]]
    return [(float(f[i]), float(a[i])) for i in idx]

