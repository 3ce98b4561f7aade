"""The report's 3-D view of the cell: the arm at the designer's and the recommended base, moving
through the cycle under a time slider, with the task's points, the obstacles and the floor."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import plotly.graph_objects as go

from ..model.cell import Solid
from ..study.cycle import Cycle
from ..study.figure_data import task_points
from ..study.report_data import Report
from .figures import DESIGNER, RECOMMENDED
from .shapes import capsule_prisms

#: Colours of the cell.
OBSTACLE, KEEP_OUT, FLOOR = "#8c6d46", "#d62728", "#9e9e9e"
#: Milliseconds per frame when playing (a frame is one sample of the cycle).
FRAME_MS = 40
#: The most vertex coordinates the frames hold in all (a robot drawn from meshes gets every
#: second sample or fewer, so that the page stays a few MB).
MAX_FRAME_VALUES = 400_000
#: Ticks per axis of the 3-D view: plotly turns each label into triangles on the CPU (a one-line
#: scene opened in 1.20 s with its default ticks, 1.07 s with 5 per axis, 0.90 s with no axes).
AXIS_TICKS = 5


def scene_figure(report: Report) -> go.Figure:
    """The cell and both arms; frames ``"0"..`` move the arms along the cycle (see
    :class:`~baseplace.study.cycle.Cycle`), played by a button or set by the slider."""
    task = report.problem.task
    fig = go.Figure()
    points = task_points(task)
    reach = [points, *(c.links_xyz.reshape(-1, 3) for c in report.cycles)]
    for solid, colour, opacity in _solids(report):
        vertices, triangles = solid.surface()
        reach.append(vertices)
        fig.add_trace(_mesh(vertices, triangles, colour, opacity, solid.name))
    low, high = np.min([r.min(axis=0) for r in reach], axis=0), np.max([r.max(axis=0) for r in reach], axis=0)
    cell = task.cell
    if cell is not None and cell.floor_z is not None:
        (x0, y0), (x1, y1) = low[:2] - 0.2, high[:2] + 0.2
        z = cell.floor_z
        floor = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])
        fig.add_trace(_mesh(floor, np.array([[0, 1, 2], [0, 2, 3]]), FLOOR, 0.25, f"floor (z = {z:g} m)"))
    fig.add_trace(
        go.Scatter3d(
            x=points[:, 0],
            y=points[:, 1],
            z=points[:, 2],
            mode="markers+text",
            marker={"size": 5, "color": "black", "symbol": "diamond"},
            text=[f"P{i + 1}" for i in range(len(points))],
            textposition="top center",
            name="task points",
            hovertemplate="%{text}: (%{x:.3f}, %{y:.3f}, %{z:.3f}) m<extra></extra>",
        )
    )
    moving: list[np.ndarray] = []  # each arm's vertices (m, V, 3) along the cycle
    for c, colour in zip(report.cycles, _colours(report), strict=True):
        fig.add_trace(
            go.Scatter3d(
                x=c.tool_xyz[:, 0],
                y=c.tool_xyz[:, 1],
                z=c.tool_xyz[:, 2],
                mode="lines",
                line={"color": colour, "width": 3, "dash": "dot"},
                name=f"{c.label}: tool path",
                hoverinfo="skip",
            )
        )
        vertices, triangles = _arm_surface(report, c)
        moving.append(vertices.astype(np.float32))  # a page of float32 halves the frames' size
        fig.add_trace(_mesh(vertices[0], triangles, colour, 1.0, f"{c.label}: arm"))
    arms = [len(fig.data) - 2 * len(moving) + 2 * i + 1 for i in range(len(moving))]  # path, arm, ...
    times = report.cycles[0].time_s
    values = len(times) * sum(v.shape[1] * 3 for v in moving)
    shown = range(0, len(times), max(1, math.ceil(values / MAX_FRAME_VALUES)))
    fig.frames = [
        go.Frame(
            name=str(k),
            data=[go.Mesh3d(x=v[k, :, 0], y=v[k, :, 1], z=v[k, :, 2]) for v in moving],
            traces=arms,
        )
        for k in shown
    ]
    fig.update_layout(
        title={"text": "The cell, with the arm at both bases along the cycle"},
        height=720,
        scene={
            "aspectmode": "data",
            **{f"{a}axis": {"title": {"text": f"{a} [m]"}, "nticks": AXIS_TICKS} for a in "xyz"},
        },
        legend={"itemsizing": "constant"},
        updatemenus=[_play_buttons()],
        sliders=[_time_slider(times, shown)],
        margin={"t": 60, "b": 20},
    )
    return fig


def _arm_surface(report: Report, c: Cycle) -> tuple[np.ndarray, np.ndarray]:
    """The arm's vertices at every sample (m, V, 3) and its triangles: the robot's drawing meshes
    where it has them, otherwise prisms around its collision capsules."""
    drawing = report.problem.robot.drawing
    if drawing is not None and c.drawn_xyz is not None:
        return c.drawn_xyz, drawing.triangles
    return capsule_prisms(c.links_xyz, c.radius_m)


def _colours(report: Report) -> list[str]:
    return [DESIGNER if c.label.startswith("Designer") else RECOMMENDED for c in report.cycles]


def _solids(report: Report) -> list[tuple[Solid, str, float]]:
    cell = report.problem.task.cell
    if cell is None:
        return []
    return [(s, OBSTACLE, 0.45) for s in cell.obstacles] + [(s, KEEP_OUT, 0.15) for s in cell.keep_out]


def _mesh(vertices: np.ndarray, triangles: np.ndarray, colour: str, opacity: float, name: str) -> go.Mesh3d:
    return go.Mesh3d(
        x=vertices[:, 0],
        y=vertices[:, 1],
        z=vertices[:, 2],
        i=triangles[:, 0],
        j=triangles[:, 1],
        k=triangles[:, 2],
        color=colour,
        opacity=opacity,
        flatshading=True,
        name=name,
        showlegend=True,
        hovertemplate=f"{name}<extra></extra>",
    )


def _play_buttons() -> dict[str, Any]:
    play = {
        "frame": {"duration": FRAME_MS, "redraw": True},
        "fromcurrent": True,
        "transition": {"duration": 0},
    }
    # pausing interrupts the playing animation, whose promise plotly then leaves rejected: the
    # console shows "Uncaught (in promise) undefined", harmless, and no other mode pauses
    pause = {"frame": {"duration": 0, "redraw": False}, "mode": "immediate", "transition": {"duration": 0}}
    return {
        "type": "buttons",
        "direction": "left",
        "x": 0.0,
        "y": 0.0,
        "xanchor": "left",
        "yanchor": "top",
        "pad": {"t": 40, "r": 10},
        "buttons": [
            {"label": "Play", "method": "animate", "args": [None, play]},
            {"label": "Pause", "method": "animate", "args": [[None], pause]},
        ],
    }


def _time_slider(times: np.ndarray, shown: range) -> dict[str, Any]:
    # "afterall" queues the frames a drag asks for: "immediate" interrupts the frame being drawn,
    # and plotly leaves the interrupted animation's promise rejected (a console error)
    now = {"mode": "afterall", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}
    return {
        "active": 0,
        "x": 0.15,
        "len": 0.85,
        "pad": {"t": 20},
        "currentvalue": {"prefix": "t = ", "suffix": " s"},
        "steps": [
            {"method": "animate", "label": f"{t:.2f}", "args": [[str(k)], now]} for k, t in enumerate(times)
        ],
    }
