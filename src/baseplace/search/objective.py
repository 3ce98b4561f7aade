"""What every search evaluates: a batched objective, behind a cache that owns the budget.

An *objective* is a batched callable ``objective(bases) -> costs`` with ``bases`` of shape
(N, d) in the space's coordinates and ``costs`` of shape (N,); lower is better, ``+inf`` marks an
infeasible base and NaN is read as ``+inf``. A search never treats inf or NaN as good.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .result import ParameterError
from .space import SearchSpace

Objective = Callable[[NDArray[np.float64]], ArrayLike]


def sanitize_costs(costs: ArrayLike, n: int) -> NDArray[np.float64]:
    """Check an objective's answer and read NaN as infeasible.

    Parameters
    ----------
    costs : array_like, shape (n,)
    n : int
        Number of bases the objective was asked about.

    Returns
    -------
    costs : ndarray, shape (n,)
        A float copy with NaN replaced by ``+inf``.
    """
    arr = np.array(costs, dtype=float).reshape(-1)
    if arr.shape != (n,):
        raise ValueError(f"objective returned {arr.shape[0]} costs for {n} bases")
    arr[np.isnan(arr)] = np.inf
    if np.any(arr == -np.inf):
        raise ValueError("objective returned -inf: costs must be finite or +inf (infeasible)")
    return arr


class CachedObjective:
    """An objective over grid indices that evaluates each distinct grid point at most once.

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``.
    space : SearchSpace
    budget : int, optional
        Largest number of distinct grid points to evaluate; unlimited when None. A budget larger
        than the space is the space's size: no base is evaluated twice.

    Attributes
    ----------
    evaluations : int
        Distinct grid points evaluated so far (repeats are answered from the cache).
    calls : int
        Batched calls made to ``objective``.
    exhausted : bool
        True once a request asked for more new points than the budget had left (spending the
        budget exactly does not set it: repeats stay free).
    """

    def __init__(self, objective: Objective, space: SearchSpace, budget: int | None = None):
        if budget is not None and budget < 1:
            raise ParameterError("budget", f"budget must be a positive number of evaluations, got {budget}")
        self.objective = objective
        self.space = space
        self.budget = None if budget is None else min(int(budget), space.size)
        self.evaluations = 0
        self.calls = 0
        self.exhausted = False
        self._costs: dict[int, float] = {}
        self._order: list[int] = []
        self.best_cost = np.inf
        self.best_flat = -1

    @property
    def remaining(self) -> int | None:
        """Distinct evaluations left, or None when unlimited."""
        return None if self.budget is None else self.budget - self.evaluations

    @property
    def complete(self) -> bool:
        """Every base of the space has been evaluated: nothing new can be found."""
        return self.evaluations >= self.space.size

    def __contains__(self, flat: int) -> bool:
        return int(flat) in self._costs

    def __call__(self, indices: ArrayLike) -> NDArray[np.float64]:
        """Costs of grid points.

        Parameters
        ----------
        indices : array_like of int, shape (N, d)

        Returns
        -------
        costs : ndarray, shape (N,)
            Cached or newly evaluated costs. New points beyond the budget are not evaluated:
            they get ``+inf`` and :attr:`exhausted` becomes True.
        """
        idx = self.space.check_indices(np.atleast_2d(indices))
        flat = self.space.ravel(idx)
        new: list[int] = []
        seen: set[int] = set()
        for f in flat.tolist():
            if f not in self._costs and f not in seen:
                seen.add(f)
                new.append(f)
        remaining = self.remaining
        if remaining is not None and len(new) > remaining:
            new = new[:remaining]
            self.exhausted = True
        if new:
            bases = self.space.bases(self.space.unravel(np.array(new, dtype=np.int64)))
            costs = sanitize_costs(self.objective(bases), len(new))
            self.calls += 1
            self.evaluations += len(new)
            for f, c in zip(new, costs.tolist(), strict=True):
                self._costs[f] = c
                self._order.append(f)
                if c < self.best_cost:
                    self.best_cost, self.best_flat = c, f
        return np.array([self._costs.get(f, np.inf) for f in flat.tolist()])

    def set_budget(self, budget: int | None) -> None:
        """Change the budget (None: unlimited); a budget above the evaluations made clears
        :attr:`exhausted`."""
        self.budget = None if budget is None else min(int(budget), self.space.size)
        self.exhausted = self.budget is not None and self.evaluations >= self.budget and self.exhausted

    def cost_map(self) -> NDArray[np.float64]:
        """Costs (space.size,) in flat (C) order: NaN where not evaluated."""
        costs = np.full(self.space.size, np.nan)
        if self._order:
            costs[np.array(self._order, dtype=np.int64)] = [self._costs[f] for f in self._order]
        return costs

    def evaluated_indices(self) -> NDArray[np.intp]:
        """Indices (evaluations, d) of the distinct points evaluated, in evaluation order."""
        if not self._order:
            return np.zeros((0, self.space.dims), dtype=np.intp)
        return self.space.unravel(np.array(self._order, dtype=np.int64))
