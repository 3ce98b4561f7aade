"""Exhaustive search: every grid point, in memory-bounded chunks, with the whole cost map."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike

from .objective import Objective, sanitize_costs
from .result import STOPPED_BY_CALLBACK, Callback, ParameterError, SearchResult, build_result, call_back
from .space import SWEEP_CHUNK, SearchSpace

#: Largest grid the exhaustive search accepts by default.
MAX_POINTS = 5_000_000
#: Largest exhaustive search that the study layer and the command line run without asking
#: (``--max-grid``); about a minute on 2 cores.
DEFAULT_MAX_GRID = 500_000


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = None,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    chunk: int = SWEEP_CHUNK,
    max_points: int = MAX_POINTS,
) -> SearchResult:
    """Evaluate every grid point and return the global optimum and the cost map.

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``, called with ``N <= chunk``.
    space : SearchSpace
    budget : int, optional
        If given, it must cover the whole grid (a ValueError says how many points it has).
    seed : int, optional
        Unused (the search is deterministic); recorded in the result.
    callback : callable, optional
        Called after every chunk with an intermediate result; True or StopIteration stops.
    initial : array_like, optional
        Unused; accepted so that every method takes the same arguments.
    chunk : int
        Bases per objective call.
    max_points : int
        Refuse grids with more points than this.

    Returns
    -------
    SearchResult
        ``cost_map`` has shape ``space.shape`` (NaN where a stopped run did not evaluate; in an
        intermediate result given to ``callback``, a read-only view that the search goes on
        filling); ties go to the first point in C order; ``trace`` is empty, shape (0, d).
    """
    del initial
    t0 = time.perf_counter()
    if space.size > max_points:
        raise ParameterError(
            "max_points",
            f"the grid has {space.size} points, more than max_points={max_points}; "
            "coarsen it or raise max_points",
        )
    if budget is not None and budget < space.size:
        raise ParameterError(
            "budget",
            f"the exhaustive search needs {space.size} evaluations, more than the budget of "
            f"{budget}; pass budget=None",
        )
    flat_costs = np.full(space.size, np.nan)
    history: list[float] = []
    done = 0
    calls = 0
    best_cost, best_flat = np.inf, -1
    stopped = False

    def result(message: str, success: bool | None = None, final: bool = True) -> SearchResult:
        # an intermediate result's map is a read-only view that the search goes on filling: a
        # copy at every callback cost the square of the number of chunks
        cost_map = flat_costs.reshape(space.shape)
        if not final:
            cost_map = cost_map.view()
            cost_map.flags.writeable = False
        return build_result(
            space,
            best_cost,
            best_flat,
            method="grid",
            seed=seed,
            started_s=t0,
            history=history,
            trace=np.zeros((0, space.dims)),
            evaluations=done,
            objective_calls=calls,
            message=message,
            success=success,
            cost_map=cost_map,
        )

    for indices in space.all_indices(chunk):
        costs = sanitize_costs(objective(space.bases(indices)), len(indices))
        calls += 1
        flat_costs[done : done + len(indices)] = costs
        k = int(np.argmin(costs))
        if costs[k] < best_cost:
            best_cost, best_flat = float(costs[k]), done + k
        done += len(indices)
        history.append(best_cost)
        if call_back(callback, lambda: result("running", False, final=False)):
            stopped = done < space.size
            break
    if stopped:
        return result(f"{STOPPED_BY_CALLBACK} after {done} of {space.size} points", False)
    return result(f"all {space.size} grid points evaluated")
