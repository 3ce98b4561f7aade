"""The arm at its start and goal poses, with the tool's path, for several bases (Fig. 12)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import ArrayLike

from ..model.cell import Solid
from ._common import COLOURS, new_figure

#: Colours of the cell: obstacles, keep-out zones, the floor.
_OBSTACLE, _KEEP_OUT, _FLOOR = "#8c6d46", "#d62728", "0.6"


def solid_faces(solid: Solid, segments: int = 24) -> list[np.ndarray]:
    """The triangles of a solid's surface in the world, each (3, 3) [m], for drawing."""
    vertices, triangles = solid.surface(segments)
    return list(vertices[triangles])


def _draw_cell(
    ax: object, obstacles: Sequence[Solid], keep_out: Sequence[Solid], floor_z: float | None, span: np.ndarray
) -> list[Line2D]:
    """Draw the cell's solids and floor on a 3-D axes; their legend entries."""
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    handles: list[Line2D] = []
    for solids, colour, alpha, label in (
        (obstacles, _OBSTACLE, 0.12, "obstacle"),
        (keep_out, _KEEP_OUT, 0.15, "keep-out zone"),
    ):
        for solid in solids:
            faces = Poly3DCollection(solid_faces(solid), facecolor=colour, edgecolor="none", alpha=alpha)
            ax.add_collection3d(faces)  # type: ignore[attr-defined]
            top = solid.position + [0.0, 0.0, float(np.abs(solid.rotation @ solid.size).max())]
            ax.text(*top, solid.name, fontsize=8, color=colour)  # type: ignore[attr-defined]
        if solids:
            handles.append(Patch(facecolor=colour, alpha=alpha + 0.2, label=label))  # type: ignore[arg-type]
    if floor_z is not None:
        (x0, y0), (x1, y1) = span[0, :2], span[1, :2]
        quad = np.array([[x0, y0, floor_z], [x1, y0, floor_z], [x1, y1, floor_z], [x0, y1, floor_z]])
        ax.add_collection3d(Poly3DCollection([quad], facecolor=_FLOOR, alpha=0.2))  # type: ignore[attr-defined]
        handles.append(Patch(facecolor=_FLOOR, alpha=0.4, label=f"floor (z = {floor_z:g} m)"))  # type: ignore[arg-type]
    return handles


def plot_arm_3d(
    placements: Sequence[
        tuple[str, ArrayLike, ArrayLike, ArrayLike] | tuple[str, ArrayLike, ArrayLike, ArrayLike, ArrayLike]
    ],
    task_points: ArrayLike,
    *,
    title: str = "",
    obstacles: Sequence[Solid] = (),
    keep_out: Sequence[Solid] = (),
    floor_z: float | None = None,
) -> Figure:
    """A 3-D view of each placement.

    Parameters
    ----------
    placements : sequence of (label, base (d,), joints_xyz (P, k, 3), tool_path (m, 3)[, links (P, C, 2, 3)])
        ``joints_xyz[p]`` are the points along the arm (base, joint frames, tool) in the world [m]
        at the p-th key pose (each move's start, then the last goal); ``tool_path`` is the tool
        point along the cycle; ``links``, when given, the ends of the collision capsules' segments
        at the same poses, drawn as the arm (the joint frames then as dots).
    task_points : array-like, shape (P, 3)
        The task's points in the world (P_A, P_B, ...).
    obstacles, keep_out : sequence of Solid
        The cell's solids, drawn translucent (keep-out zones in red).
    floor_z : float, optional
        The floor's height [m], drawn as a grey plane.
    """
    figure = new_figure(8.5, 7.0)
    if title:
        figure.suptitle(title)
    ax = figure.add_subplot(1, 1, 1, projection="3d")
    pts = np.asarray(task_points, dtype=float)
    everything = [pts]
    handles = []
    for k, (label, base, joints_xyz, tool_path, *links) in enumerate(placements):
        colour = COLOURS[k % len(COLOURS)]
        arm = np.asarray(joints_xyz, dtype=float)
        path = np.asarray(tool_path, dtype=float)
        b = np.asarray(base, dtype=float)
        for p, pose in enumerate(arm):
            style = "-" if p == 0 else "--"
            if links:
                for a_end, b_end in np.asarray(links[0], dtype=np.float64)[p]:
                    seg = np.stack([a_end, b_end])
                    ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], style, color=colour, linewidth=3.0)
                ax.plot(
                    pose[:, 0],
                    pose[:, 1],
                    pose[:, 2],
                    linestyle="none",
                    color=colour,
                    marker="o",
                    markersize=3,
                )
                continue
            ax.plot(
                pose[:, 0],
                pose[:, 1],
                pose[:, 2],
                style,
                color=colour,
                linewidth=2.4,
                marker="o",
                markersize=3.5,
            )
        ax.plot(path[:, 0], path[:, 1], path[:, 2], ":", color=colour, linewidth=1.6)
        ax.plot([b[0]], [b[1]], [b[2]], marker="s", markersize=9, color=colour, linestyle="none")
        handles.append(
            Line2D(
                [],
                [],
                color=colour,
                marker="s",
                linewidth=2.4,
                label=f"{label} at ({b[0]:.2f}, {b[1]:.2f}, {b[2]:.2f}) m"
                + (f", yaw {np.rad2deg(b[3]):.0f} deg" if b.size > 3 else ""),
            )
        )
        everything += [arm.reshape(-1, 3), path]
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], linestyle="none", marker="*", markersize=14, color="k")
    # one label per place: a cycle that returns to its start names that point once ("P_A = P_5")
    names = ["P_A" if i == 0 else ("P_B" if i == 1 else f"P_{i + 1}") for i in range(len(pts))]
    labelled: list[tuple[np.ndarray, list[str]]] = []
    for point, name in zip(pts, names, strict=True):
        for seen, group in labelled:
            if np.allclose(point, seen, atol=1e-6):
                group.append(name)
                break
        else:
            labelled.append((point, [name]))
    for point, group in labelled:
        ax.text(point[0], point[1], point[2] + 0.08, " = ".join(group), fontsize=10)
    handles += [
        Line2D([], [], color="0.3", linestyle="-", linewidth=2.4, label="arm at the start of the move"),
        Line2D([], [], color="0.3", linestyle="--", linewidth=2.4, label="arm at the goal"),
        Line2D([], [], color="0.3", linestyle=":", linewidth=1.6, label="tool path"),
        Line2D([], [], color="k", marker="*", linestyle="none", markersize=12, label="task points"),
    ]
    for solid in (*obstacles, *keep_out):
        everything.append(np.vstack(solid_faces(solid, segments=8)))
    allp = np.vstack(everything)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    lo[2] = min(lo[2], 0.0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + 0.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(centre[2] - half, lo[2] - 0.1), max(centre[2] - half, lo[2] - 0.1) + 2 * half)
    span = np.array([[centre[0] - half, centre[1] - half], [centre[0] + half, centre[1] + half]])
    handles += _draw_cell(ax, obstacles, keep_out, floor_z, span)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.view_init(elev=22, azim=-60)
    ax.legend(handles=handles, fontsize=8, loc="upper left")
    return figure
