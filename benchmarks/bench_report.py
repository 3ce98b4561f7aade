"""The browser report's size and opening time (issue target: Example 3's page under 10 MB, open in
under 3 s), with where the time goes.

    .venv/bin/python benchmarks/bench_report.py [--example example3.yaml] [--runs 5]

Writes the report with ``baseplace report`` into a temporary folder, then opens it ``--runs`` times
in Debian's headless Chromium (a new page each time, one browser) and prints the median time from
navigation until every plot is drawn. A copy of the page with a ``performance.mark`` before each
plot gives the breakdown: loading plotly.js itself, then each figure in page order. Where the page
embeds the partial plotly.js bundle that ``make`` builds, a copy with plotly's full bundle instead
is opened alternately with it, for the saving.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import plotly.offline
from playwright.sync_api import Browser, sync_playwright

from baseplace.cli import main
from baseplace.report import PLOT_IDS
from baseplace.report.page import plotly_javascript

ROOT = Path(__file__).resolve().parents[1]
FLAGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--disable-background-networking", "--no-first-run"]
ALL_DRAWN = "ids => ids.every(id => document.querySelector('#' + id + ' .main-svg'))"


def marked_copy(page: Path) -> Path:
    """The page with a performance mark before plotly.js, before each plot and at the end."""
    text = page.read_text(encoding="utf-8")
    text = text.replace("<script type=", '<script>performance.mark("start")</script><script type=', 1)
    for plot in PLOT_IDS:
        at = text.find(f'<div id="{plot}"')
        if at < 0:
            continue
        wrapper = text.rfind("<div style=", 0, at)
        text = text[:wrapper] + f'<script>performance.mark("{plot}")</script>' + text[wrapper:]
    text = text.replace("</body>", '<script>performance.mark("end")</script></body>')
    copy = page.with_name("marked.html")
    copy.write_text(text, encoding="utf-8")
    return copy


def full_bundle_copy(page: Path) -> Path | None:
    """The page with plotly's full bundle in place of the partial one; None if it embeds the full."""
    embedded, full = plotly_javascript(), plotly.offline.get_plotlyjs()
    if embedded == full:
        return None
    copy = page.with_name("full-bundle.html")
    copy.write_text(page.read_text(encoding="utf-8").replace(embedded, full, 1), encoding="utf-8")
    return copy


def open_s(browser: Browser, page: Path) -> float:
    """Seconds from navigation until every plot is drawn, in a new page."""
    view = browser.new_page(viewport={"width": 1280, "height": 900})
    start = time.perf_counter()
    view.goto(page.as_uri())
    view.wait_for_function(ALL_DRAWN, arg=list(PLOT_IDS), timeout=120_000)
    seconds = time.perf_counter() - start
    view.close()
    return seconds


def main_bench() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--example", default="example3.yaml")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    chromium = shutil.which("chromium")
    if chromium is None:
        print("no chromium: `make test` installs Debian's package", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        t0 = time.perf_counter()
        status = main(["report", str(ROOT / "examples" / args.example), "--out", str(out), "--quiet"])
        build_s = time.perf_counter() - t0
        if status:
            return status
        page = out / "report.html"
        print(f"{args.example}: baseplace report {build_s:.1f} s (the search, the map and the page)")
        data_mb = (out / "report.json").stat().st_size / 1e6
        print(f"report.html {page.stat().st_size / 1e6:.2f} MB, report.json {data_mb:.2f} MB")
        marked, full = marked_copy(page), full_bundle_copy(page)
        opened, opened_full, parts = [], [], []
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=FLAGS)
            for _ in range(args.runs):
                opened.append(open_s(browser, page))
                if full is not None:
                    opened_full.append(open_s(browser, full))
                view = browser.new_page(viewport={"width": 1280, "height": 900})
                view.goto(marked.as_uri(), wait_until="load")
                marks = view.evaluate(
                    "Object.fromEntries(performance.getEntriesByType('mark').map(m => [m.name, m.startTime]))"
                )
                parts.append(marks)
                view.close()
            browser.close()
    print(
        f"opened with every plot drawn: median {statistics.median(opened):.2f} s "
        f"({min(opened):.2f}-{max(opened):.2f} s over {args.runs} runs)"
    )
    if opened_full:
        ratio = statistics.median(f / o for f, o in zip(opened_full, opened, strict=True))
        print(
            f"  the same page with plotly's full bundle, opened alternately: median "
            f"{statistics.median(opened_full):.2f} s ({min(opened_full):.2f}-{max(opened_full):.2f} s), "
            f"{ratio:.2f}x as long"
        )
    else:
        print("  (the page embeds plotly's full bundle: `make` builds the partial one)")
    names = ["start", *[p for p in PLOT_IDS if p in parts[0]], "end"]
    steps = [("plotly.js", names[0], names[1])]
    steps += [(a, a, b) for a, b in zip(names[1:-1], names[2:], strict=True)]
    for label, a, b in steps:
        ms = statistics.median(m[b] - m[a] for m in parts)
        print(f"  {label:12s} {ms / 1e3:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main_bench())
