"""What a frequency record holds and what cleaning did: what ``govjax data inspect`` prints."""

from __future__ import annotations

import numpy as np

from .._json import jsonable
from .reading import decide
from .records import F0, DataError, dominant_period_s, mean_std, pooled_resolution_s


STD_READING = ("the samples as read, one every sampling_s, gaps interpolated; not comparable "
               "with simulate's measured std, which is taken over the simulator's input "
               "(interpolated between samples)")
"""What ``std_hz_raw_samples`` is the std of (printed with it)."""


def summary(rec) -> dict:
    """What ``govjax data inspect`` prints: the summary keys, then the report.

    ``span_s`` (first sample to the end of the last, gaps included: n samples every
    ``sampling_s`` span n x sampling_s), ``duration_s`` (first sample to the last of each
    segment, summed, gaps excluded: (n - 1) x sampling_s, what a simulation covers and every
    result's ``duration_s``), ``sampling_s`` (the
    file's sampling interval), ``effective_resolution_s`` (median time between value
    changes), ``input_interp_used`` (how a simulation reads the record by default, the auto
    reading of ``data.reading.decide``), ``gaps`` (each: start, length_s, action), ``mean_offset_hz`` (50 - mean),
    ``std_hz`` (= ``std_hz_raw_samples``: the std of the samples as read, one every
    ``sampling_s`` with gaps interpolated, not of the simulator's input, which is interpolated
    between samples; ``std_hz_reading`` says so), ``minutes_outside_49_9_50_1`` (time outside
    49.9..50.1 Hz), ``dominant_period_s`` (10..200 s band, longest segment; None for a constant
    record), ``effective_resolution_s`` (None when the values never change), ``unit`` (as given
    or detected, with how), ``date_format`` (how the dates were read, when the times have
    dates)."""
    from .segments import segments_of

    segs = segments_of(rec)
    r = rec.report
    iv = segs[0].interval_s
    outside = sum(int(np.count_nonzero((s.hz < 49.9) | (s.hz > 50.1))) for s in segs) * iv / 60
    longest = max(segs, key=lambda s: s.n)
    mean, std = mean_std([s.hz for s in segs])
    try:
        dom = dominant_period_s(longest) if std > 0 else None
    except DataError:
        dom = None
    span = (segs[-1].end - segs[0].start).total_seconds() if segs[0].start is not None else \
        (sum(s.span_s for s in segs) + sum(g["length_s"] for g in r.get("gaps", {}).get(
            "listed", []) if g.get("action") == "split"))
    unit = r.get("unit", {})
    out = dict(
        source=getattr(rec, "source", ""),
        format=r.get("format", {}).get("layout"),
        start=None if segs[0].start is None else str(segs[0].start),
        end=None if segs[-1].end is None else str(segs[-1].end),
        span_s=float(span),
        duration_s=float(sum((x.n - 1) * x.interval_s for x in segs)),
        sampling_s=float(r.get("sampling_s", iv)),
        interval_s=float(iv),
        samples=int(sum(x.n for x in segs)),
        effective_resolution_s=r.get("effective_resolution_s",
                                     pooled_resolution_s([s.hz for s in segs], iv)),
        input_interp_used=decide(rec).why,
        gaps=[dict(start=g["start"], length_s=g["length_s"], action=g.get("action",
                                                                          "interpolated"))
              for g in r.get("gaps", {}).get("listed", [])],
        segments=len(segs),
        mean_offset_hz=float(F0 - mean),
        std_hz=float(std),
        std_hz_raw_samples=float(std),
        std_hz_reading=STD_READING,
        minutes_outside_49_9_50_1=float(outside),
        dominant_period_s=dom,
        unit=unit.get("unit"),
        unit_how=unit.get("how"),
        unit_why=unit.get("why"),
        time_zone=r.get("time_zone") or r.get("time_format"),
        date_format=r.get("date_format"),
        duplicates=r.get("duplicates"),
        backwards=r.get("backwards"),
        spikes=r.get("spikes"),
        resampled=r.get("resampled"),
    )
    if r.get("no_date"):
        out["no_date"] = r["time_format"]
    out["report"] = r
    return jsonable(out)


def summary_text(s: dict) -> str:
    """The inspect summary for a person."""
    L = [f"{s['source']}  [{s['format']}]"]
    if s.get("no_date"):
        L.append(f"  times: {s['no_date']}")
    L.append(f"  from {s['start'] or '0 s'} to {s['end'] or format(s['span_s'], 'g') + ' s'}: "
             f"span {s['span_s']:.0f} s ({s['span_s'] / 86400:.2f} days, to the end of the "
             f"last sample), {s['samples']} samples in {s['segments']} segment"
             f"{'s' if s['segments'] != 1 else ''}; duration {s['duration_s']:g} s (first to "
             "last sample, gaps excluded: the duration_s of a simulation)")
    eff = s["effective_resolution_s"]
    L.append(f"  sampling {s['sampling_s']:g} s; " + (
        f"values change every ~{eff:g} s (effective resolution)" if eff is not None else
        "the values never change (a constant record)"))
    if s.get("resampled"):
        r = s["resampled"]
        L.append(f"  resampled {r['from_s']:g} s -> {r['to_s']:g} s ({r['method']})")
    why = ": " + s["unit_why"] if s.get("unit_why") else ""
    L.append(f"  unit: {s['unit']} ({s['unit_how']}{why})")
    L.append(f"  time zone: {s['time_zone']}")
    if s.get("date_format"):
        d = s["date_format"]
        L.append(f"  dates read as {d['format']} ({d['how']})")
    for rh in s["report"].get("repeated_hours", []):
        L.append(f"  repeated hour (end of summer time) from {rh['start']} local: {rh['rule']}")
    dom = s["dominant_period_s"]
    L.append(f"  50 - mean {s['mean_offset_hz']:+.3e} Hz, std of the raw samples "
             f"{s['std_hz_raw_samples']:.4f} Hz, {s['minutes_outside_49_9_50_1']:.1f} min outside "
             "49.9-50.1 Hz, dominant period "
             + (f"{dom:.1f} s" if dom else "none (constant record)" if not s["std_hz"] else "-"))
    L.append(f"  (std of the raw samples: {s['std_hz_reading']})")
    d = s.get("duplicates") or {}
    spikes = s.get("spikes") or {}
    L.append(f"  duplicates: {d.get('identical_dropped', 0)} identical dropped, "
             f"{d.get('differing', 0)} differing (rule: {d.get('rule', 'refuse')}); "
             f"time jumps back: {(s.get('backwards') or {}).get('count', 0)}; spikes outside "
             f"{spikes.get('band_hz')} Hz: {spikes.get('count', 0)}")
    g = s["gaps"]
    L.append(f"  gaps: {len(g)}" + ("" if not g else ": " + "; ".join(
        f"{x['start']} {x['length_s']:g} s ({x['action']})" for x in g[:10])
        + (" ..." if len(g) > 10 else "")))
    for w in s["report"].get("warnings", []):
        L.append(f"  warning: {w}")
    return "\n".join(L)
