"""The ask/tell strategy base and the one driver loop that owns budget, callback, history and result.

A strategy (PACS, random, CMA-ES) subclasses :class:`Strategy` and writes :meth:`~Strategy.ask`
and whatever else it does differently; :func:`drive` runs it. A strategy that cannot be cut
into ask/tell (scipy's differential evolution drives itself) still builds its result with
:func:`~baseplace.search.result.build_result`.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .objective import CachedObjective
from .result import STOPPED_BY_CALLBACK, Callback, ParameterError, SearchResult, build_result, call_back

#: Distinct evaluations of a search that is given no budget.
DEFAULT_BUDGET = 500

#: ``auto``'s distinct evaluations given no budget: on a plane (at most 2 free coordinates) and
#: in a volume (3 or more). In the benchmark's million-base volumes (benchmarks/bench_search.py,
#: 61 tasks x 10 seeds) 2,000 leave one run in five above the optimum, some by 5-76%; 10,000,
#: 1% of such a space and about 2 s of this machine, leave 8 of 610, all in two thin valleys.
AUTO_DEFAULT_BUDGETS = {2: 500, 3: 10_000}

#: Consecutive iterations that evaluate no new base after which a run ends: its best can change
#: only through a new base, so a run that keeps asking for known ones (a converged colony on a
#: small space, a budget far above the space) has nothing left to find. Far above what a run
#: with the paper's settings ever sees, so it changes no result of theirs.
STALL_ITERATIONS = 1000


def make_rng(seed: int | None) -> np.random.Generator:
    """The run's only generator: ``np.random.default_rng(seed)``."""
    if isinstance(seed, np.random.Generator):
        raise TypeError("pass an int seed (or None), not a Generator: results record the seed")
    return np.random.default_rng(seed)


def check_budget(budget: int | None, default: int = DEFAULT_BUDGET) -> int:
    """A positive integer budget of distinct evaluations (``default`` when None)."""
    if budget is None:
        return default
    if int(budget) != budget or budget < 1:
        raise ParameterError("budget", f"budget must be a positive integer, got {budget}")
    return int(budget)


class Strategy(ABC):
    """A search that :func:`drive` runs by asking for grid points and telling their costs.

    Only :meth:`ask` is required; the other hooks default to a strategy that learns nothing from
    the costs, keeps no best of its own and has nothing to report.
    """

    @abstractmethod
    def ask(self) -> NDArray[np.intp]:
        """Indices (n, d) to evaluate next; an empty array ends the run."""

    def tell(self, indices: NDArray[np.intp], costs: NDArray[np.float64]) -> None:  # noqa: B027
        """Costs (n,) of the indices just asked for (``inf`` for infeasible or unevaluated)."""

    def best(self) -> tuple[float, int] | None:
        """The strategy's own best-so-far (cost, flat index), or None to use the cache's."""
        return None

    def status(self) -> str:
        """A note for the result message ("" when nothing to say)."""
        return ""

    def info(self) -> dict[str, Any]:
        """Method-specific details for :attr:`SearchResult.info`."""
        return {}


class _Batches:
    """An append-only stack of equally shaped batches (n, d), grown by doubling.

    :meth:`stacked` is a read-only view, not a copy: rows once written never change, and a
    buffer outgrown is never written again, so an intermediate result's trace stays valid while
    the run goes on (a copy at every step made the trace's cost grow with the square of the
    iterations).
    """

    def __init__(self, dims: int) -> None:
        self._buffer = np.zeros((0, 0, dims))
        self.count = 0

    def append(self, batch: NDArray[np.float64]) -> None:
        if self.count == 0:
            self._buffer = np.empty((16, *batch.shape))
        elif batch.shape != self._buffer.shape[1:]:
            raise ValueError(f"a batch of shape {batch.shape} after {self._buffer.shape[1:]}")
        elif self.count == len(self._buffer):
            grown = np.empty((2 * self.count, *self._buffer.shape[1:]))
            grown[: self.count] = self._buffer
            self._buffer = grown
        self._buffer[self.count] = batch
        self.count += 1

    def stacked(self) -> NDArray[np.float64]:
        view = self._buffer[: self.count]
        view.flags.writeable = False
        return view


def drive(
    strategy: Strategy,
    cache: CachedObjective,
    *,
    method: str,
    seed: int | None,
    callback: Callback | None,
    max_iterations: int,
    trace_asked: bool = False,
    start: float | None = None,
) -> SearchResult:
    """Run an ask/tell strategy until it ends, the budget is spent, every base of the space is
    evaluated, :data:`STALL_ITERATIONS` iterations in a row find no new base, or the callback
    stops it (so the run time is bounded by the space, whatever the budget or ``max_iterations``).

    Parameters
    ----------
    strategy : Strategy
    cache : CachedObjective
        Owns the budget and counts distinct evaluations.
    method : str
        Name recorded in the result.
    seed : int or None
        Recorded in the result.
    callback : callable, optional
        Called after every iteration with an intermediate :class:`SearchResult`.
    max_iterations : int
        Upper bound on ask/tell rounds.
    trace_asked : bool
        Record every asked batch as the trace, shape (iterations, n, d) (PACS); otherwise the
        trace is the distinct evaluated bases in order.
    start : float, optional
        ``time.perf_counter()`` at the start of the run (includes set-up work).
    """
    t0 = time.perf_counter() if start is None else start
    space = cache.space
    history: list[float] = []
    asked = _Batches(space.dims)

    def current(message: str, success: bool | None = None) -> SearchResult:
        own = strategy.best()
        cost, flat = own if own is not None else (cache.best_cost, cache.best_flat)
        if trace_asked:
            trace = asked.stacked()
        else:
            trace = space.bases(cache.evaluated_indices())
        return build_result(
            space,
            cost,
            flat,
            method=method,
            seed=seed,
            started_s=t0,
            history=history,
            trace=trace,
            evaluations=cache.evaluations,
            objective_calls=cache.calls,
            message=message,
            notes=strategy.status(),
            success=success,
            info=strategy.info(),
        )

    spent = f"budget of {cache.budget} distinct evaluations spent"
    stalled = 0
    for _ in range(max_iterations):
        if cache.complete:
            return current(f"every base of the space ({space.size}) evaluated")
        if stalled >= STALL_ITERATIONS:
            return current(f"{STALL_ITERATIONS} iterations in a row found no new base")
        indices = strategy.ask()
        if len(indices) == 0:
            return current(spent if cache.remaining == 0 else "the strategy has nothing left to try")
        before = cache.evaluations
        costs = cache(indices)
        stalled = stalled + 1 if cache.evaluations == before else 0
        strategy.tell(indices, costs)
        own = strategy.best()
        history.append(own[0] if own is not None else cache.best_cost)
        if trace_asked:
            asked.append(space.bases(indices))
        stop = call_back(callback, lambda: current("running", success=False))
        if cache.exhausted:  # the run is over anyway: a stop request changes nothing
            return current(spent)
        if stop:
            return current(STOPPED_BY_CALLBACK, success=False)
    return current(f"{max_iterations} iterations done")
