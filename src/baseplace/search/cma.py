"""CMA-ES baseline (the ``cmaes`` package) on continuous grid-index coordinates, rounded."""

from __future__ import annotations

import time

import numpy as np
from cmaes import CMA
from numpy.typing import ArrayLike, NDArray

from .continuous import free_dimensions, index_bounds, penalised, to_indices
from .objective import CachedObjective, Objective
from .result import Callback, SearchResult
from .space import SearchSpace
from .strategy import Strategy, check_budget, drive, make_rng


class CMASearch(Strategy):
    """Ask/tell state: CMA-ES with restarts from a random mean when it stops or stalls."""

    def __init__(
        self,
        space: SearchSpace,
        cache: CachedObjective,
        rng: np.random.Generator,
        initial: ArrayLike | None,
        sigma0: float,
        population_size: int | None,
        patience: int,
    ):
        self.space, self.cache, self.rng = space, cache, rng
        self.free = free_dimensions(space)
        self.sigma0, self.population_size, self.patience = sigma0, population_size, patience
        self.bounds = index_bounds(space, self.free)
        start = space.centre_indices() if initial is None else space.nearest_indices(initial)
        self.restarts = 0
        self.stalled = 0
        self.single_done = False
        self._xs: list[NDArray[np.float64]] = []
        self._evaluations_before = 0
        if self.free:
            self.cma = self._new(start[self.free].astype(float))

    def _new(self, mean: NDArray[np.float64]) -> CMA:
        sigma = self.sigma0 * float(np.max(self.bounds[:, 1] - self.bounds[:, 0]))
        return CMA(
            mean=mean,
            sigma=sigma,
            bounds=self.bounds,
            seed=int(self.rng.integers(2**31 - 1)),
            population_size=self.population_size,
        )

    def ask(self) -> NDArray[np.intp]:
        if not self.free:  # a single grid point
            if self.single_done:
                return np.zeros((0, self.space.dims), dtype=np.intp)
            self.single_done = True
            return np.zeros((1, self.space.dims), dtype=np.intp)
        self._evaluations_before = self.cache.evaluations
        self._xs = [self.cma.ask() for _ in range(self.cma.population_size)]
        return to_indices(np.array(self._xs), self.space, self.free)

    def tell(self, indices: NDArray[np.intp], costs: NDArray[np.float64]) -> None:
        if not self.free:
            return
        before = self._evaluations_before
        values = penalised(costs)
        self.cma.tell(list(zip(self._xs, values.tolist(), strict=True)))
        self.stalled = self.stalled + 1 if self.cache.evaluations == before else 0
        if self.cma.should_stop() or self.stalled >= self.patience:
            mean = self.rng.uniform(self.bounds[:, 0], self.bounds[:, 1])
            self.cma = self._new(mean)
            self.restarts += 1
            self.stalled = 0

    def status(self) -> str:
        return f"{self.restarts} restarts" if self.restarts else ""


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    sigma0: float = 0.25,
    population_size: int | None = None,
    patience: int = 10,
    max_generations: int | None = None,
) -> SearchResult:
    """CMA-ES on grid-index coordinates, each sample rounded to the nearest grid point.

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``.
    space : SearchSpace
    budget : int, optional
        Distinct evaluations (default :data:`~.strategy.DEFAULT_BUDGET`); repeats of a rounded point are free.
    seed : int, optional
        Seeds ``np.random.default_rng``, which seeds every CMA-ES (re)start.
    callback : callable, optional
        Called after every generation; True or StopIteration stops.
    initial : array_like, shape (d,), optional
        Mean of the first start; the grid's centre when None.
    sigma0 : float
        Initial step size as a fraction of the widest index range.
    population_size : int, optional
        The ``cmaes`` default (4 + 3 ln n) when None.
    patience : int
        Restart after this many generations that found no new grid point.
    max_generations : int, optional
        Hard stop; ``20 * budget`` when None.

    Returns
    -------
    SearchResult
        ``trace`` holds the evaluated bases in order, shape (evaluations, d).
    """
    t0 = time.perf_counter()
    budget = check_budget(budget)
    rng = make_rng(seed)
    cache = CachedObjective(objective, space, budget)
    strategy = CMASearch(space, cache, rng, initial, sigma0, population_size, patience)
    return drive(
        strategy,
        cache,
        method="cmaes",
        seed=seed,
        callback=callback,
        max_iterations=20 * budget if max_generations is None else max_generations,
        start=t0,
    )
