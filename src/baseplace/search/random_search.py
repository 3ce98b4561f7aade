"""Uniform random search over grid points, never spending budget on a repeat."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .objective import CachedObjective, Objective
from .result import Callback, ParameterError, SearchResult
from .space import SearchSpace
from .strategy import Strategy, check_budget, drive, make_rng


class RandomSearch(Strategy):
    """Ask/tell state: a seeded sample of distinct grid points, handed out in batches."""

    def __init__(
        self,
        space: SearchSpace,
        rng: np.random.Generator,
        n_points: int,
        batch: int,
        initial: ArrayLike | None = None,
    ):
        if batch < 1:
            raise ParameterError("batch", f"batch must be positive, got {batch}")
        self.space, self.batch = space, int(batch)
        n = min(int(n_points), space.size)
        order = rng.choice(space.size, size=n, replace=False).astype(np.int64)
        if initial is not None:
            first = int(space.ravel(space.nearest_indices(initial)))
            order = np.concatenate(([first], order[order != first]))[:n]
        self.order = order
        self.next = 0

    def ask(self) -> NDArray[np.intp]:
        flat = self.order[self.next : self.next + self.batch]
        self.next += flat.size
        return self.space.unravel(flat).reshape(-1, self.space.dims)


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    batch: int = 10,
) -> SearchResult:
    """Evaluate ``budget`` distinct grid points drawn uniformly without replacement.

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``.
    space : SearchSpace
    budget : int, optional
        Distinct evaluations (default :data:`~.strategy.DEFAULT_BUDGET`); at most ``space.size``.
    seed : int, optional
        Seed of ``np.random.default_rng``.
    callback : callable, optional
        Called after every batch with an intermediate result; True or StopIteration stops.
    initial : array_like, shape (d,), optional
        If given, its nearest grid point is evaluated first (as PACS does).
    batch : int
        Points per objective call (one iteration).

    Returns
    -------
    SearchResult
        ``trace`` holds the evaluated bases in order, shape (evaluations, d).
    """
    t0 = time.perf_counter()
    budget = check_budget(budget)
    rng = make_rng(seed)
    cache = CachedObjective(objective, space, budget)
    strategy = RandomSearch(space, rng, budget, batch, initial)
    return drive(
        strategy,
        cache,
        method="random",
        seed=seed,
        callback=callback,
        max_iterations=-(-budget // int(batch)) + 1,
        start=t0,
    )
