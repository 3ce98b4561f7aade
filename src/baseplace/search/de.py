"""Differential evolution baseline (scipy) on continuous grid-index coordinates, rounded."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import differential_evolution

from .continuous import free_dimensions, index_bounds, penalised, to_indices
from .objective import CachedObjective, Objective
from .result import STOPPED_BY_CALLBACK, Callback, SearchResult, build_result, call_back
from .space import SearchSpace
from .strategy import STALL_ITERATIONS, check_budget, make_rng


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    popsize: int = 10,
    mutation: float | tuple[float, float] = (0.5, 1.0),
    recombination: float = 0.7,
    strategy: str = "best1bin",
    tol: float = 0.01,
    max_restarts: int = 20,
) -> SearchResult:
    """scipy's ``differential_evolution`` on grid indices, restarted until the budget is spent.

    Every trial vector is rounded to the nearest grid point; the population is evaluated in
    one vectorised call through the cache, so repeats are free. Polishing is off (it is a
    gradient method). When a run converges with budget left, a new run starts (at most
    ``max_restarts`` times, or until a run finds nothing new).

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``.
    space : SearchSpace
    budget : int, optional
        Distinct evaluations (default :data:`~.strategy.DEFAULT_BUDGET`).
    seed : int, optional
        Seeds ``np.random.default_rng``, passed to scipy as ``rng``.
    callback : callable, optional
        Called after every generation; True or StopIteration stops.
    initial : array_like, shape (d,), optional
        Put into the first population (scipy's ``x0``).
    popsize, mutation, recombination, strategy, tol
        As in scipy (``popsize`` is a multiplier of the number of free dimensions).
    max_restarts : int

    Returns
    -------
    SearchResult
        ``trace`` holds the evaluated bases in order, shape (evaluations, d).
    """
    t0 = time.perf_counter()
    budget = check_budget(budget)
    rng = make_rng(seed)
    cache = CachedObjective(objective, space, budget)
    free = free_dimensions(space)
    history: list[float] = []
    state: dict[str, Any] = {"stopped": False, "runs": 0, "stalled": 0, "seen": 0}

    def current(message: str, success: bool | None = None) -> SearchResult:
        return build_result(
            space,
            cache.best_cost,
            cache.best_flat,
            method="de",
            seed=seed,
            started_s=t0,
            history=history,
            trace=space.bases(cache.evaluated_indices()),
            evaluations=cache.evaluations,
            objective_calls=cache.calls,
            message=message,
            success=success,
            info={"runs": state["runs"]},
        )

    if not free:
        cache(np.zeros((1, space.dims), dtype=np.intp))
        history.append(cache.best_cost)
        return current("a single grid point")

    def cost(x: NDArray[np.float64]) -> NDArray[np.float64]:
        pts = to_indices(np.atleast_2d(x.T), space, free)  # x has shape (n_free, S)
        return penalised(cache(pts))

    def de_callback(intermediate_result: Any) -> bool:
        history.append(cache.best_cost)
        stop = call_back(callback, lambda: current("running", False))
        state["stalled"] = state["stalled"] + 1 if cache.evaluations == state["seen"] else 0
        state["seen"] = cache.evaluations
        if cache.exhausted or cache.complete or state["stalled"] >= STALL_ITERATIONS:
            return True  # the run is over anyway (nothing new to find): a stop request changes nothing
        state["stopped"] = stop
        return stop

    bounds = [tuple(b) for b in index_bounds(space, free)]
    x0 = None if initial is None else space.nearest_indices(initial)[free].astype(float)
    while not (cache.exhausted or state["stopped"]) and state["runs"] <= max_restarts:
        before = cache.evaluations
        differential_evolution(
            cost,
            bounds,
            strategy=strategy,
            maxiter=cache.budget,
            popsize=popsize,
            tol=tol,
            mutation=mutation,
            recombination=recombination,
            rng=rng,
            callback=de_callback,
            polish=False,
            init="latinhypercube",
            updating="deferred",
            vectorized=True,
            x0=x0 if state["runs"] == 0 else None,
        )
        state["runs"] += 1
        if cache.evaluations == before or cache.remaining == 0 or state["stalled"] >= STALL_ITERATIONS:
            break
    if state["stopped"]:
        return current(STOPPED_BY_CALLBACK, False)
    if cache.complete:
        return current(f"every base of the space ({space.size}) evaluated")
    if cache.exhausted or cache.remaining == 0:
        return current(f"budget of {cache.budget} distinct evaluations spent")
    return current(f"{state['runs']} differential evolution runs converged")
