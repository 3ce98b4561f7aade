"""One self-contained HTML page of a :class:`~baseplace.study.report_data.Report`: the summary, the
cost map, the cell in 3-D, the cycle's plots and the strategies' table, with plotly's JavaScript
embedded so that it opens with no network (:func:`plotly_javascript`)."""

from __future__ import annotations

import html
import math
from pathlib import Path
from typing import Any

import numpy as np
import plotly.io as pio
import plotly.offline

from .. import __version__, reports
from ..study.files import atomic_write_text
from ..study.report_data import LIMIT_SHARE, Report
from .document import report_document
from .figures import convergence_figure, cost_map_figure, cycle_figure
from .scene import scene_figure

#: The ids of the page's plots, in the order they appear.
PLOT_IDS = ("cost-map", "cell-3d", "cycle", "convergence")

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.6em 0; }
td, th { padding: 0.25em 0.7em; border-bottom: 1px solid #eee; text-align: right; }
td:first-child, th:first-child { text-align: left; }
.headline { font-size: 1.15em; background: #eef7ee; padding: 0.7em 1em; border-left: 4px solid #2ca02c; }
.warnings li { color: #8a4b00; }
.high { color: #b00; font-weight: bold; }
.note { color: #666; font-size: 0.9em; }
"""

#: plotly draws a 3-D view at twice the screen's resolution by default; at the screen's own (at
#: most 2) a page with software WebGL opens 0.2-0.3 s sooner (Example 3: 2.80 s against 3.04 s,
#: medians of 7), and a high-density screen still gets its sharp picture.
_GL_PIXEL_RATIO = (
    "Plotly.setPlotConfig({plotGlPixelRatio: Math.min(2, Math.max(1, window.devicePixelRatio || 1))});"
)


#: The part of plotly.js that the page draws with, which ``make`` builds from ``plotly-bundle/``
#: (the Makefile writes its first line, which names the plotly.js it was built from): the browser
#: runs all of a bundle before it draws anything, and the full one holds every trace type.
PARTIAL_BUNDLE = Path(__file__).with_name("plotly-partial.min.js")


def plotly_javascript() -> str:
    """The plotly.js that a page embeds.

    The partial bundle when it was built from the plotly.js version that the installed plotly
    ships (the version its figures are written for), otherwise plotly's full bundle.
    """
    try:
        with PARTIAL_BUNDLE.open(encoding="utf-8") as bundle:
            banner = bundle.readline()
            if banner.startswith(f"/* plotly.js {plotly.offline.get_plotlyjs_version()}: "):
                return banner + bundle.read()
    except OSError:  # not built: an installation without Node.js
        pass
    return str(plotly.offline.get_plotlyjs())


def write_report(report: Report, out: Path) -> list[str]:
    """Write ``out/report.json`` and ``out/report.html`` (each atomically); the files written."""
    out.mkdir(parents=True, exist_ok=True)
    document = report_document(report)
    written = [str(atomic_write_text(out / "report.json", reports.dumps(document) + "\n"))]
    written.append(str(atomic_write_text(out / "report.html", render(report))))
    return written


def render(report: Report) -> str:
    """The page's HTML."""
    problem = report.problem
    name = html.escape(Path(problem.source).stem if problem.source else "task")
    sections = [f"<h1>Where to put the base: {name}</h1>", _task_line(report), _summary(report)]
    if report.cost_map is not None:
        sections += ["<h2>Cost over the search space</h2>", _plot(cost_map_figure(report), "cost-map")]
        sections.append(
            '<p class="note">Hover a base for its cost or why it is infeasible.'
            + (
                f" {len(report.cost_map.slices)} of the space's {report.cost_map.slices_in_space} slices are "
                "kept (evenly spread, the optimum's among them)."
                if len(report.cost_map.slices) < report.cost_map.slices_in_space
                else ""
            )
            + (
                f" One base in {report.cost_map.stride} along each axis is drawn (the optimum's "
                "among them): the whole plane would not fit a page."
                if report.cost_map.stride > 1
                else ""
            )
            + "</p>"
        )
    else:
        sections.append(
            f'<h2>Cost over the search space</h2><p class="note">{html.escape(report.map_note)}.</p>'
        )
    sections += [
        "<h2>The cell</h2>",
        f'<p class="note">{_drawn_as(report)} Play, or drag the time slider; drag the view to turn '
        "the cell.</p>",
        _plot(scene_figure(report), "cell-3d"),
        "<h2>The cycle at both bases</h2>",
        _plot(cycle_figure(report), "cycle"),
        "<h2>Strategies</h2>",
        _table(report),
    ]
    convergence = convergence_figure(report)
    if convergence is not None:
        sections.append(_plot(convergence, "convergence"))
    version = html.escape(__version__)
    sections.append(f'<p class="note">Written by baseplace {version}; the data is in report.json.</p>')
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>baseplace report: {name}</title>\n<style>{_STYLE}</style>\n"
        f'<script type="text/javascript">{plotly_javascript()}</script>\n'
        f"<script>{_GL_PIXEL_RATIO}</script>\n"
        "</head>\n<body>\n" + "\n".join(sections) + "\n</body>\n</html>\n"
    )


def _drawn_as(report: Report) -> str:
    drawing = report.problem.robot.drawing
    if drawing is None:
        return "The arm is drawn as the capsules its collision check uses."
    return (
        f"The arm is drawn from {html.escape(drawing.source)}; the collision check uses capsules around them."
    )


def _plot(fig: Any, div_id: str) -> str:
    return str(
        pio.to_html(
            fig,
            full_html=False,
            include_plotlyjs=False,
            div_id=div_id,
            auto_play=False,  # the 3-D view waits for its play button
            config={"displaylogo": False, "responsive": True},
        )
    )


def _task_line(report: Report) -> str:
    problem = report.problem
    moves = len(problem.task.moves)
    return (
        f'<p class="note">{html.escape(problem.robot.name)}, {moves} move{"s" if moves != 1 else ""}, '
        f"search {html.escape(problem.space.describe())} ({problem.space.size:,} bases); criterion "
        f"{html.escape(report.criterion.label)}.</p>"
    )


def _summary(report: Report) -> str:
    rec = report.recommended
    base = np.asarray(rec.bases[0], dtype=float)
    unit = report.criterion.unit
    where = f"x = {base[0]:.3f} m, y = {base[1]:.3f} m, z = {base[2]:.3f} m" + (
        f", yaw = {math.degrees(base[3]):.1f} deg" if base.size == 4 else ", yaw = 0 deg (not searched)"
    )
    configuration = rec.labels[int(rec.configuration[0])]
    saving = report.saving
    percent = saving.saving_percent
    if percent is not None:
        against = (
            f"saves {saving.saving:.4g} {unit} ({percent:.1f}%) against the designer's base "
            f"({saving.human_cost:.4g} {unit})"
        )
    elif math.isinf(saving.human_cost):
        against = "the designer's base is infeasible"
    else:
        against = f"the designer's base costs {saving.human_cost:.4g} {unit}"
    headline = (
        f'<div class="headline" id="recommendation"><b>Recommended base:</b> {where}, configuration '
        f"<b>{html.escape(configuration)}</b>. {html.escape(report.criterion.label)} "
        f"{saving.best_cost:.4g} {unit}: {html.escape(against)}. Found by "
        f"{html.escape(report.recommended_by)}.</div>"
    )
    names = report.problem.robot.joint_names
    header = "<tr><th>joint</th>" + "".join(f"<th>{html.escape(n)}</th>" for n in names) + "</tr>"
    rows = [
        _share_row("peak torque [N m]", rec.peak_torque_nm[0], report.torque_share),
        _share_row("peak rate [rad/s]", rec.peak_rate[0], report.speed_share),
    ]
    peaks = f'<table id="peaks">{header}{"".join(rows)}</table>'
    warnings = (
        '<ul class="warnings" id="warnings">'
        + "".join(f"<li>{html.escape(w)}</li>" for w in report.warnings)
        + "</ul>"
        if report.warnings
        else '<p class="note" id="warnings">No warnings: no peak within '
        f"{100 - 100 * LIMIT_SHARE:.0f}% of its rating, no distant base of nearly the same cost, and the "
        "answer is the exhaustive optimum.</p>"
    )
    return headline + "<h2>At the recommended base</h2>" + peaks + _clearance(report) + warnings


def _clearance(report: Report) -> str:
    """The cycle's closest approach to the cell at the recommended base ("" without a cell)."""
    rec = report.recommended
    if not rec.geometry_names or not math.isfinite(float(rec.clearance_m[0])):
        return ""
    bound = "at least " if rec.clearance_at_least[0] else ""
    where = rec.contact_text(0, "to")
    return (
        f'<p id="clearance">Closest approach along the cycle: {bound}{100 * float(rec.clearance_m[0]):.1f} cm'
        + (f": {html.escape(where)}" if where else "")
        + ".</p>"
    )


def _share_row(label: str, peak: np.ndarray, share: np.ndarray) -> str:
    cells = []
    for p, s in zip(peak, share, strict=True):
        if math.isnan(s):
            cells.append(f"<td>{p:.4g} (unrated)</td>")
        else:
            high = ' class="high"' if s >= LIMIT_SHARE else ""
            cells.append(f"<td{high}>{p:.4g} ({100 * s:.0f}%)</td>")
    return f"<tr><td>{html.escape(label)} (% of rating)</td>{''.join(cells)}</tr>"


def _table(report: Report) -> str:
    unit = report.criterion.unit
    head = (
        f"<tr><th>strategy</th><th>base</th><th>{html.escape(report.criterion.label)} [{unit}]</th>"
        "<th>evaluations</th><th>time [s]</th><th>note</th></tr>"
    )
    body = "".join(
        f"<tr><td>{html.escape(r.strategy)}</td><td>{html.escape(reports.format_base(r.base))}</td>"
        f"<td>{_cost(r.cost)}</td><td>{r.evaluations:,}</td><td>{r.wall_s:.2f}</td>"
        f"<td>{html.escape(r.note)}</td></tr>"
        for r in report.rows
    )
    return f'<table id="strategies">{head}{body}</table>'


def _cost(value: float) -> str:
    return f"{value:.5g}" if math.isfinite(value) else "infeasible"
