"""Everything the browser report shows, as plain objects: the recommendation and its warnings, the
cost map's slices, the cycle at both bases and the methods' table. Nothing here draws or writes.

The report runs the designer's base, one search and, when the space is at most ``max_grid``
bases, the exhaustive pass (its map and its optimum). The recommended base is the cheapest
feasible of the search's answer and the exhaustive optimum.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from ..model.task import Criterion
from ..search import SearchSpace
from ..search.grid import DEFAULT_MAX_GRID
from .cost_maps import CostMaps, cost_maps
from .cycle import Cycle, cycle
from .figure_data import MAX_PLANE_BASES, plane_axes, plane_lattice
from .problem import FloatArray, InputError, PlacementProblem, Progress, quiet
from .remote import Remote
from .searches import Run, run_method
from .summary import Improvement, cost_under, improvement

#: A peak at or above this share of its rating is a warning.
LIMIT_SHARE = 0.95
#: Another base costing at most this share more than the optimum and standing at least
#: :data:`TIE_DISTANCE_M` from it is a tie worth telling the designer (a base at the same place
#: and another yaw is not: with joint 1 vertical through the base, the yaw changes nothing but
#: joint 1's angles).
TIE_SHARE = 0.01
TIE_DISTANCE_M = 0.2
#: The most slices of the cost map the report holds (their bases are at most
#: :data:`~.figure_data.MAX_PLANE_BASES` in all, so that a page stays a few MB); the optimum's slice
#: is always among them.
MAX_SLICES = 48


@dataclass(frozen=True, eq=False)
class MapSlice:
    """The cost over the map's two coordinates, the others held.

    Attributes
    ----------
    label : str
        The held coordinates, e.g. ``"z = 0.2 m, yaw = 90 deg"`` ("" when none varies).
    held : tuple of float
        The held coordinates' values, in the order of :attr:`CostMap.held_axes`.
    cost : ndarray, shape (na, nb)
        ``inf`` where infeasible.
    reason : ndarray of int, shape (na, nb)
        :class:`~baseplace.kernels.reasons.Reason` code of each base (0 where feasible).
    """

    label: str
    held: tuple[float, ...]
    cost: FloatArray
    reason: NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class CostMap:
    """The exhaustive cost map as slices (see :class:`MapSlice`).

    Attributes
    ----------
    axes : tuple of int
        The two coordinates drawn (indices into ``names``).
    names : tuple of str
    values_a, values_b : ndarray, shapes (na,) and (nb,)
        Every ``stride``-th value of the two coordinates.
    stride : int
        1, or for a plane of more bases than the map may hold the step between the bases kept
        along both coordinates (:func:`~.figure_data.plane_lattice`, the optimum's kept).
    held_axes : tuple of int
        The coordinates with several values that each slice holds.
    slices : list of MapSlice
    optimum_slice : int
        Index into ``slices`` of the optimum's slice.
    slices_in_space : int
        How many slices the space has (more than ``len(slices)`` when some were left out).
    """

    axes: tuple[int, int]
    names: tuple[str, ...]
    values_a: FloatArray
    values_b: FloatArray
    stride: int
    held_axes: tuple[int, ...]
    slices: list[MapSlice]
    optimum_slice: int
    slices_in_space: int


@dataclass(frozen=True)
class TableRow:
    """One line of the report's table of strategies.

    Attributes
    ----------
    strategy : str
    base : ndarray, shape (d,)
    cost : float
        Under the report's criterion; ``inf`` when infeasible.
    evaluations : int
    wall_s : float
    note : str
        A search's certificate, or why a base is infeasible.
    """

    strategy: str
    base: FloatArray
    cost: float
    evaluations: int
    wall_s: float
    note: str


@dataclass(frozen=True, eq=False)
class Report:
    """What ``baseplace report`` shows.

    Attributes
    ----------
    problem : PlacementProblem
    criterion : Criterion
    human : Evaluation
        The designer's base (the space's centre when the task gives none).
    search : Run
    optimum : Evaluation or None
        The exhaustive optimum (None beyond ``max_grid``).
    recommended : Evaluation
    recommended_by : str
        Which strategy found it.
    saving : Improvement
        The recommended base against the designer's.
    warnings : list of str
    rows : list of TableRow
    cost_map : CostMap or None
    map_note : str
        Why there is no map ("" when there is).
    cycles : list of Cycle
        At the designer's base (when it is feasible), then at the recommended one.
    torque_share, speed_share : ndarray, shape (n,)
        The recommended base's peak torque and rate as shares of their ratings (NaN unrated).
    """

    problem: PlacementProblem
    criterion: Criterion
    human: Evaluation
    search: Run
    optimum: Evaluation | None
    recommended: Evaluation
    recommended_by: str
    saving: Improvement
    warnings: list[str]
    rows: list[TableRow]
    cost_map: CostMap | None
    map_note: str
    cycles: list[Cycle]
    torque_share: FloatArray
    speed_share: FloatArray

    def row(self, strategy: str) -> TableRow:
        """The table's row of ``strategy``."""
        return next(r for r in self.rows if r.strategy == strategy)


def build_report(
    problem: PlacementProblem,
    method: str,
    criterion: Criterion | None = None,
    *,
    seed: int | None = 0,
    budget: int | None = None,
    params: Mapping[str, float | None] | None = None,
    max_grid: int = DEFAULT_MAX_GRID,
    progress: Progress = quiet,
    remote: Remote | None = None,
    store: str | Path | None = None,
) -> Report:
    """Run what the report shows (see the module's docstring) and gather it.

    Parameters
    ----------
    problem : PlacementProblem
    method : str
        The search, a name of :data:`~baseplace.search.METHODS`.
    criterion : Criterion, optional
        The problem's by default.
    seed, budget, params, max_grid, remote, store
        As for :func:`~.searches.run_method`; ``store`` is where the exhaustive pass streams.
    progress : callable, optional
        ``progress(done, total, note)`` of the search and then the exhaustive pass.

    Raises
    ------
    InputError
        When neither the search nor the exhaustive pass found a feasible base.
    """
    criterion = criterion or problem.criterion
    human = problem.evaluate(problem.human_base(), criterion)
    search = run_method(
        problem,
        method,
        criterion,
        seed=seed,
        budget=budget,
        params=params,
        max_grid=max_grid,
        progress=progress,
        remote=remote,
        store=None if store is None else Path(store) / "search",
    )
    maps = None
    map_note = f"no cost map: {problem.space.size:,} bases is more than --max-grid {max_grid:,}"
    if problem.space.size <= max_grid:
        maps = cost_maps(problem, criterion, progress, remote=remote, store=store)
        map_note = "" if plane_axes(problem.space) is not None else "no cost map: the space has no plane"
    optimum = None
    if maps is not None:
        base, cost = maps.best(criterion)
        optimum = problem.evaluate(base, criterion) if math.isfinite(cost) else None
    by, recommended = _recommend(problem, criterion, search, optimum)
    cycles = [cycle(problem.robot, problem.task, recommended, "Recommended base")]
    if human.feasible[0]:
        cycles.insert(0, cycle(problem.robot, problem.task, human, "Designer's base"))
    torque_share = _shares(recommended.peak_torque_nm[0], problem.robot.torque_limits)
    speed_share = _shares(recommended.peak_rate[0], problem.robot.velocity_limits)
    return Report(
        problem=problem,
        criterion=criterion,
        human=human,
        search=search,
        optimum=optimum,
        recommended=recommended,
        recommended_by=by,
        saving=improvement(criterion, human, recommended),
        warnings=_warnings(problem, criterion, human, search, maps, optimum, torque_share, speed_share),
        rows=_rows(problem, criterion, human, search, maps, optimum),
        cost_map=None if maps is None or map_note else cost_map(maps, criterion),
        map_note=map_note,
        cycles=cycles,
        torque_share=torque_share,
        speed_share=speed_share,
    )


def _recommend(
    problem: PlacementProblem, criterion: Criterion, search: Run, optimum: Evaluation | None
) -> tuple[str, Evaluation]:
    """The cheaper feasible of the search's answer and the exhaustive optimum, and who found it."""
    found = search.evaluation if search.evaluation is not None and search.evaluation.feasible[0] else None
    if optimum is None or not optimum.feasible[0]:
        if found is None:
            raise InputError(
                problem.source or "task",
                "search",
                f"no feasible base found ({search.result.message}); try a larger --budget or --max-grid",
            )
        return search.label, found
    if found is not None and cost_under(criterion, found) <= cost_under(criterion, optimum):
        return f"{search.label}, the exhaustive optimum", found
    return "the exhaustive search", optimum


def _shares(peak: FloatArray, rating: FloatArray) -> FloatArray:
    rated = np.isfinite(rating) & (rating > 0)
    return np.where(rated, np.abs(peak) / np.where(rated, rating, 1.0), np.nan)


def _rows(
    problem: PlacementProblem,
    criterion: Criterion,
    human: Evaluation,
    search: Run,
    maps: CostMaps | None,
    optimum: Evaluation | None,
) -> list[TableRow]:
    def why(ev: Evaluation) -> str:
        return "" if ev.feasible[0] else ev.reason_text(0, problem.robot.joint_names)

    result = search.result
    human_label = "Designer's base" if problem.human_given else "Space's centre (no base given)"
    rows = [TableRow(human_label, human.bases[0], cost_under(criterion, human), 1, 0.0, why(human))]
    search_cost = math.inf if search.evaluation is None else cost_under(criterion, search.evaluation)
    rows.append(
        TableRow(
            search.label,
            result.best_base,
            search_cost,
            result.evaluations,
            result.wall_s,
            result.certificate if result.feasible else result.message,
        )
    )
    if maps is not None and optimum is not None:
        rows.append(
            TableRow(
                "Exhaustive search",
                optimum.bases[0],
                cost_under(criterion, optimum),
                maps.evaluations,
                maps.wall_s,
                "exact (every base evaluated)",
            )
        )
    return rows


def _warnings(
    problem: PlacementProblem,
    criterion: Criterion,
    human: Evaluation,
    search: Run,
    maps: CostMaps | None,
    optimum: Evaluation | None,
    torque_share: FloatArray,
    speed_share: FloatArray,
) -> list[str]:
    names = problem.robot.joint_names
    out = []
    if not human.feasible[0]:
        out.append(f"The designer's base is infeasible: {human.reason_text(0, names)}.")
    for what, shares in (("torque", torque_share), ("speed", speed_share)):
        for j in np.flatnonzero(shares >= LIMIT_SHARE):
            out.append(
                f"At the recommended base, {names[j]} reaches {100 * shares[j]:.1f}% of its rated {what}."
            )
    if maps is None:
        out.append(
            f"{search.label}'s answer is not checked against the exhaustive optimum "
            f"({problem.space.size:,} bases is more than --max-grid); certificate: "
            f"{search.result.certificate}."
        )
    elif optimum is not None and search.evaluation is not None and search.evaluation.feasible[0]:
        found, best = cost_under(criterion, search.evaluation), cost_under(criterion, optimum)
        if found > best:
            gap = 100 * (found - best) / best if best > 0 else math.inf
            out.append(
                f"{search.label} ended {gap:.2f}% above the exhaustive optimum; the report recommends "
                "the optimum."
            )
    if maps is not None and optimum is not None:
        tie = distant_tie(maps, criterion, optimum.bases[0])
        if tie is not None:
            base, share = tie
            out.append(
                f"A tie between distant bases: {_format(problem.space, base)} costs only "
                f"{100 * share:.2f}% more than the optimum; either may suit the cell better."
            )
    return out


def distant_tie(maps: CostMaps, criterion: Criterion, best: FloatArray) -> tuple[FloatArray, float] | None:
    """The cheapest base within :data:`TIE_SHARE` of the optimum's cost that stands at least
    :data:`TIE_DISTANCE_M` from it: (base, its excess as a share)."""
    space = maps.space
    flat = maps.best_index(criterion)
    if flat is None:
        return None
    lowest = float(maps.at(criterion, [flat])[0][0])
    if lowest <= 0:
        return None
    pick, pick_cost = -1, math.inf  # the cheapest far one, the first in C order among equals
    for block in maps.blocks(criterion):
        near = np.flatnonzero(block.cost <= lowest * (1 + TIE_SHARE))
        if not near.size:
            continue
        bases = space.bases(space.unravel(block.start + near))
        far = near[np.linalg.norm(bases[:, :3] - best[:3], axis=1) >= TIE_DISTANCE_M]
        if far.size and block.cost[far].min() < pick_cost:
            i = far[np.argmin(block.cost[far])]
            pick, pick_cost = block.start + int(i), float(block.cost[i])
    if pick < 0:
        return None
    return space.bases(space.unravel(np.int64(pick))), pick_cost / lowest - 1


def _format(space: SearchSpace, base: FloatArray) -> str:
    parts = [f"{n} = {slice_value(n, float(v))}" for n, v in zip(space.names, base, strict=True)]
    return "(" + ", ".join(parts) + ")"


def slice_value(name: str, value: float) -> str:
    """A coordinate's value as people read it: metres, or degrees for the yaw."""
    return f"{np.rad2deg(value):.4g} deg" if name == "yaw" else f"{value:.4g} m"


def cost_map(
    maps: CostMaps, criterion: Criterion, max_slices: int = MAX_SLICES, max_bases: int | None = None
) -> CostMap:
    """The map under ``criterion`` as slices over :func:`~.figure_data.plane_axes`: one per value
    of every other coordinate with several values, at most ``max_slices`` of them and at most
    ``max_bases`` (:data:`~.figure_data.MAX_PLANE_BASES`) bases in all (evenly spread, the
    optimum's always kept; a plane of more bases is thinned, :func:`~.figure_data.plane_lattice`)."""
    max_bases = max_bases or MAX_PLANE_BASES
    space = maps.space
    axes = plane_axes(space)
    if axes is None:
        raise ValueError("the space has no plane to map")
    a, b = axes
    held_axes = tuple(i for i in range(space.dims) if i not in axes and space.shape[i] > 1)
    combos = list(itertools.product(*(range(space.shape[i]) for i in held_axes)))
    flat = maps.best_index(criterion)
    best = np.unravel_index(0 if flat is None else flat, space.shape)
    best_combo = tuple(int(best[i]) for i in held_axes)
    rows, columns, stride = plane_lattice(
        space.shape[a], space.shape[b], int(best[a]), int(best[b]), max_bases
    )
    max_slices = max(1, min(max_slices, max_bases // (len(rows) * len(columns))))
    keep = sorted(
        {*np.linspace(0, len(combos) - 1, min(max_slices, len(combos))).round().astype(int).tolist()}
        | {combos.index(best_combo)}
    )
    while len(keep) > max_slices:  # the optimum's slice made one too many: drop another
        keep.remove(next(k for k in keep if combos[k] != best_combo))
    indices = []
    for k in keep:
        index = [0] * space.dims  # a coordinate with one value, or one of the plane's (ignored)
        for j, i in enumerate(held_axes):
            index[i] = combos[k][j]
        indices.append(index)
    slices = []
    for k, (plane, why) in zip(keep, maps.planes(criterion, axes, indices, rows, columns), strict=True):
        combo = combos[k]
        held = tuple(float(space.values[i][combo[j]]) for j, i in enumerate(held_axes))
        label = ", ".join(
            f"{space.names[i]} = {slice_value(space.names[i], v)}"
            for i, v in zip(held_axes, held, strict=True)
        )
        slices.append(MapSlice(label, held, np.asarray(plane, dtype=float), np.asarray(why, dtype=np.int64)))
    return CostMap(
        axes=(a, b),
        names=tuple(space.names),
        values_a=space.values[a][rows],
        values_b=space.values[b][columns],
        stride=stride,
        held_axes=held_axes,
        slices=slices,
        optimum_slice=keep.index(combos.index(best_combo)),
        slices_in_space=len(combos),
    )
