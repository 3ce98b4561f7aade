"""A trade-off front between two objectives (a third as colour), with marked placements."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from ._common import COLOURS, MARKERS, new_figure


def plot_front(
    values: ArrayLike,
    labels: Sequence[str],
    markers: Sequence[tuple[str, ArrayLike]] = (),
    *,
    title: str = "",
    exact: bool = True,
) -> Figure:
    """The front's points (and with two objectives its staircase), the first objective along x.

    Parameters
    ----------
    values : array_like, shape (m, 2) or (m, 3)
        The front, sorted by its first objective; a third column colours the points.
    labels : sequence of str
        Axis labels with units, one per column.
    markers : sequence of (label, values (k,))
        Placements to mark (the human base, PACS-T's answers); NaN values are left out.
    title : str
    exact : bool
        Said in the legend: the exact front, or the one a search found.
    """
    front = np.asarray(values, dtype=float).reshape(-1, len(labels))
    figure = new_figure(7.0, 5.2)
    ax = figure.add_subplot()
    name = "front (exact)" if exact else "front (found by search)"
    if front.shape[1] == 3:
        points = ax.scatter(front[:, 0], front[:, 1], c=front[:, 2], s=14, cmap="viridis", label=name)
        figure.colorbar(points, ax=ax, label=labels[2])
    else:
        ax.step(front[:, 0], front[:, 1], where="post", color="0.6", linewidth=0.8)
        ax.scatter(front[:, 0], front[:, 1], s=14, color=COLOURS[0], label=name, zorder=3)
    for k, (label, point) in enumerate(markers):
        p = np.asarray(point, dtype=float)
        if not np.all(np.isfinite(p[:2])):
            continue
        ax.scatter(
            p[0],
            p[1],
            marker=MARKERS[k % len(MARKERS)],
            s=110,
            color=COLOURS[(k + 1) % len(COLOURS)],
            edgecolors="black",
            linewidths=0.6,
            label=label,
            zorder=4,
        )
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.legend(fontsize="small", loc="upper right")
    if title:
        ax.set_title(title)
    return figure
