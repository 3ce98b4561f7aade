"""One search method on a placement problem, and the label a table or figure gives it."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..evaluate import make_objective
from ..evaluation import Evaluation
from ..model.task import Criterion
from ..search import METHODS, ParameterError, SearchResult, SearchSpace, method
from ..search.grid import DEFAULT_MAX_GRID
from ..search.objective import sanitize_costs
from ..search.result import build_result
from .checks import check_grid_size
from .problem import FloatArray, InputError, PlacementProblem, Progress, quiet
from .remote import Remote, local_grid_objective, sweep_chunk
from .store import SweepStore

#: The array of a stored exhaustive search: one criterion's cost per base.
COST: dict[str, tuple[type, Any]] = {"cost": (np.float64, np.nan)}


@dataclass(frozen=True, eq=False)
class Run:
    """One search and the evaluations of its answer.

    Attributes
    ----------
    method : str
        The method's name (a key of :data:`~baseplace.search.METHODS`).
    label : str
        Row name, e.g. ``"PACS-T, gamma=2"``.
    criterion : Criterion
    result : SearchResult
    evaluation : Evaluation or None
        Every criterion at the best base (None when nothing feasible was found).
    best_path : ndarray, shape (iterations, d)
        Best-so-far base after every iteration (for Fig. 7b).
    """

    method: str
    label: str
    criterion: Criterion
    result: SearchResult
    evaluation: Evaluation | None
    best_path: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))


def run_method(
    problem: PlacementProblem,
    name: str,
    criterion: Criterion | None = None,
    *,
    seed: int | None = 0,
    budget: int | None = None,
    params: Mapping[str, float | None] | None = None,
    label: str | None = None,
    max_grid: int = DEFAULT_MAX_GRID,
    progress: Progress = quiet,
    remote: Remote | None = None,
    store: str | Path | None = None,
) -> Run:
    """Run one search method on a problem's space from its human base.

    Parameters
    ----------
    problem : PlacementProblem
    name : str
        A method of :data:`~baseplace.search.METHODS`.
    criterion : Criterion, optional
        What the search minimises (the problem's by default).
    seed : int, optional
    budget : int, optional
        Distinct evaluations; the method's default when None (the exhaustive ``grid`` takes
        none).
    params : mapping, optional
        Method parameters (PACS: ``max_iterations``, ``n_ants``, ``q0``, ``rho``, ``xi``); those
        the method does not take are left out, so one set serves every method.
    label : str, optional
        Row name; :func:`method_label` by default.
    max_grid : int
        Largest space the exhaustive search accepts (:class:`InputError` otherwise).
    progress : callable, optional
        ``progress(iteration, expected_iterations, note)`` after every iteration.
    remote : Remote, optional
        A Dask cluster for the exhaustive search's bases (same result); the other methods
        ignore it.
    store : path, optional
        For the exhaustive search: a folder its costs stream into, which a stopped run resumes
        from (see :class:`~.store.SweepStore`); the same result. The other methods ignore it.

    Raises
    ------
    InputError
        For an exhaustive search over more than ``max_grid`` bases, or a method parameter out
        of its range (:class:`~baseplace.search.ParameterError`, field ``"method"``).
    """
    criterion = criterion or problem.criterion
    info = method(name)
    space = problem.space
    kwargs: dict[str, Any] = {"initial": problem.human_base()}
    kwargs.update({k: v for k, v in (params or {}).items() if k in info.parameters})
    if info.name == "auto":
        kwargs["chunk"] = sweep_chunk(problem.robot, problem.task)
        kwargs["starts"] = problem.search_starts()
    if info.exhaustive:
        check_grid_size(problem, max_grid)
        budget = None
        kwargs["max_points"] = max(max_grid, space.size)
        kwargs["chunk"] = sweep_chunk(problem.robot, problem.task)
    path: list[FloatArray] = []
    total = _expected_iterations(info.name, budget, kwargs, space.size)

    def callback(intermediate: SearchResult) -> None:
        path.append(np.array(intermediate.best_base, dtype=float))
        best = intermediate.best_cost
        note = f"best {best:.6g}" if np.isfinite(best) else "no feasible base yet"
        progress(intermediate.iterations, total, f"{intermediate.evaluations} evaluations, {note}")

    if info.exhaustive and store is not None:
        result = _stored_sweep(problem, criterion, store, seed, progress, remote, path)
    else:
        if info.exhaustive and remote is not None:
            objective = remote.grid_objective(problem, criterion)
        elif info.exhaustive:
            objective = local_grid_objective(problem, criterion)
        else:
            objective = make_objective(problem.robot, problem.task, criterion)
        try:
            result = info.run(objective, space, budget=budget, seed=seed, callback=callback, **kwargs)
        except ParameterError as exc:
            raise InputError(problem.source, "method", str(exc)) from None
    path.append(np.array(result.best_base, dtype=float))
    best_ev = problem.evaluate(result.best_base, criterion) if result.feasible else None
    return Run(
        method=info.name,
        label=label or method_label(info.name, criterion),
        criterion=criterion,
        result=result,
        evaluation=best_ev,
        best_path=np.array(path[-max(result.iterations, 1) :]),
    )


def _stored_sweep(
    problem: PlacementProblem,
    criterion: Criterion,
    store: str | Path,
    seed: int | None,
    progress: Progress,
    remote: Remote | None,
    path: list[FloatArray],
) -> SearchResult:
    """The exhaustive search, its cost streamed into ``store`` step by step (a stopped run
    resumes there): the same optimum, cost map, history and best-so-far ``path`` (appended to)
    as the search in memory, ties to the first base in C order; the cost map is a read-only
    memory map of the store's file, of which nothing is resident until it is read."""
    started = time.perf_counter()
    space: SearchSpace = problem.space
    step = sweep_chunk(problem.robot, problem.task)
    content = f"cost of {criterion.kind}, gamma {criterion.gamma!r}"
    disk = SweepStore(store, problem, criterion, ("auto",), step, COST, content)
    # reading ahead from the first step not on disk yet
    done = disk.done
    resume = int(np.argmin(done)) if not done.all() else len(done)
    if remote is not None:
        objective = remote.grid_objective(problem, criterion, resume * step)
    else:
        objective = local_grid_objective(problem, criterion, resume * step)
    history: list[float] = []
    calls = 0
    flat, lowest = -1, float("inf")  # the best so far, the first in C order among equals
    for start in range(0, space.size, step):
        stop = min(start + step, space.size)
        if done[start // step]:
            cost = disk.read(start, stop)["cost"][0]
        else:
            cost = sanitize_costs(objective(space.bases(space.unravel(np.arange(start, stop)))), stop - start)
            disk.write(0, start, {"cost": cost})
            calls += 1
            disk.finish(start, stop)
        best = int(np.argmin(cost))
        if cost[best] < lowest:
            flat, lowest = start + best, float(cost[best])
        history.append(lowest)
        path.append(space.bases(space.unravel(np.int64(flat))) if flat >= 0 else np.full(space.dims, np.nan))
        progress(len(history), -(-space.size // step), f"{stop} evaluations, best {history[-1]:.6g}")
    # the map as a read-only memory map of the store's file: nothing of it is held in memory
    # unless it is read
    cost_map = np.load(disk.folder / "cost.npy", mmap_mode="r")[0].reshape(space.shape)
    return build_result(
        space,
        lowest,
        flat,
        method="grid",
        seed=seed,
        started_s=started,
        history=history,
        trace=np.zeros((0, space.dims)),
        evaluations=space.size,
        objective_calls=calls,
        message=f"all {space.size} grid points evaluated",
        cost_map=cost_map,
    )


def _expected_iterations(name: str, budget: int | None, kwargs: Mapping[str, Any], size: int) -> int:
    """Iterations a run will take, for the progress indicator (0 when unknown)."""
    parameters = METHODS[name].parameters
    if "n_ants" in parameters:
        if "max_iterations" in kwargs:
            return int(kwargs["max_iterations"])
        ants = int(kwargs.get("n_ants", parameters["n_ants"]) or 1)
        return int(budget // ants) if budget is not None else int(parameters["max_iterations"] or 0)
    if METHODS[name].exhaustive:
        return max(1, -(-size // int(kwargs["chunk"])))
    return 0


def method_label(name: str, criterion: Criterion) -> str:
    """How a table names a method's row: ``PACS``, ``PACS-T, gamma=2``, ``DE (energy)``."""
    label = METHODS[name].label if name in METHODS else name
    if criterion.kind == "pacs-t":
        return f"{label}, gamma={criterion.gamma:g}"
    if name == "pacs" and criterion.kind == "index-ed":
        return label
    return f"{label} ({criterion.kind})"
