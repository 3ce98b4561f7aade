"""The report in a real browser: Debian's headless Chromium, driven by playwright, opens the page
of a shipped example (and of a URDF arm drawn from its meshes) and finds every plot drawn, no
console error, an arm that moves with the time slider and a screenshot that is not blank.
`make test` installs Chromium where it is missing.
"""

from __future__ import annotations

import io
import json
import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import plotly.offline
import pytest
from helpers import MEASURED, example_robot_data
from PIL import Image
from playwright.sync_api import Browser, Page, sync_playwright

from baseplace.cli import main
from baseplace.report import PLOT_IDS
from baseplace.report.page import plotly_javascript

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: As root, Chromium needs --no-sandbox; WebGL (the 3-D view) renders in software; and with the
#: background-networking flags it makes no connection to a closed network.
CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ALL_DRAWN = (
    "ids => ids.every(id => document.querySelector('#' + id + ' .main-svg'))"
    " && document.querySelector('#cell-3d canvas') !== null"
)


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.fail("no Chromium on this machine: `make test` installs Debian's chromium package")
    with sync_playwright() as p:
        launched = p.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
        yield launched
        launched.close()


#: A URDF nobody here wrote, drawn from its collision meshes (a small search: the page is the point).
UR5_TASK = """
robot: {{urdf: {urdf}, tip: tool0}}
moves:
  - {{start: [0.4, 0.3, 0.3], goal: [0.4, -0.3, 0.5], duration: 1.5}}
  - {{start: [0.4, -0.3, 0.5], goal: [0.4, 0.3, 0.3], duration: 1.5}}
human: [0, 0, 0]
search: {{x: "-0.2:0.05:0.2", y: "-0.2:0.05:0.2", z: 0}}
"""


def _report(tmp_path: Path, example: str) -> Path:
    task = EXAMPLES / example
    if example == "ur5 URDF":
        task = tmp_path / "ur5.yaml"
        task.write_text(UR5_TASK.format(urdf=example_robot_data("ur_description/urdf/ur5_robot.urdf")))
    out = tmp_path / "report"
    assert main(["report", str(task), "--out", str(out), "--quiet"]) == 0
    return out / "report.html"


def _open(browser: Browser, page_file: Path) -> tuple[Page, list[str], float]:
    """The page, its console errors, and the seconds until every plot was drawn."""
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    errors: list[str] = []
    page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
    page.on("pageerror", lambda error: errors.append(str(error)))
    start = time.perf_counter()
    page.goto(page_file.as_uri())
    page.wait_for_function(ALL_DRAWN, arg=list(PLOT_IDS), timeout=60_000)
    return page, errors, time.perf_counter() - start


#: The recommended arm's vertex x in the page's data (plotly keeps a typed array as its base64 spec).
ARM_X = (
    "() => JSON.stringify(document.getElementById('cell-3d').data"
    ".find(t => t.name === 'Recommended base: arm').x)"
)


#: The trace types of the page's plots.
TRACE_TYPES = "ids => ids.flatMap(id => document.getElementById(id).data.map(t => t.type || 'scatter'))"


def _arm_x(page: Page) -> str:
    found: str = page.evaluate(ARM_X)
    return found


def _picture(png: bytes) -> np.ndarray[Any, Any]:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


@pytest.mark.parametrize("example", ["example3_cell.yaml", "ur5 URDF"])
def test_the_report_is_drawn_and_its_arm_moves(browser: Browser, tmp_path: Path, example: str) -> None:
    page_file = _report(tmp_path, example)
    page, errors, _ = _open(browser, page_file)
    for plot in PLOT_IDS:
        box = page.locator(f"#{plot}").bounding_box()
        assert box is not None and box["width"] > 100 and box["height"] > 100, plot
        assert page.locator(f"#{plot} .main-svg").count() > 0, plot
    assert page.locator("#cost-map .heatmaplayer image, #cost-map .hm image").count() > 0
    assert page.locator("#cycle .scatterlayer .trace").count() >= 12
    canvas = page.locator("#cell-3d canvas").first.bounding_box()
    assert canvas is not None and canvas["width"] > 100
    assert "Recommended base" in page.inner_text("#recommendation")
    # the plotly.js embedded (a partial bundle where `make` built it) knows every trace type drawn
    drawn = page.evaluate(TRACE_TYPES, list(PLOT_IDS))
    assert {"heatmap", "scatter", "scatter3d", "mesh3d"} <= set(drawn)
    assert set(drawn) <= set(page.evaluate("() => Object.keys(Plotly.PlotSchema.get().traces)"))
    best = json.loads(page_file.with_name("report.json").read_text())["best"]
    if "clearance_m" in best:  # a cell: the page says how near the recommended cycle comes, and to what
        assert f"{100 * best['clearance_m']:.1f} cm: {best['nearest']}" in page.inner_text("#clearance")
    else:
        assert page.locator("#clearance").count() == 0

    scene = page.locator("#cell-3d")
    before_x, before_png = _arm_x(page), scene.screenshot()
    page.locator("#cell-3d .slider-rail-touch-rect").scroll_into_view_if_needed()  # clicks are in the view
    rail = page.locator("#cell-3d .slider-rail-touch-rect").bounding_box()
    assert rail is not None
    page.mouse.click(rail["x"] + 0.7 * rail["width"], rail["y"] + rail["height"] / 2)
    page.wait_for_function(f"x0 => ({ARM_X})() !== x0", arg=before_x, timeout=10_000)
    page.wait_for_timeout(500)  # the new pose drawn
    after_x, after_png = _arm_x(page), scene.screenshot()
    assert after_x != before_x and len(after_x) > 100
    changed = np.any(_picture(before_png) != _picture(after_png), axis=-1).mean()
    assert changed > 0.001, f"the drawn scene barely changed ({changed:.2%} of its pixels)"

    whole = _picture(page.screenshot(full_page=True))
    assert np.mean(np.all(whole > 245, axis=-1)) < 0.97, "the screenshot is (almost) blank"
    assert len(np.unique(whole.reshape(-1, 3)[::97], axis=0)) > 50
    assert errors == []


#: The 3-D view's drawing-buffer pixels per CSS pixel (plotly's default would be 2 on any screen).
GL_PIXELS_PER_CSS_PIXEL = (
    "() => { const c = document.querySelector('#cell-3d canvas'); return c.width / c.clientWidth; }"
)


def test_example3s_report_size_and_opening_time(browser: Browser, tmp_path: Path) -> None:
    page_file = _report(tmp_path, "example3.yaml")
    size_mb = page_file.stat().st_size / 1e6
    partial = plotly_javascript() != plotly.offline.get_plotlyjs()
    bundle = "the partial plotly.js bundle" if partial else "plotly's full bundle"
    times = []
    for _ in range(3):
        page, errors, seconds = _open(browser, page_file)
        times.append(seconds)
        assert errors == []
        assert page.evaluate(GL_PIXELS_PER_CSS_PIXEL) == 1.0
        page.close()
    # a high-density screen gets the 3-D view at its own resolution, no less
    dense = browser.new_page(viewport={"width": 1280, "height": 900}, device_scale_factor=2)
    dense.goto(page_file.as_uri())
    dense.wait_for_function(ALL_DRAWN, arg=list(PLOT_IDS), timeout=60_000)
    assert dense.evaluate(GL_PIXELS_PER_CSS_PIXEL) == 2.0
    dense.close()
    MEASURED.append(
        f"Example 3's report (40,401-base map): {size_mb:.1f} MB, opened with every plot drawn in "
        f"{np.median(times):.2f} s (median of 3; {min(times):.2f}-{max(times):.2f} s), with {bundle}"
    )
    assert size_mb < 10  # the bound on the page itself, which this test's data fixes
