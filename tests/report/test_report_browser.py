"""The HTML report in a real browser (headless Chromium driven by Playwright): the charts
render with the expected marks, a hover and a click show a point's settings, and the page asks
the network for nothing.

Needs Debian's ``chromium`` (/usr/bin/chromium; .ci/run installs it when absent) and the
``playwright`` package (its own browser downloads are not used). Outside CI the test is skipped,
with the reason, where either is missing; in CI (GOVJAX_REQUIRE_SHARED=1 or CI=true) it fails.
A screenshot is saved under $GOVJAX_ARTIFACTS when set, else in the test's temporary folder.
"""

import json
import os
import re
import time
from pathlib import Path

import pytest

from govjax.data import synthetic_nordic
from govjax.report.page import build_report
from govjax.sim.study import Study

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"]
IN_CI = os.environ.get("GOVJAX_REQUIRE_SHARED") == "1" or os.environ.get("CI") == "true"


def _browser_or_skip():
    """Playwright's sync API, or a skip (outside CI) / failure (in CI) naming what is missing."""
    why = None
    if not os.path.exists(CHROMIUM):
        why = f"{CHROMIUM} is absent (apt-get install chromium)"
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        why = "the playwright package is absent (pip install -r requirements.lock)"
    if why:
        if IN_CI:
            pytest.fail(f"browser test cannot run in CI: {why}")
        pytest.skip(f"browser test skipped: {why}")
    return sync_playwright


def _verdict(passed: bool, failing=()) -> dict:
    """A linear FCR-N verdict as the report stores it (written by hand for the test)."""
    reqs = [dict(id=i, name="n", basis="linear", value=1.0, limit=1.0, relation="<=",
                 passed=i not in failing, margin=-0.1 if i in failing else 0.1, unit="")
            for i in ("Req. 8", "Req. 9")]
    return dict(product="fcr-n", basis="linear", passed=passed, requirements=reqs)


FRONT = [dict(distance_pu=0.30, freq_std_hz=0.052, movements=40, label="1",
              settings=dict(kp=1.5, ki=0.2, bp=0.04, tf=0.0, dead_zone=0.0,
                            floating_dead_zone=0.0), fcr=_verdict(True)),
         dict(distance_pu=0.45, freq_std_hz=0.047, movements=55, label="2",
              settings=dict(kp=3.25, ki=0.5, bp=0.04, tf=1.5, dead_zone=0.0,
                            floating_dead_zone=0.0), fcr=_verdict(False, ["Req. 9"])),
         dict(distance_pu=0.70, freq_std_hz=0.044, movements=80, label="3",
              settings=dict(kp=6.0, ki=1.1, bp=0.04, tf=0.0, dead_zone=0.0,
                            floating_dead_zone=0.0), fcr=_verdict(True))]


def _centre(locator):
    """The viewport coordinates of an element's centre, scrolled into view."""
    locator.scroll_into_view_if_needed()
    box = locator.bounding_box()
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def test_report_renders_offline_in_chromium(tmp_path):
    sync_playwright = _browser_or_skip()
    front = tmp_path / "front.json"
    front.write_text(json.dumps(dict(points=FRONT)))
    rec = synthetic_nordic(days=0.005, seed=3)          # 7 minutes at 1 s
    t0 = time.perf_counter()
    res = build_report(Study(rec), tmp_path / "r", quick=True, tables=(), recommend=False,
                       pareto=str(front), command="govjax report --test")
    print(f"report built in {time.perf_counter() - t0:.1f} s")
    html = Path(res["files"][0])
    url = html.resolve().as_uri()
    asked = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport=dict(width=1280, height=900))
        page.on("request", lambda r: asked.append(r.url))
        page.route("**/*", lambda route: route.continue_() if route.request.url == url
                   else route.abort())
        page.goto(url)
        page.wait_for_selector("#pareto[data-rendered='1']", timeout=15000)
        # the chart: one SVG, the front's trace with its three markers
        assert page.locator("#pareto svg.main-svg").count() >= 1
        traces = page.locator("#pareto .scatterlayer .trace")
        assert traces.count() == 1
        points = traces.first.locator("path.point")
        assert points.count() == 3
        # the static pictures (for e-mail) give way to the charts
        assert not page.locator("#pareto-static").is_visible()
        assert not page.locator("#wear-static").is_visible()
        # the GV opening's rainflow histogram (the default settings only): one bar per bin
        # from the first to the last non-empty one, a flat bar where the bin is empty
        page.wait_for_selector("#wear_gvo[data-rendered='1']", timeout=5000)
        counts = res["wear"]["default"]["gvo"]["range_histogram"]["counts"]
        used = [k for k, c in enumerate(counts) if c]
        bars = page.eval_on_selector_all("#wear_gvo .barlayer .trace g.point path",
                                         "els => els.map(e => e.getAttribute('d'))")
        assert len(bars) == used[-1] - used[0] + 1
        flat = [d for d in bars if len(set(re.findall(r"[VH]([\d.]+)", d)[0::2])) == 1]
        assert len(bars) - len(flat) == len(used)
        # hover over point 2: its settings
        x, y = _centre(points.nth(1))
        page.mouse.move(x, y)
        page.wait_for_selector("#pareto .hoverlayer .hovertext", timeout=5000)
        hover = page.locator("#pareto .hoverlayer .hovertext").first.text_content()
        assert "Kp 3.25" in hover and "Tf 1.5 s" in hover and "47.000 mHz" in hover
        # click it: settings, figures and FCR verdict in the panel below the chart
        page.mouse.click(x, y)
        page.wait_for_function("document.getElementById('pareto-details')"
                               ".textContent.includes('front point 2')", timeout=5000)
        panel = page.locator("#pareto-details").text_content()
        assert "Kp 3.25, Ki 0.5 1/s, Tf 1.5 s" in panel
        assert "0.450 strokes" in panel and "55 movements" in panel
        assert "FCR-N (linear checks): fails Req. 9" in panel
        shots = Path(os.environ.get("GOVJAX_ARTIFACTS") or tmp_path)
        shots.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(shots / "report_browser.png"), full_page=True)
        browser.close()
    assert asked == [url], f"the page asked for more than itself: {asked}"
    assert (shots / "report_browser.png").stat().st_size > 10000
