"""A ``Study``: one record, read one way, on one plant, with one set of numerics.

Everything a result is computed from, decided once and carried to every entry point, command
and report::

    record (data layer) --decide the reading once--> Study --simulate / batch / trace / ...--> result

- the **record**: a ``FrequencyRecord``, a ``SegmentedRecord`` (long gaps split it) or an
  array of deviations [pu] (sampled every ``interval_s``);
- the **reading** (``govjax.data.reading``): how the record is read between its samples,
  decided on its measured samples (``auto``: between change points for a ~10 s staircase,
  else linear), the same for every segment and every job;
- the **plant** (``model.plant``): its settings in service (the grid inverse's reference
  governor, and the settings simulated when none are given), its actuator, turbine and grid,
  traced;
- the **numerics** (``model.numerics``): integration step, output step, threshold;
- the **segments**: each a scan input from the steady state at its own first sample, those
  shorter than ``min_segment_s`` left out (listed).

Its jobs: ``simulate``, ``simulate_batch`` (many settings, one compiled program, sharded over
every device JAX sees), ``trace``, ``gradients``, ``stability`` and ``cost``. ``simulate``
(the library's ``govjax.simulate``) takes a record, an array or a Study, so that the obvious
call gives what the command line gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np

from ..data.reading import Reading, decide
from ..data.records import DataError, FrequencyRecord
from ..data.segments import SegmentedRecord, segments_of
from ..defaults import MIN_SEGMENT_S, TEMPERATURE_PU
from ..model.governor import GovernorParams
from ..model.numerics import Numerics
from ..model.plant import DEFAULT_PLANT, Plant, PlantConstants, constants_of
from . import batch as _batch
from . import drivers
from .cost import CostCounter, Simulations
from .indicators import merge_mean_std


MEASURED_READING = ("measured_mean_offset_hz and measured_std_hz are the input as the "
                    "simulation reads it ({reading}), taken at the input samples; data "
                    "inspect's std_hz is that of the cleaned samples themselves")


class UnstableSettings(ValueError):
    """Settings whose linearised closed loop (or governor droop loop) has a growing mode on
    the study's plant; ``stability`` holds the dict of ``Study.stability``."""

    def __init__(self, message: str, stability: dict):
        super().__init__(message)
        self.stability = stability


@dataclass(frozen=True)
class Segment:
    """One uninterrupted piece of a study's record and its scan input."""

    index: int
    record: FrequencyRecord
    df: np.ndarray
    """The scan's input: (f - 50) / 50 [pu], read as the study's reading says."""
    simulated: bool
    """False: shorter than the study's ``min_segment_s``, left out."""

    def info(self) -> dict:
        """The segment as a result lists it: its ``index``, ``start`` (a timestamp string, or
        None for a record without timestamps), ``samples`` and ``duration_s`` (first sample to
        last [s])."""
        r = self.record
        return dict(index=self.index, start=None if r.start is None else str(r.start),
                    samples=r.n, duration_s=r.duration_s)


def _as_record(record, interval_s: float):
    if isinstance(record, (FrequencyRecord, SegmentedRecord)):
        return record
    if isinstance(record, (list, tuple)) and record and all(
            isinstance(r, FrequencyRecord) for r in record):
        return record[0] if len(record) == 1 else SegmentedRecord(tuple(record))
    try:
        return FrequencyRecord.from_deviation(drivers.as_record(record), interval_s)
    except (TypeError, ValueError) as e:
        raise type(e)(f"{e} (a Study takes a FrequencyRecord or SegmentedRecord from "
                      "govjax.data.read_frequency, or an array of deviations [pu])") from None


def _known_fields(settings) -> None:
    unknown = sorted(set(settings) - set(GovernorParams._fields))
    if unknown:
        raise TypeError(f"unknown settings {unknown}; known: {GovernorParams._fields}")


def settings_of(settings, base: GovernorParams) -> GovernorParams:
    """Settings from a ``GovernorParams``, or a dict of some of its fields over ``base``.

    ``settings``: None (``base`` itself), a ``GovernorParams`` (returned as it is) or a dict
    of some of its fields (converted to float, the others taken from ``base``); an unknown field
    or any other type raises TypeError. ``base``: the settings a dict changes (usually the
    plant's in service)."""
    if settings is None:
        return base
    if isinstance(settings, GovernorParams):
        return settings
    if isinstance(settings, dict):
        _known_fields(settings)
        return base._replace(**{k: float(v) for k, v in settings.items()})
    raise TypeError(f"settings must be a GovernorParams or a dict of its fields, got "
                    f"{type(settings).__name__}")


class Study:
    """One record, read one way, on one plant, with one set of numerics (module docstring).

    ``record``: a FrequencyRecord, a SegmentedRecord or an array of deviations [pu] sampled
    every ``interval_s`` [s]; ``plant``: a ``Plant`` (default the paper's); ``numerics``: the
    integration and output steps, the threshold, and the requested reading
    (``numerics.input_interp``: auto, hold, linear or change-point); ``min_segment_s``:
    segments shorter than this [s] are left out (a record of one segment shorter than it is
    refused).
    """

    def __init__(self, record, plant: Plant = DEFAULT_PLANT, numerics: Numerics = Numerics(), *,
                 interval_s: float = 1.0, min_segment_s: float = MIN_SEGMENT_S):
        if not isinstance(plant, Plant):
            raise TypeError(f"plant must be a govjax Plant (read_plant(FILE) or Plant()), got "
                            f"{type(plant).__name__}")
        if not isinstance(numerics, Numerics):
            raise TypeError(f"numerics must be a govjax Numerics, got {type(numerics).__name__}")
        if not (isinstance(min_segment_s, (int, float)) and math.isfinite(min_segment_s)
                and min_segment_s >= 0):
            raise ValueError(f"min_segment_s = {min_segment_s!r} must be >= 0 s (0 simulates "
                             "every segment)")
        self.record = _as_record(record, interval_s)
        self.plant = plant
        self.requested = numerics
        self.reading: Reading = decide(self.record, numerics.input_interp)
        self.numerics = replace(numerics, input_interp=self.reading.scan)
        """The numerics as the scan runs them (``input_interp`` hold or linear)."""
        self.min_segment_s = float(min_segment_s)
        segs = segments_of(self.record)
        self.segments = tuple(
            Segment(i, s, self.reading.input_of(s),
                    s.duration_s >= self.min_segment_s and s.n >= 2)
            for i, s in enumerate(segs))
        if not any(s.simulated for s in self.segments):
            if len(segs) == 1:
                r = segs[0]
                if r.n < 2:
                    raise DataError(f"the frequency record needs at least two samples; got "
                                    f"{r.n}")
                raise DataError(f"the record spans only {r.duration_s:g} s ({r.n} samples), "
                                f"shorter than min_segment_s={self.min_segment_s:g} s: give a "
                                "longer record (or a smaller min_segment_s)")
            raise DataError(f"no segment was simulated: all {len(segs)} are shorter than "
                            f"min_segment_s={self.min_segment_s:g} s")
        self.make_config()   # the numerics fit the record and the plant's actuator
        self._stability: dict = {}

    # ------------------------------------------------------------------ what it holds
    @property
    def interval_s(self) -> float:
        return self.record.interval_s

    @property
    def constants(self) -> PlantConstants:
        """The plant as the scan takes it (traced)."""
        return constants_of(self.plant)

    @property
    def simulated(self) -> tuple:
        """The segments that are simulated."""
        return tuple(s for s in self.segments if s.simulated)

    @property
    def inputs(self) -> list:
        """The scan input of every simulated segment."""
        return [s.df for s in self.simulated]

    @property
    def segmented(self) -> bool:
        return len(self.segments) > 1

    @property
    def duration_s(self) -> float:
        """First sample to last, summed over the simulated segments [s]."""
        return float(sum(s.record.duration_s for s in self.simulated))

    @property
    def n_steps(self) -> int:
        """Integration steps of one full simulation (every simulated segment)."""
        n_sub = int(round(self.interval_s / self.numerics.dt))
        return int(sum((s.record.n - 1) * n_sub for s in self.simulated))

    def settings(self, **given) -> GovernorParams:
        """The plant's settings in service, with the ``given`` ones (None: kept) changed."""
        return settings_of({k: v for k, v in given.items() if v is not None},
                           self.plant.settings)

    def summary(self) -> dict:
        """The data summary of every result: source, interval, duration (first to last
        sample), samples, start, the reader's report, the reading used (``input_interp_used``)
        and, for a segmented record, its segments."""
        rec = self.record
        info = dict(source=getattr(rec, "source", ""), interval_s=rec.interval_s,
                    duration_s=float(sum(s.record.duration_s for s in self.segments)),
                    samples=int(sum(s.record.n for s in self.segments)),
                    start=str(rec.start) if rec.start is not None else None,
                    report=getattr(rec, "report", {}),
                    input_interp_used=self.reading.why)
        r = info["report"].get("resampled")
        if r:
            info["resampled"] = f"{r['from_s']:g} s -> {r['to_s']:g} s, {r['method']}"
        if self.reading.bridged_gaps:
            info["long_gaps_interpolated"] = [dict(start=s, length_s=n)
                                              for s, n in self.reading.bridged_gaps]
        if self.segmented:
            info["segments"] = [s.info() for s in self.segments]
        return info

    def numerics_info(self) -> dict:
        """The numerics as every result prints them: ``input_interp`` what the input got
        (change-point, linear, hold), ``scan_interp`` what the scan did between its samples."""
        d = self.numerics.as_dict()
        d["scan_interp"] = self.reading.scan
        d["input_interp"] = self.reading.used
        return d

    def result_dict(self, result: drivers.SimResult, settings=None) -> dict:
        """A run's result as every command's JSON has it: the indicators (``movements`` an
        integer in exact mode), the means themselves (``freq_mean_hz``, ``measured_mean_hz``;
        the ``*_offset_hz`` are 50 Hz minus them), what the measured statistics are, and the
        settings, numerics, data summary, plant and stability of the study."""
        from ..model.plant import plant_dict

        p = settings_of(settings, self.plant.settings)
        d = result.as_dict()
        for mean, off in (("freq_mean_hz", "freq_mean_offset_hz"),
                          ("measured_mean_hz", "measured_mean_offset_hz")):
            d[mean] = 50.0 - float(d[off])
        d["measured_reading"] = MEASURED_READING.format(reading=self.reading.why)
        d.update(settings={k: float(v) for k, v in p._asdict().items()},
                 numerics=self.numerics_info(), data=self.summary(), mode=result.mode,
                 plant=plant_dict(self.plant), stable=True, stability=self.stability(p))
        return d

    def __repr__(self) -> str:
        return (f"Study({self.record!r}, reading {self.reading.used}, plant "
                f"{self.plant.source!r}, dt {self.numerics.dt:g} s)")

    # ------------------------------------------------------------------ derived studies
    def with_plant(self, plant: Plant) -> "Study":
        """The same record, reading and numerics on another plant."""
        return self._derived(self.record, plant, self.numerics)

    def with_numerics(self, **changes) -> "Study":
        """The same record and reading with some numerics changed (e.g. ``dt=0.05``).

        ``changes``: fields of ``Numerics`` and their new values (``dataclasses.replace``: an
        unknown field raises TypeError); ``input_interp`` is refused, since the reading is
        decided once per study."""
        if "input_interp" in changes:
            raise TypeError("the reading is decided once per study: build a new Study to read "
                            "the record another way")
        return self._derived(self.record, self.plant, replace(self.numerics, **changes))

    def slice(self, start=None, end=None) -> "Study":
        """The study of the samples in [start, end) (timestamps, or seconds from the start),
        read as this study reads its whole record."""
        return self._derived(self.record.slice(start, end), self.plant, self.numerics)

    def longest(self) -> "Study":
        """The study of the longest segment alone (the first of equal ones)."""
        seg = max(self.segments, key=lambda s: s.record.n)
        return self._derived(seg.record, self.plant, self.numerics)

    def _derived(self, record, plant, numerics) -> "Study":
        new = object.__new__(Study)
        new.record, new.plant, new.requested = record, plant, self.requested
        new.reading, new.numerics, new.min_segment_s = self.reading, numerics, self.min_segment_s
        new.segments = tuple(Segment(i, s, self.reading.input_of(s),
                                     s.duration_s >= self.min_segment_s and s.n >= 2)
                             for i, s in enumerate(segments_of(record)))
        if not any(s.simulated for s in new.segments):
            raise DataError(f"no segment of {record!r} is at least min_segment_s="
                            f"{self.min_segment_s:g} s long")
        new.make_config()
        new._stability = {}
        return new

    # ------------------------------------------------------------------ checks
    def make_config(self, mode: str = "exact", open_loop: bool = True, closed_loop: bool = True):
        """The scan's static configuration for this study (``engine.make_config``): its
        interval, numerics and actuator, with ``mode`` (exact or smooth), ``open_loop`` (run
        the governor under study on the measured frequency: the movement indicators) and
        ``closed_loop`` (run the grid inverse and the closed loop: the frequency statistics).
        Raises ValueError for numerics that do not fit the record or the actuator."""
        from .engine import make_config

        return make_config(self.interval_s, self.numerics, mode, open_loop, closed_loop,
                           self.plant.actuator)

    def stability(self, settings=None) -> dict:
        """The linear stability of ``settings`` (default: the plant's in service) on the
        study's plant at its integration step (``model.linear.stability``); cached."""
        from ..model.governor import validate_settings
        from ..model.linear import stability

        p = settings_of(settings, self.plant.settings)
        validate_settings(p, self.plant.actuator)
        key = tuple(float(v) for v in p)
        if key not in self._stability:
            self._stability[key] = stability(p, self.numerics.dt, self.plant.actuator,
                                             self.plant.grid)
        return self._stability[key]

    def require_stable(self, settings=None, what: str = "the settings") -> dict:
        """``stability`` of ``settings`` (default: the plant's in service; a dict of some
        fields changes them), raising ``UnstableSettings`` (naming the growing mode) when a mode
        does not decay. ``what``: how the error message names the settings (e.g. "the tuned
        settings")."""
        p = settings_of(settings, self.plant.settings)
        st = self.stability(p)
        if not st["stable"]:
            from ..model.linear import mode_text

            raise UnstableSettings(f"{what} (kp {p.kp:g}, ki {p.ki:g}, bp {p.bp:g}) are "
                                   f"unstable: {mode_text(st['slowest_mode'])}", st)
        return st

    def cost(self, job=None) -> dict:
        """What ``job`` costs on this study, in full simulations (``sim.cost``), estimated by
        the same counter that the job's run charges; default one simulation."""
        counter = CostCounter(self.n_steps)
        (job or Simulations(1)).charge(self, counter)
        return dict(counter.counts)

    def counter(self) -> CostCounter:
        """A fresh counter in this study's full simulations (what a job charges as it runs)."""
        return CostCounter(self.n_steps)

    # ------------------------------------------------------------------ jobs
    def simulate(self, settings=None, *, mode: str = "exact", temperature: Optional[float] = None,
                 wear=None, damage_exponent: float = 0.0, open_loop: bool = True,
                 closed_loop: bool = True, progress: bool = False) -> drivers.SimResult:
        """One setting (default: the plant's in service; a dict of some fields changes them)
        over every simulated segment, each from the steady state at its first sample; the
        segments' indicators merged (sums; frequency moments from counts, means and stds).

        ``settings``: a ``GovernorParams`` or a dict of some of its fields (None: the plant's
        in service). ``mode``: exact or smooth; ``temperature``: the smooth corners' width [pu]
        (default 1e-6 in smooth mode, 0 in exact mode); ``wear``: True or a ``WearSpec`` for
        rainflow counts (one uninterrupted record); ``damage_exponent``: the smooth damage
        proxy's M (0: off; >= 1 in smooth mode). ``open_loop``: simulate the governor under
        study on the measured frequency (the movement indicators; NaN without it);
        ``closed_loop``: simulate the closed loop (the frequency statistics; NaN without it).
        ``progress``: show a progress bar (over chunks for one segment, over segments for
        several)."""
        p = settings_of(settings, self.plant.settings)
        temperature = _temperature(mode, temperature)
        if wear not in (None, False) and len(self.simulated) > 1:
            raise ValueError(f"wear counts need one uninterrupted record, but long gaps split "
                             f"this one into {len(self.segments)} segments: choose one with "
                             "start/end (Study.slice)")
        runs = [drivers.simulate_array(
            seg.df, p, interval_s=self.interval_s, numerics=self.numerics, plant=self.constants,
            mode=mode, temperature=temperature, open_loop=open_loop, closed_loop=closed_loop,
            progress=progress and len(self.simulated) == 1, wear=wear,
            damage_exponent=damage_exponent)
            for seg in _progress(self.simulated, progress, "segments")]
        return self._merged(runs)

    def simulate_batch(self, settings, *, mode: str = "exact",
                       temperature: Optional[float] = None,
                       batch_size: int = _batch.DEFAULT_BATCH, devices=None,
                       progress: bool = False) -> drivers.SimResult:
        """Many settings (``batch.stack_settings``: a list, a dict of arrays, ...) as one
        compiled, vmapped program sharded over ``devices`` (default every device JAX sees):
        a ``SimResult`` of arrays [n_settings], equal to ``simulate`` setting by setting.

        ``settings``: what ``batch.stack_settings`` takes (a list of GovernorParams or dicts,
        a GovernorParams of arrays, a dict of arrays); a field a dict leaves out takes the
        plant's settings in service, as ``simulate`` does. ``mode``: exact or
        smooth; ``temperature``: the smooth corners' width [pu] (default 1e-6 in smooth mode,
        0 in exact mode); ``batch_size``: settings per compiled call (default
        ``batch.DEFAULT_BATCH``, 64; rounded up to a multiple of the device count);
        ``progress``: show a progress bar over batches x chunks."""
        temperature = _temperature(mode, temperature)
        drivers.check_mode(mode, temperature)
        settings = _over(settings, self.plant.settings)
        runs = [_batch.simulate_batch(
            seg.df, settings, interval_s=self.interval_s, numerics=self.numerics,
            plant=self.constants, mode=mode, temperature=temperature, batch_size=batch_size,
            devices=devices, progress=progress)
            for seg in self.simulated]
        return self._merged(runs)

    def trace(self, settings=None, *, start_s: float = 0.0, duration_s: float = 3600.0,
              mode: str = "exact", temperature: Optional[float] = None) -> dict:
        """Time series at the output step over [start_s, start_s + duration_s) [s from the
        record's first sample, gaps counted], simulated from the start of the segment that
        holds the window (``drivers.trace_array``): its arrays (``t_s``, ``f_meas_hz``,
        ``y_open``, ``y_ref``, ``y_cl``, ``f_cl_hz``, ``dpl``), the ``segment`` that holds it,
        the window's ``start`` (a timestamp, or None) and the closed loop's ``freq_std_hz`` over
        it (NaN where it diverged).

        ``settings``: a ``GovernorParams`` or a dict of some of its fields (None: the plant's
        in service); ``start_s``, ``duration_s``: the window [s] (default the first hour); it
        must lie inside one segment. ``mode``: exact or smooth; ``temperature``: the smooth
        corners' width [pu] (default 1e-6 in smooth mode, 0 in exact mode)."""
        p = settings_of(settings, self.plant.settings)
        seg, at = self._segment_at(start_s, duration_s)
        tr = drivers.trace_array(seg.df, p, start_s=at, duration_s=duration_s,
                                 interval_s=self.interval_s, numerics=self.numerics,
                                 plant=self.constants, mode=mode,
                                 temperature=_temperature(mode, temperature))
        tr["t_s"] = tr["t_s"] + (start_s - at)
        tr["segment"] = seg.info()
        r0 = seg.record.start
        tr["start"] = None if r0 is None else r0 + _timedelta(at)
        f = tr["f_cl_hz"]
        tr["freq_std_hz"] = float(np.std(f)) if np.all(np.isfinite(f)) else math.nan
        return tr

    def gradients(self, settings=None, *, temperature: float = TEMPERATURE_PU, **options) -> dict:
        """Smooth-mode values and derivatives of the indicators (``sensitivity.gradients``;
        ``options``: wrt, outputs, method, mode, chunk_intervals, weights) on one
        uninterrupted record.

        ``settings``: the point of differentiation, a ``GovernorParams`` or a dict of some of
        its fields (None: the plant's in service); ``temperature``: the smooth corners' width
        [pu] (default 1e-6). A record split by long gaps raises ValueError."""
        from .sensitivity import gradients

        p = settings_of(settings, self.plant.settings)
        if len(self.simulated) != 1:
            raise ValueError(f"gradients need one uninterrupted record, but long gaps split this "
                             f"one into {len(self.segments)} segments: choose one with "
                             "start/end (Study.slice)")
        return gradients(self.simulated[0].df, p, interval_s=self.interval_s,
                         numerics=self.numerics, temperature=temperature, plant=self.constants,
                         **options)

    def spectrum(self, n_peaks: int = 5) -> dict:
        """The single-sided amplitude spectrum (paper Figure 9) of the longest segment's input
        as the study reads it [Hz]: ``frequency_hz``, ``amplitude_hz``, ``dominant_period_s``
        (``data.dominant_period_s``), the ``n_peaks`` highest ``peaks`` and the ``segment``."""
        from ..data.records import amplitude_spectrum, dominant_period_s, spectrum_peaks

        seg = max(self.segments, key=lambda s: s.record.n)
        x = seg.df * 50.0
        f, a = amplitude_spectrum(x, self.interval_s)
        return dict(frequency_hz=f, amplitude_hz=a,
                    dominant_period_s=dominant_period_s(x, self.interval_s),
                    peaks=[dict(frequency_hz=float(fi), period_s=float(1 / fi),
                                amplitude_hz=float(ai))
                           for fi, ai in spectrum_peaks(f, a, n=n_peaks)],
                    segment=seg.info())

    # ------------------------------------------------------------------ internals
    def _segment_at(self, start_s: float, duration_s: float):
        t0 = self.record.start
        for seg in self.segments:
            r = seg.record
            off = 0.0 if t0 is None or r.start is None else (r.start - t0).total_seconds()
            if off <= start_s and start_s + duration_s <= off + r.duration_s + 1e-9:
                return seg, start_s - off
        spans = ", ".join(f"{s.record.start} {s.record.duration_s:g} s"
                          for s in self.segments[:6])
        raise ValueError(f"the window {start_s:g} s + {duration_s:g} s does not lie inside "
                         f"one segment of this record (from its first sample; "
                         f"{len(self.segments)} segment(s): {spans}): choose a window inside one")

    def _merged(self, runs: Sequence[drivers.SimResult]) -> drivers.SimResult:
        if not self.segmented:
            return runs[0]
        segs = self.simulated
        per = tuple(dict(s.info(), input_interp=self.reading.why, **r.as_dict())
                    for s, r in zip(segs, runs)) if np.ndim(runs[0].distance_pu) == 0 else ()
        skipped = tuple(dict(s.info(), why=f"shorter than min_segment_s="
                                           f"{self.min_segment_s:g} s")
                        for s in self.segments if not s.simulated)
        total = merge_results(runs, [float(s.record.n - 1) for s in segs])
        return total._replace(segments=per, skipped=skipped)


def _over(settings, base: GovernorParams):
    """Batch settings whose dicts leave fields out: those fields from ``base``."""
    from collections.abc import Mapping

    if isinstance(settings, GovernorParams):
        return settings
    if isinstance(settings, Mapping):
        _known_fields(settings)
        return {k: settings.get(k, getattr(base, k)) for k in GovernorParams._fields}
    return [s if isinstance(s, GovernorParams) else settings_of(dict(s), base)
            for s in settings]


def _timedelta(seconds: float):
    import pandas as pd

    return pd.Timedelta(seconds=float(seconds))


def _temperature(mode: str, temperature) -> float:
    if temperature is None:
        return TEMPERATURE_PU if mode == "smooth" else 0.0
    return temperature


def _progress(items, on: bool, desc: str):
    if on and len(items) > 1:
        from tqdm.auto import tqdm

        return tqdm(items, desc=desc, unit="segment", leave=False)
    return items


def merge_results(results: Sequence[drivers.SimResult], counts: Sequence[float]
                  ) -> drivers.SimResult:
    """One result from separately simulated segments, ``counts[i]`` statistics samples in
    ``results[i]``: distance, amount, raw distance, minutes outside the band and the damage
    proxy summed; the frequency means and stds merged exactly. Works on batched (array)
    results too, setting by setting."""
    def total(k):
        return sum(np.asarray(getattr(r, k), np.float64) for r in results)

    def merged(mean_key, std_key):
        means = [-np.asarray(getattr(r, mean_key), np.float64) for r in results]
        stds = [np.asarray(getattr(r, std_key), np.float64) for r in results]
        out = np.vectorize(lambda *ms: merge_mean_std(
            [(c, ms[i], ms[len(counts) + i]) for i, c in enumerate(counts)])[1:],
            otypes=[float, float])(*means, *stds)
        return -out[0], out[1]

    off, std = merged("freq_mean_offset_hz", "freq_std_hz")
    moff, mstd = merged("measured_mean_offset_hz", "measured_std_hz")
    scalar = np.ndim(results[0].distance_pu) == 0
    fix = (lambda v: float(v)) if scalar else (lambda v: np.asarray(v))
    r0 = results[0]
    moves = fix(total("movements"))
    if r0.mode == "exact":          # a count in exact mode
        moves = int(round(moves)) if scalar and np.isfinite(moves) else moves
    return drivers.SimResult(
        fix(total("distance_pu")), moves, fix(total("raw_distance_pu")),
        fix(off), fix(std), fix(moff), fix(mstd), float(sum(r.duration_s for r in results)),
        fix(total("freq_minutes_outside_band")), fix(total("measured_minutes_outside_band")),
        fix(total("damage_proxy")), mode=r0.mode)


def study_of(record, *, plant: Optional[Plant] = None, numerics: Optional[Numerics] = None,
             interval_s: float = 1.0, min_segment_s: float = MIN_SEGMENT_S) -> Study:
    """``record`` as a Study: a Study is returned as it is (giving ``plant`` or ``numerics``
    with one is refused: they are decided already), anything else (a record, an array) becomes
    one on ``plant`` (default the paper's) with ``numerics`` (default ``Numerics()``).

    ``interval_s``: the sampling interval [s] of an array of deviations (a record carries its
    own); ``min_segment_s``: segments shorter than this [s] are left out (default 60 s). Both
    are ignored when ``record`` is a Study."""
    if isinstance(record, Study):
        if plant is not None or numerics is not None:
            raise TypeError("a Study carries its plant and numerics already: use "
                            "study.with_plant(...) / study.with_numerics(...), or pass a record")
        return record
    return Study(record, DEFAULT_PLANT if plant is None else plant,
                 Numerics() if numerics is None else numerics, interval_s=interval_s,
                 min_segment_s=min_segment_s)


def simulate(record, settings=None, *, plant: Optional[Plant] = None,
             numerics: Optional[Numerics] = None, interval_s: float = 1.0,
             min_segment_s: float = MIN_SEGMENT_S, mode: str = "exact",
             temperature: Optional[float] = None, wear=None, damage_exponent: float = 0.0,
             progress: bool = False) -> drivers.SimResult:
    """Simulate one setting over a record: what ``govjax simulate`` computes.

    ``record``: a Study, a FrequencyRecord or SegmentedRecord (``govjax.data.read_frequency``)
    or an array of deviations (f - 50) / 50 [pu] every ``interval_s`` [s]. The record is read
    between its samples as ``numerics.input_interp`` asks (default ``auto``: between change
    points for a ~10 s staircase, as the command line does). ``settings``: a GovernorParams or
    a dict of some fields (default: the plant's in service). See ``Study.simulate``.

    ``plant``: a ``Plant`` (default the paper's); ``numerics``: a ``Numerics`` (default
    ``Numerics()``); neither may be given with a Study. ``min_segment_s``: segments shorter
    than this [s] are left out (default 60 s). ``mode``: exact or smooth; ``temperature``: the
    smooth corners' width [pu] (default 1e-6 in smooth mode, 0 in exact mode); ``wear``: True
    or a ``WearSpec`` for the rainflow counts (one uninterrupted record); ``damage_exponent``:
    the smooth damage proxy's M (0: off); ``progress``: show a progress bar.

    >>> import numpy as np, govjax
    >>> df = 0.00035 * np.sin(2 * np.pi * np.arange(601.0) / 60)
    >>> r = govjax.simulate(df)
    >>> round(float(r.distance_pu), 3) > 0
    True
    """
    drivers.check_mode(mode, _temperature(mode, temperature))
    st = study_of(record, plant=plant, numerics=numerics, interval_s=interval_s,
                  min_segment_s=min_segment_s)
    return st.simulate(settings, mode=mode, temperature=temperature, wear=wear,
                       damage_exponent=damage_exponent, progress=progress)
