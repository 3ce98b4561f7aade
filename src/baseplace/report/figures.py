"""The report's plotly figures: the cost map, the cycle's torques, speeds and power, and the
search's convergence (the 3-D cell is :mod:`.scene`)."""

from __future__ import annotations

from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from .. import reports
from ..kernels.reasons import Reason
from ..study.report_data import CostMap, Report

#: Colours of the two bases everywhere in the report.
DESIGNER, RECOMMENDED, SEARCHED, OPTIMUM = "#d62728", "#2ca02c", "#ff7f0e", "#1f77b4"
#: One colour per joint (plotly's qualitative palette).
JOINT_COLOURS = ("#636efa", "#ef553b", "#00cc96", "#ab63fa", "#ffa15a", "#19d3f3", "#ff6692", "#b6e880")
#: Shading of infeasible bases, by reason.
REASON_COLOURS = {
    Reason.UNREACHABLE: "#d9d9d9",
    Reason.NO_IK_SOLUTION: "#bdbdbd",
    Reason.POSITION_LIMIT: "#9ecae1",
    Reason.VELOCITY_LIMIT: "#fdd0a2",
    Reason.TORQUE_LIMIT: "#fc9272",
    Reason.NOT_FINITE: "#252525",
    Reason.FOOTPRINT: "#a1887f",
    Reason.COLLISION: "#e7298a",
}
#: Significant digits of the costs stored in a map slice's slider steps.
DIGITS = 5


def _missing(values: np.ndarray) -> np.ndarray:
    """inf (infeasible) as NaN, which plotly leaves as a gap."""
    return np.where(np.isfinite(values), values, np.nan)


def _rounded_list(values: np.ndarray) -> Any:
    """Nested lists rounded to :data:`DIGITS` significant digits, None for NaN: the data of a
    slider step, which plotly stores as plain JSON."""
    flat = values.ravel().astype(np.float64)
    finite = np.isfinite(flat)
    magnitude = np.floor(np.log10(np.abs(np.where(finite & (flat != 0), flat, 1.0))))
    scale = 10.0 ** (DIGITS - 1 - magnitude)
    out = (np.round(flat * scale) / scale).astype(object)
    out[~finite] = None
    return out.reshape(values.shape).tolist()


def cost_map_figure(report: Report) -> go.Figure:
    """The cost over the map's plane, infeasible bases shaded by reason, the bases marked; a
    slider over the slices when the space has more than one."""
    cm = report.cost_map
    assert cm is not None
    a, b = cm.axes
    xname, yname = cm.names[a], cm.names[b]
    label = f"{report.criterion.label} [{report.criterion.unit}]"
    where = f"{xname} = %{{x:.3f}} m<br>{yname} = %{{y:.3f}} m<br>"
    codes = sorted({int(r) for s in cm.slices for r in np.unique(s.reason) if r != Reason.FEASIBLE})

    def planes(k: int) -> list[np.ndarray]:
        s = cm.slices[k]
        # float32: the page carries half the bytes, and a cost shown to 5 digits loses nothing
        planes = [_missing(s.cost).T] + [np.where(s.reason.T == code, 1.0, np.nan) for code in codes]
        return [p.astype(np.float32) for p in planes]

    shown = planes(cm.optimum_slice)
    fig = go.Figure()
    fig.add_trace(
        go.Heatmap(
            x=cm.values_a,
            y=cm.values_b,
            z=shown[0],
            colorscale="Viridis",
            colorbar={"title": {"text": label}},
            hoverongaps=False,
            hovertemplate=where + f"{label} = %{{z:.5g}}<extra></extra>",
            name="cost",
        )
    )
    for code, z in zip(codes, shown[1:], strict=True):
        reason = Reason(code)
        colour = REASON_COLOURS[reason]
        fig.add_trace(
            go.Heatmap(
                x=cm.values_a,
                y=cm.values_b,
                z=z,
                colorscale=[[0.0, colour], [1.0, colour]],
                showscale=False,
                hoverongaps=False,
                hovertemplate=where + f"infeasible: {reason.text}<extra></extra>",
                name=reason.label,
            )
        )
        fig.add_trace(  # heatmaps have no legend entry: a marker stands in for the shading
            go.Scatter(
                x=[None],
                y=[None],
                mode="markers",
                marker={"symbol": "square", "size": 12, "color": colour},
                name=f"infeasible: {reason.label}",
            )
        )
    for name, base, colour, symbol in _markers(report):
        cost = report.row(name).cost
        fig.add_trace(
            go.Scatter(
                x=[base[a]],
                y=[base[b]],
                mode="markers",
                marker={
                    "symbol": symbol,
                    "size": 13,
                    "color": colour,
                    "line": {"width": 1.5, "color": "white"},
                },
                name=name,
                hovertemplate=f"{name}<br>{reports.format_base(base)}<br>{label} = {cost:.5g}<extra></extra>",
            )
        )
    at = "at every base" if cm.stride == 1 else f"at one base in {cm.stride} along each axis"
    layout: dict[str, Any] = {
        "title": {"text": f"{label} {at}" + _slice_title(cm, cm.optimum_slice), "y": 0.98},
        "xaxis": {"title": {"text": f"{xname} [m]"}, "constrain": "domain"},
        "yaxis": {"title": {"text": f"{yname} [m]"}, "scaleanchor": "x", "constrain": "domain"},
        "legend": {"orientation": "h", "x": 0.0, "y": 1.0, "yanchor": "bottom"},
        "height": 660,
        "margin": {"t": 110, "b": 40},
    }
    if len(cm.slices) > 1:
        traces = [0] + [1 + 2 * i for i in range(len(codes))]
        layout["sliders"] = [
            {
                "active": cm.optimum_slice,
                "currentvalue": {"prefix": "slice: "},
                "pad": {"t": 60},
                "steps": [
                    {
                        "method": "update",
                        "label": s.label,
                        "args": [
                            {"z": [_rounded_list(p) for p in planes(k)]},
                            {"title.text": f"{label} {at}" + _slice_title(cm, k)},
                            traces,
                        ],
                    }
                    for k, s in enumerate(cm.slices)
                ],
            }
        ]
    fig.update_layout(**layout)
    return fig


def _slice_title(cm: CostMap, k: int) -> str:
    label = cm.slices[k].label
    if not label:
        return ""
    return f" ({label}" + (", the optimum's" if k == cm.optimum_slice else "") + ")"


def _markers(report: Report) -> list[tuple[str, np.ndarray, str, str]]:
    """The bases drawn on the map: name, base, colour, marker symbol."""
    out = [(report.rows[0].strategy, report.human.bases[0], DESIGNER, "x")]
    if report.search.evaluation is not None and report.search.evaluation.feasible[0]:
        out.append((report.search.label, report.search.result.best_base, SEARCHED, "diamond"))
    if report.optimum is not None:
        out.append(("Exhaustive search", report.optimum.bases[0], OPTIMUM, "star"))
    return out


def cycle_figure(report: Report) -> go.Figure:
    """Torque, rate and power of every joint over the cycle, one column per base, with the
    ratings as dashed lines."""
    robot = report.problem.robot
    cycles = report.cycles
    rows = (
        ("torque_nm", "torque [N m]", robot.torque_limits),
        ("qd", "rate [rad/s]", robot.velocity_limits),
        ("power_w", "power [W]", None),
    )
    fig = make_subplots(
        rows=3,
        cols=len(cycles),
        shared_xaxes=True,
        shared_yaxes=True,
        vertical_spacing=0.06,
        horizontal_spacing=0.04,
        subplot_titles=[f"{c.label}: {reports.format_base(c.base)}, {c.configuration}" for c in cycles],
    )
    for col, c in enumerate(cycles, start=1):
        span = [float(c.time_s[0]), float(c.time_s[-1])]
        for row, (attr, unit, rating) in enumerate(rows, start=1):
            values = getattr(c, attr)
            for j, name in enumerate(robot.joint_names):
                colour = JOINT_COLOURS[j % len(JOINT_COLOURS)]
                first = col == 1 and row == 1
                fig.add_trace(
                    go.Scatter(
                        x=c.time_s,
                        y=values[:, j],
                        mode="lines",
                        line={"color": colour, "width": 1.6},
                        name=name,
                        legendgroup=name,
                        showlegend=first,
                        hovertemplate=f"{name}<br>t = %{{x:.3f}} s<br>{unit} %{{y:.4g}}<extra></extra>",
                    ),
                    row=row,
                    col=col,
                )
                if rating is not None and np.isfinite(rating[j]):
                    r = float(rating[j])
                    fig.add_trace(
                        go.Scatter(
                            x=span + [None] + span,
                            y=[r, r, None, -r, -r],
                            mode="lines",
                            line={"color": colour, "width": 1, "dash": "dash"},
                            name=f"{name} rating",
                            legendgroup=name,
                            showlegend=False,
                            hovertemplate=f"{name} rated {unit.split()[0]}: ±{r:.4g}<extra></extra>",
                        ),
                        row=row,
                        col=col,
                    )
        for row, (_, unit, _) in enumerate(rows, start=1):
            if col == 1:
                fig.update_yaxes(title_text=unit, row=row, col=col)
        fig.update_xaxes(title_text="time [s]", row=3, col=col)
    fig.update_layout(
        title={"text": "Joint torque, rate and power over the cycle (dashed: the joints' ratings)"},
        height=820,
        legend={"title": {"text": "joint (click to hide)"}},
        margin={"t": 90},
    )
    return fig


def convergence_figure(report: Report) -> go.Figure | None:
    """The search's best-so-far cost per iteration, with the exhaustive optimum's as a line;
    None when the search recorded no history."""
    history = report.search.result.history
    if not len(history):
        return None
    label = f"{report.criterion.label} [{report.criterion.unit}]"
    steps = np.arange(1, len(history) + 1)
    fig = go.Figure(
        go.Scatter(
            x=steps,
            y=_missing(history),
            mode="lines+markers",
            marker={"size": 4},
            line={"color": SEARCHED},
            name=f"{report.search.label}, best so far",
            hovertemplate="iteration %{x}<br>" + label + " = %{y:.5g}<extra></extra>",
        )
    )
    if report.optimum is not None:
        best = report.row("Exhaustive search").cost
        fig.add_trace(
            go.Scatter(
                x=[1, len(history)],
                y=[best, best],
                mode="lines",
                line={"color": OPTIMUM, "dash": "dash"},
                name="exhaustive optimum",
                hovertemplate=f"exhaustive optimum: {best:.5g}<extra></extra>",
            )
        )
    fig.update_layout(
        title={"text": f"{report.search.label}: best-so-far {label} per iteration"},
        xaxis={"title": {"text": "iteration"}},
        yaxis={"title": {"text": label}},
        height=420,
    )
    return fig
