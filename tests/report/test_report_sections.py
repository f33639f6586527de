"""The report's sections from hand-made results: the recommended setting beside the default
(absolute and change), its FCR table, the front's points, the HTML page's tables and legends."""

import re

from govjax.report import sections
from govjax.report.html_page import html_page
from govjax.report.interactive import point_details
from govjax.report.text import period_text

SETTINGS = dict(kp=2.5, ki=0.3, bp=0.04, tf=0.0, dead_zone=0.0, floating_dead_zone=0.0)
FCR = dict(product="fcr-n", basis="simulated", passed=False, requirements=[
    dict(id="Req. 8", name="stability: min |1 + F G|", basis="simulated", value=0.5,
         limit=0.408, relation=">=", passed=True, margin=0.092, unit=""),
    dict(id="Req. 1", name="activation at 49.9 Hz", basis="simulated", value=0.94,
         limit=[0.95, 1.2], relation="in", passed=False, margin=-0.01, unit="x")])
# default 2.0 strokes, 100 movements, 45.0 mHz; recommended 1.5, 120, 44.9:
# changes -25 %, +20 %, -0.222 % (by hand)
REC = dict(settings=SETTINGS, distance_pu=1.5, movements=120, freq_std_hz=0.0449,
           default=dict(distance_pu=2.0, movements=100, freq_std_hz=0.045),
           change_pct=dict(distance=-25.0, movements=20.0, freq_std=-0.2222), fcr=FCR)


def _cells(page: str) -> list:
    return [re.findall(r"<t[dh]>(.*?)</t[dh]>", r) for r in re.findall(r"<tr>(.*?)</tr>", page)]


def test_recommended_setting_beside_the_default():
    md = "\n".join(sections.recommended(REC, "the record", None))
    assert "**Kp 2.5, Ki 0.3 1/s**" in md
    assert "| GV movement distance (travel) [strokes] | 2.000 | 1.500 | -25.0 % |" in md
    assert "| GV movement amount [movements] | 100 | 120 | +20.0 % |" in md
    assert "| frequency standard deviation [mHz] | 45.000 | 44.900 | -0.2 % |" in md
    assert "not passed" in md and "Damage sums: not available" in md
    rows = _cells(html_page(md, {}, {}))
    # the FCR table: six columns on every row, the requirement's |...| kept inside its cell
    fcr = [r for r in rows if r and r[0].startswith("Req.")]
    assert [len(r) for r in fcr] == [6, 6]
    assert fcr[0][0] == "Req. 8 stability: min |1 + F G|"
    assert fcr[1][3:] == ["0.95 to 1.2", "-0.01", "FAIL"]


def test_damage_rows_when_wear_is_counted():
    wear = {k: dict(gvo=dict(damage_sum={"1": d1, "3": d3}))
            for k, d1, d3 in (("default", 2.0, 0.004), ("recommended", 1.5, 0.001))}
    md = "\n".join(sections.recommended(REC, "the record", wear))
    assert "| GV damage sum, m = 1 (sum n r^m, r in pu of stroke) | 2 | 1.5 | -25.0 % |" in md
    assert "| GV damage sum, m = 3 (sum n r^m, r in pu of stroke) | 0.004 | 0.001 | -75.0 % |" \
        in md


def test_front_points_sorted_with_a_legend():
    pts = [dict(distance_pu=d, freq_std_hz=s, settings=SETTINGS, label=lab)
           for d, s, lab in ((0.9, 0.047, "b"), (0.4, 0.05, "a"))]
    md = "\n".join(sections.front_points(dict(points=pts)))
    rows = [ln for ln in md.splitlines() if ln.startswith("| a") or ln.startswith("| b")]
    assert rows[0].startswith("| a | Kp 2.5, Ki 0.3 1/s | 0.400 |") and "| 50.000 |" in rows[0]
    assert "**FCR-N**" in md and "**std**" in md


def test_point_details_and_period_text():
    d = point_details(dict(distance_pu=0.5, freq_std_hz=0.0461, movements=33,
                           settings=SETTINGS, fcr=FCR), "front point 4")
    assert "front point 4" in d and "0.500 strokes" in d and "46.100 mHz" in d
    assert "FCR-N (simulated checks): fails Req. 1" in d
    assert period_text(None, 600) == "0-600 s, no clock time (600 s)"
    assert period_text("2015-01-01 00:00:00+00:00", 7 * 86400) == \
        "2015-01-01 00:00 to 2015-01-08 00:00 UTC (7.00 days)"
