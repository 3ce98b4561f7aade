"""Trade-off fronts: the (base, configuration) pairs that no other pair beats on every objective.

A base whose other IK configuration trades energy for torque belongs on the front, so the front
is over pairs, not bases. Exact from the exhaustive maps (every pair of the space) when the space
is within ``max_grid``; otherwise from optuna's NSGA-II over (grid indices, configuration), which
finds an approximation of it (``exact`` False).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..evaluate import configurations
from ..model.task import Criterion
from ..search.grid import DEFAULT_MAX_GRID
from .cost_maps import CostMaps, cost_maps
from .problem import FloatArray, InputError, PlacementProblem, Progress, quiet
from .remote import Remote

#: objective name -> (attribute of an Evaluation and of CostMaps, and key of ``evaluate --json``;
#: label with unit).
OBJECTIVES: dict[str, tuple[str, str]] = {
    "energy": ("energy_j", "energy E_t [J]"),
    "index-ed": ("index_ed", "index-ed [J]"),
    "absolute-work": ("absolute_work_j", "absolute work [J]"),
    "critic-torque": ("critic_torque_nm", "peak critical torque [N m]"),
}

#: Distinct (base, configuration) pairs NSGA-II evaluates when given no budget.
DEFAULT_FRONT_BUDGET = 2000


@dataclass(frozen=True, eq=False)
class Front:
    """A trade-off front, sorted by its first objective.

    Attributes
    ----------
    objectives : tuple of str
        Keys of :data:`OBJECTIVES`, 2 or 3 of them.
    bases : ndarray, shape (m, d)
        The front's bases ([m], yaw [rad]).
    configurations : tuple of str
        The IK configuration of each, length m.
    values : ndarray, shape (m, len(objectives))
        Each pair's objectives, in the units of :data:`OBJECTIVES`.
    exact : bool
        Every (base, configuration) pair of the space was evaluated: this is the front.
    evaluations : int
        Distinct (base, configuration) pairs evaluated.
    wall_s : float
    method : str
        ``"exhaustive"`` or ``"nsga-ii"``.
    """

    objectives: tuple[str, ...]
    bases: FloatArray
    configurations: tuple[str, ...]
    values: FloatArray
    exact: bool
    evaluations: int
    wall_s: float
    method: str


def parse_objectives(text: str | Sequence[str], source: str = "--objectives") -> tuple[str, ...]:
    """Two or three distinct objective names (comma-separated text or a sequence);
    :class:`InputError` naming the known ones otherwise."""
    names = [n.strip() for n in (text.split(",") if isinstance(text, str) else text) if n.strip()]
    unknown = [n for n in names if n not in OBJECTIVES]
    if unknown:
        raise InputError(
            source, "", f"unknown objective {unknown[0]!r}: expected two or three of {', '.join(OBJECTIVES)}"
        )
    if len(set(names)) != len(names) or not 2 <= len(names) <= 3:
        raise InputError(
            source, "", f"expected two or three distinct objectives, got {', '.join(names) or 'none'}"
        )
    return tuple(names)


def non_dominated(values: NDArray[np.float64]) -> NDArray[np.intp]:
    """Indices of the rows no other row dominates (all <=, one <), for minimisation; of rows
    equal to 1e-9, the first. Rows with a non-finite value are left out.

    Parameters
    ----------
    values : ndarray, shape (n, k)

    Returns
    -------
    indices : ndarray of int, shape (m,)
        In the order of the first column (then the others), ascending.
    """
    # pairs equal to a nanojoule (or nano newton metre) are one point: the paper arm's wrist
    # configurations give the same energies up to rounding
    values = np.round(values, 9)
    finite = np.flatnonzero(np.all(np.isfinite(values), axis=1))
    order = finite[np.lexsort(values[finite].T[::-1])]  # by column 0, then 1, ...
    if values.shape[1] == 2:  # sorted by x: a row is kept when its y is below every earlier one
        y = values[order, 1]
        earlier = np.concatenate([[np.inf], np.minimum.accumulate(y)[:-1]])
        kept_2d: NDArray[np.intp] = order[y < earlier].astype(np.intp)
        return kept_2d
    kept: list[int] = []
    front = np.zeros((0, values.shape[1]))
    for i in order:
        row = values[i]
        # sorted: no later row dominates an earlier one, so a row is kept iff none kept dominates
        # it; an equal row is dominated by nothing but is a duplicate
        if len(front) and np.any(np.all(front <= row, axis=1)):
            continue
        kept.append(int(i))
        front = np.vstack([front, row])
    return np.array(kept, dtype=np.intp)


def _exact_front(maps: CostMaps, names: Sequence[str]) -> tuple[NDArray[np.intp], FloatArray]:
    """The front of every (base, configuration) pair of ``maps``, a block of bases at a time:
    pair p = configuration * size + base, and its objectives (m, len(names)), as
    :func:`non_dominated` of all the pairs at once gives them (a block's front, merged with the
    front so far in the pairs' order, keeps the first of equal pairs)."""
    size = maps.space.size
    pairs = np.zeros(0, dtype=np.intp)
    values = np.zeros((0, len(names)))
    wanted = ["feasible", *(OBJECTIVES[n][0] for n in names)]
    for start, _, columns in maps.reads(wanted):
        feasible = columns["feasible"]
        k, m = feasible.shape
        objectives = [np.where(feasible, columns[OBJECTIVES[n][0]], np.nan).ravel() for n in names]
        candidates = np.concatenate([pairs, (np.arange(k)[:, None] * size + start + np.arange(m)).ravel()])
        rows = np.concatenate([values, np.stack(objectives, axis=-1)])
        order = np.argsort(candidates, kind="stable")
        keep = order[non_dominated(rows[order])]
        pairs, values = candidates[keep], rows[keep]
    return pairs, values


def pareto_front(
    problem: PlacementProblem,
    objectives: Sequence[str],
    *,
    criterion: Criterion | None = None,
    max_grid: int = DEFAULT_MAX_GRID,
    budget: int | None = None,
    seed: int | None = 0,
    progress: Progress = quiet,
    remote: Remote | None = None,
    store: str | Path | None = None,
) -> Front:
    """The trade-off front of ``objectives`` over the problem's space and configurations.

    Parameters
    ----------
    problem : PlacementProblem
    objectives : sequence of str
        Two or three keys of :data:`OBJECTIVES`.
    criterion : Criterion, optional
        Its energy mode and joints define the energies (the problem's by default).
    max_grid : int
        The front is exact (every pair evaluated) for a space of at most this many bases.
    budget : int, optional
        Beyond ``max_grid``: distinct (base, configuration) pairs for NSGA-II (default
        :data:`DEFAULT_FRONT_BUDGET`).
    seed : int, optional
        NSGA-II's seed.
    progress : callable, optional
    remote : Remote, optional
        The exhaustive pass on a Dask cluster (same front).
    store : path, optional
        A folder the exhaustive pass streams into (see :func:`~.cost_maps.cost_maps`): memory
        stays bounded whatever the space's size, and a stopped run resumes there.

    Returns
    -------
    Front
    """
    names = parse_objectives(objectives, "objectives")
    criterion = criterion or problem.criterion
    t0 = time.perf_counter()
    if problem.space.size <= max_grid:
        maps = cost_maps(problem, criterion, progress, remote=remote, store=store)
        size = problem.space.size
        pairs, values = _exact_front(maps, names)
        config, base = np.divmod(pairs, size)
        return Front(
            objectives=names,
            bases=problem.space.bases(problem.space.unravel(base)),
            configurations=tuple(maps.labels[c] for c in config),
            values=values,
            exact=True,
            evaluations=len(maps.labels) * size,
            wall_s=time.perf_counter() - t0,
            method="exhaustive",
        )
    from .front_search import nsga2_front

    pairs, values, evaluations = nsga2_front(
        problem, names, criterion, budget or DEFAULT_FRONT_BUDGET, seed, progress
    )
    keep = non_dominated(values)
    labels = configurations(problem.robot, problem.task)
    return Front(
        objectives=names,
        bases=problem.space.bases(pairs[keep, :-1]),
        configurations=tuple(labels[c] for c in pairs[keep, -1]),
        values=values[keep],
        exact=False,
        evaluations=evaluations,
        wall_s=time.perf_counter() - t0,
        method="nsga-ii",
    )
