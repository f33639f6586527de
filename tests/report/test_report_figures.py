"""Figures a person would show, read back from their artists: the spectrum's peak and the
publisher's sampling periods, Table 3/4 panels zoomed to the effects, traces on clock time,
Pareto labels clear of each other."""

import datetime as dt

import matplotlib
import numpy as np
import pytest

from govjax.report import figures

matplotlib.use("Agg")


@pytest.fixture
def kept(monkeypatch):
    """Figures stay open (pyplot.close does nothing); returns a function listing them."""
    import matplotlib.pyplot as plt

    close = plt.close
    monkeypatch.setattr(plt, "close", lambda *a, **k: None)
    yield lambda: [plt.figure(n) for n in plt.get_fignums()]
    close("all")


def _amplitude(x, dt_s):
    """Single-sided amplitude spectrum by hand: 2 |X_k| / N (k > 0)."""
    n = len(x)
    return np.fft.rfftfreq(n, dt_s), 2 * np.abs(np.fft.rfft(x)) / n


def test_spectrum_flags_a_60_s_peak_and_marks_the_dominant_one(tmp_path, kept):
    t = np.arange(0, 4 * 3600.0)
    x = 0.003 * np.sin(2 * np.pi * t / 100) + 0.002 * np.sin(2 * np.pi * t / 60)
    f, a = _amplitude(x, 1.0)
    figures.spectrum(f, a, 100.0, tmp_path / "s.png", title="test", period="0-4 h")
    (fig,) = kept()
    whole, zoom = fig.axes[:2]
    legend = [t.get_text() for t in whole.get_legend().get_texts()]
    assert "60 s: possible sampling artefacts of the publisher" in legend
    note = zoom.texts[0].get_text()
    assert note.startswith("dominant 100.0 s") and "artefact" not in note
    # the peak (3 mHz) lies inside the zoomed axis
    assert zoom.get_ylim()[1] > 3.0
    assert "data: 0-4 h" in fig._suptitle.get_text()
    assert figures.artefact_period(180.5) == 180.0 and figures.artefact_period(185.0) is None


def _row(i, sim, pap):
    keys = ("distance_pu", "movements", "freq_mean_offset_hz", "freq_std_hz")
    pk = ("distance_pct", "movements_pct", "mean_offset_pct", "std_pct")
    return dict(settings=dict(kp=1.0 + i, ki=0.4), label=f"row {i}",
                sim_pct={k: sim for k in keys}, paper={k: pap for k in pk})


def test_table_panels_are_zoomed_and_the_legend_is_above(tmp_path, kept):
    rows = [_row(0, 100.0, 100.0), _row(1, 97.0, 98.0), _row(2, 95.0, 96.5)]
    res = dict(table=3, rows=rows, numerics=dict(dt_s=0.01, input_interp="linear",
                                                 output_step_s=0.2, threshold_pu=1e-4))
    figures.table_chart(res, tmp_path / "t.png", period="one day")
    (fig,) = kept()
    ax = fig.axes[3]                       # frequency std
    lo, hi = ax.get_ylim()
    assert 90 < lo < 95 and 100 < hi < 105          # 95..100 % with a margin, not from 0
    tops = [b.get_y() + b.get_height() for b in ax.patches]
    assert tops == pytest.approx([100.0, 97.0, 95.0, 100.0, 98.0, 96.5])
    # the legend belongs to the figure, above the panels (none inside an axes)
    assert all(a.get_legend() is None for a in fig.axes) and len(fig.legends) == 1
    fig.canvas.draw()
    box = fig.legends[0].get_window_extent()
    assert all(box.y0 >= a.get_window_extent().y1 - 1 for a in fig.axes[:2])


def test_trace_on_clock_time(tmp_path, kept):
    n = 601
    tr = dict(t_s=np.arange(n) + 1800.0, f_meas_hz=np.full(n, 50.01), f_cl_hz=np.full(n, 50.0),
              y_ref=np.zeros(n), y_open=np.zeros(n), dpl=np.zeros(n))
    start = dt.datetime(2015, 1, 1, tzinfo=dt.timezone.utc)
    figures.trace(tr, tmp_path / "tr.png", title="t", start=start)
    (fig,) = kept()
    x0 = fig.axes[0].lines[0].get_xdata()[0]
    assert matplotlib.dates.date2num(x0) == pytest.approx(
        matplotlib.dates.date2num(dt.datetime(2015, 1, 1, 0, 30)))
    assert fig.axes[2].get_xlabel() == "clock time [UTC]"
    # deviations in mHz: 50.01 Hz is +10 mHz
    assert fig.axes[0].lines[0].get_ydata()[0] == pytest.approx(10.0)


def test_pareto_labels_do_not_overlap(tmp_path, kept):
    pts = [dict(distance_pu=d, freq_std_hz=s) for d, s in
           ((1.0, 0.050), (1.1, 0.0495), (1.2, 0.049), (1.6, 0.046), (2.5, 0.043))]
    paper = [dict(distance_pu=d, freq_std_hz=s, short=n, table=t) for d, s, n, t in
             ((1.15, 0.0497, "T3-2", 3), (1.05, 0.0502, "fdz 2x0.01 %", 4),
              (1.25, 0.0488, "default", 3))]
    figures.pareto_front(dict(points=pts, paper=paper), str(tmp_path / "p.png"), unit="mHz")
    (fig,) = kept()
    ax = fig.axes[0]
    fig.canvas.draw()
    boxes = [t.get_window_extent() for t in ax.texts]
    assert len(boxes) == 8
    overlaps = [(ax.texts[i].get_text(), ax.texts[j].get_text())
                for i in range(len(boxes)) for j in range(i) if boxes[i].overlaps(boxes[j])]
    assert not overlaps
    assert ax.get_ylabel().startswith("frequency standard deviation [mHz]")
