"""A cost over the plane of base positions: surface and contour, infeasible bases hatched."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.artist import Artist
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike

from ._common import COLOURS, MARKERS, new_figure


def plot_cost_map(
    x: ArrayLike,
    y: ArrayLike,
    cost: ArrayLike,
    *,
    axis_names: tuple[str, str] = ("x [m]", "y [m]"),
    cost_label: str = "cost",
    markers: Sequence[tuple[str, ArrayLike]] = (),
    title: str = "",
    surface: bool = True,
    in_the_cell: ArrayLike | None = None,
) -> Figure:
    """Draw a cost map as a 3-D surface (left) and a filled contour (right).

    Parameters
    ----------
    x : array-like, shape (nx,)
    y : array-like, shape (ny,)
        Grid values of the two plotted coordinates.
    cost : array-like, shape (nx, ny)
        ``cost[i, j]`` at ``(x[i], y[j])``; NaN or inf where the base is infeasible. Infeasible
        bases are hatched grey, never drawn as zero.
    axis_names : (str, str)
        Axis labels with units.
    cost_label : str
        Colour-bar label with units.
    markers : sequence of (label, (px, py))
        Bases to mark (human base, each method's answer, the exhaustive optimum).
    title : str
    surface : bool
        Draw the 3-D surface panel.
    in_the_cell : array-like of bool, shape (nx, ny), optional
        Infeasible bases that fail because of the cell (footprint or collision), cross-hatched
        apart from those out of reach or over a limit.
    """
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    c = np.asarray(cost, dtype=float)
    bad = ~np.isfinite(c)
    by_cell = bad & (np.zeros(c.shape, bool) if in_the_cell is None else np.asarray(in_the_cell, bool))
    by_arm = bad & ~by_cell
    values = np.where(bad, np.nan, c)
    figure = new_figure(12.0 if surface else 7.5, 5.6)
    if title:
        figure.suptitle(title)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    finite = values[~bad]
    if finite.size == 0:
        ax = figure.add_subplot(1, 1, 1)
        ax.text(0.5, 0.5, "no feasible base in this plane", ha="center", va="center", transform=ax.transAxes)
        return figure
    lo, hi = np.percentile(finite, [0.0, 98.0])
    if hi <= lo:
        hi = lo + 1.0
    levels = MaxNLocator(nbins=20).tick_values(lo, hi)
    lo, hi = float(levels[0]), float(levels[-1])
    clip_note = np.nanmax(values) > hi
    clipped = np.clip(values, lo, hi)

    if surface:
        grid = figure.add_gridspec(1, 2, width_ratios=[1.0, 1.15])
        ax3 = figure.add_subplot(grid[0, 0], projection="3d")
        ax3.plot_surface(
            X,
            Y,
            np.ma.masked_invalid(clipped),
            cmap="viridis",
            vmin=lo,
            vmax=hi,
            rcount=90,
            ccount=90,
            linewidth=0,
        )
        ax3.set_xlabel(axis_names[0])
        ax3.set_ylabel(axis_names[1])
        ax3.zaxis.set_rotate_label(False)  # matplotlib's automatic angle prints it upside down here
        ax3.set_zlabel(cost_label, rotation=90, labelpad=8)
        ax3.set_title("surface (holes: infeasible bases)", fontsize=10)
        ax3.view_init(elev=30, azim=-125)
        ax3.set_box_aspect(None, zoom=0.85)  # room for the z label
        ax3.xaxis.set_major_locator(MaxNLocator(5))
        ax3.yaxis.set_major_locator(MaxNLocator(5))
        ax = figure.add_subplot(grid[0, 1])
    else:
        ax = figure.add_subplot(1, 1, 1)
    filled = ax.contourf(
        X, Y, clipped, levels=levels, cmap="viridis", extend="max" if np.nanmax(values) > hi else "neither"
    )
    ax.contour(X, Y, clipped, levels=levels[::4], colors="k", linewidths=0.4, alpha=0.5)
    for mask, shade, hatch in ((by_arm, "0.85", "///"), (by_cell, "#f2c6b6", "xx")):
        if mask.any():
            ax.contourf(X, Y, mask.astype(float), levels=[0.5, 1.5], colors=[shade])
            ax.contourf(X, Y, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch])
    bar = figure.colorbar(filled, ax=ax, shrink=0.9)
    bar.set_label(cost_label)
    handles: list[Artist] = []
    for k, (label, point) in enumerate(markers):
        p = np.asarray(point, dtype=float)
        if p.size < 2 or not np.all(np.isfinite(p[:2])):
            continue
        ring = label.lower().startswith(("exhaustive", "optimum"))
        colour = COLOURS[k % len(COLOURS)]
        (h,) = ax.plot(
            p[0],
            p[1],
            linestyle="none",
            marker="o" if ring else MARKERS[k % len(MARKERS)],
            markersize=18 if ring else (13 if k == 0 else 10),
            markerfacecolor="none" if ring else colour,
            markeredgecolor="black" if ring else "white",
            markeredgewidth=2.0 if ring else 1.2,
            label=f"{label} ({p[0]:.2f}, {p[1]:.2f})",
            clip_on=False,
            zorder=6 if ring else 5,
        )
        handles.append(h)
    if by_arm.any():
        label = "infeasible: out of reach or over a limit"
        handles.append(Patch(facecolor="0.85", hatch="///", edgecolor="0.4", label=label))
    if by_cell.any():
        label = "infeasible: collides with the cell (or the pedestal stands in it)"
        handles.append(Patch(facecolor="#f2c6b6", hatch="xx", edgecolor="0.4", label=label))
    ax.set_xlabel(axis_names[0])
    ax.set_ylabel(axis_names[1])
    ax.set_aspect("equal")
    ax.set_title(
        "contour, with the bases found"
        + ("\n(colours saturate above the 98th percentile)" if clip_note else ""),
        fontsize=10,
    )
    # below every panel, where constrained layout keeps it clear of the axis labels
    figure.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    return figure
