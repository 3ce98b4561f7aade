"""The figures ``solve``, ``compare`` and ``map`` write: search progress, torques, the arm, cost maps.

Each function draws through :mod:`baseplace.plots` (imported only when a figure is asked for) and
returns the files it wrote.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ... import reports, study
from ...evaluation import Evaluation
from ...io.taskfile import TaskFile
from ...model.cell import Cell
from ...model.task import Criterion
from ...search import SearchResult
from .. import signals


def solve_figures(tf: TaskFile, result: study.Run, human: Evaluation, out: Path) -> list[str]:
    """``solve``'s figures: the search's progress, and torques and the arm at the human and best bases."""
    written = _search_progress_figure(
        tf, result, f"best-so-far {result.criterion.label}", f"{tf.name}: {result.label} search", out
    )
    if result.evaluation is not None:
        placements = [("Human base", human)] if human.feasible[0] else []
        placements.append((f"{result.label} base", result.evaluation))
        written += _placement_figures(tf, placements, out)
    return written


def compare_figures(tf: TaskFile, comparison: study.Comparison, out: Path) -> list[str]:
    """``compare``'s figures: PACS's progress (Fig. 7), every search's convergence, the cost surfaces,
    and torques (Fig. 9) and the arm (Fig. 12) at the PACS base."""
    with signals.deferred():  # the plotting library's imports (see signals.deferred)
        from ... import plots

    written: list[str] = []
    pacs = comparison.runs[0]
    human_row = comparison.human
    human_ev = human_row.evaluation
    written += _search_progress_figure(
        tf, pacs, "best-so-far index-ed [J]", f"{tf.name}: PACS search (Fig. 7)", out
    )
    written += plots.save(
        plots.plot_convergence(
            [
                (r.label, r.result.history / first)
                for r in comparison.runs
                if (first := _first_finite(r.result.history)) is not None
            ],
            ylabel="best-so-far cost / first feasible best-so-far cost",
            title=f"{tf.name}: convergence of each search",
        ),
        out,
        "convergence_all",
    )
    maps = comparison.maps
    energy = tf.criterion.with_kind("pacs-t", 0.0)  # PACS-T at gamma 0 is the energy E_t
    if maps is not None and study.plane_axes(tf.space) is not None:
        for criterion, stem in ((pacs.criterion, "surface_index-ed"), (energy, "surface_energy")):
            markers = [("Human base", human_row.base)]
            if criterion == pacs.criterion:
                markers.append(("PACS", pacs.result.best_base))
            else:
                markers += [(r.label, r.result.best_base) for r in comparison.runs[1:]]
            opt = comparison.optimum(criterion)
            if opt is not None:
                markers.append(("Exhaustive optimum", opt.base))
            what = "index-ed [J]" if criterion == pacs.criterion else "energy E_t [J]"
            written += surface_figure(tf, maps, criterion, what, markers, out, stem)
    ev_pacs = pacs.evaluation
    gamma0 = comparison.search("pacs-t", energy)
    if ev_pacs is not None and gamma0 is not None and gamma0.evaluation is not None:
        written += _torque_figure(
            tf, [("PACS base", ev_pacs), ("PACS-T, gamma=0 base", gamma0.evaluation)], out
        )
    if ev_pacs is not None:
        placements = [("Human base", human_ev)] if human_ev is not None and human_ev.feasible[0] else []
        written += _arm_figure(tf, [*placements, ("PACS base", ev_pacs)], out)
    return written


def _search_progress_figure(
    tf: TaskFile, run: study.Run, cost_label: str, title: str, out: Path
) -> list[str]:
    """Best-so-far cost and base of one search per iteration (Fig. 7), as ``convergence``."""
    with signals.deferred():  # the plotting library's imports (see signals.deferred)
        from ... import plots

    result = run.result
    figure = plots.plot_search_progress(
        result.history,
        run.best_path,
        result.trace if result.trace.ndim == 3 else None,
        tf.space.names,
        cost_label=cost_label,
        initial_cost=_initial_cost(result),
        title=title,
    )
    return plots.save(figure, out, "convergence")


def _first_finite(history: np.ndarray) -> float | None:
    """The first feasible best-so-far cost of a search (before it, nothing feasible was found)."""
    finite = history[np.isfinite(history)]
    return float(finite[0]) if len(finite) and finite[0] != 0 else None


def _initial_cost(result: SearchResult) -> float | None:
    value = result.info.get("initial_cost")
    return float(value) if value is not None and np.isfinite(value) else None


def _placement_figures(tf: TaskFile, placements: list[tuple[str, Evaluation]], out: Path) -> list[str]:
    """Torque profiles (Fig. 9) and the 3-D view (Fig. 12) for two placements."""
    return _torque_figure(tf, placements, out) + _arm_figure(tf, placements, out)


def _torque_figure(tf: TaskFile, placements: list[tuple[str, Evaluation]], out: Path) -> list[str]:
    with signals.deferred():  # the plotting library's imports (see signals.deferred)
        from ... import plots

    profiles = [study.torque_profile(tf.robot, tf.task, ev, label) for label, ev in placements]
    panels = [
        (f"{p.label}: O_B = {reports.format_base(ev.bases[0])}", p.time_s, p.torque_nm)
        for p, (_, ev) in zip(profiles, placements, strict=True)
    ]
    figure = plots.plot_torque_profiles(
        panels,
        profiles[0].joints,
        profiles[0].critic_joint,
        tf.robot.joint_names,
        title=f"{tf.name}: joint torques along the task (Fig. 9)",
    )
    return plots.save(figure, out, "torques")


def _arm_figure(tf: TaskFile, placements: list[tuple[str, Evaluation]], out: Path) -> list[str]:
    with signals.deferred():  # the plotting library's imports (see signals.deferred)
        from ... import plots

    poses = [study.arm_poses(tf.robot, tf.task, ev, label) for label, ev in placements]
    figure = plots.plot_arm_3d(
        [(p.label, p.base, p.joints_xyz, p.tool_path, p.links_xyz) for p in poses],
        study.task_points(tf.task),
        title=f"{tf.name}: the arm at the start and goal of each move (Fig. 12)",
        **({} if tf.task.cell is None else _cell_solids(tf.task.cell)),
    )
    return plots.save(figure, out, "arm3d")


def _cell_solids(cell: Cell) -> dict[str, Any]:
    return {"obstacles": cell.obstacles, "keep_out": cell.keep_out, "floor_z": cell.floor_z}


def surface_figure(
    tf: TaskFile,
    maps: study.CostMaps,
    criterion: Criterion,
    what: str,
    markers: list[tuple[str, np.ndarray]],
    out: Path,
    stem: str,
) -> list[str]:
    """The cost map's slice through the optimum (:func:`baseplace.study.surface_slice`), drawn."""
    with signals.deferred():  # the plotting library's imports (see signals.deferred)
        from ... import plots

    cut = study.surface_slice(maps, criterion, markers)
    if cut is None:
        return []
    a, b = cut.axes
    names = cut.names
    held = [
        f"{names[i]} = {_shown(names[i], value)}" + (", the optimum's" if i in cut.at_optimum else "")
        for i, value in cut.held.items()
    ]
    if cut.stride > 1:
        held.append(f"one base in {cut.stride} along each axis")
    title = f"{tf.name}: {what} over the search space" + (f" ({'; '.join(held)})" if held else "")

    def marker_label(marker: study.Marker) -> str:
        off = [f"{names[i]} = {_shown(names[i], marker.base[i])}" for i in marker.off_slice]
        return f"{marker.label}, at {', '.join(off)}" if off else marker.label

    return plots.save(
        plots.plot_cost_map(
            cut.values_a,
            cut.values_b,
            cut.cost,
            axis_names=(f"{names[a]} [m]", f"{names[b]} [m]"),
            cost_label=what,
            markers=[(marker_label(m), m.xy) for m in cut.markers],
            title=title,
            in_the_cell=cut.in_the_cell,
        ),
        out,
        stem,
    )


def _shown(name: str, value: float) -> str:
    return f"{np.rad2deg(value):g} deg" if name == "yaw" else f"{value:g} m"
