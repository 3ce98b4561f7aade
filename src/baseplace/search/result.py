"""What a search returns, built in one place for every strategy, and how it reports progress."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .space import SearchSpace

#: ``callback(intermediate_result)``; returning True (or raising StopIteration) stops the run.
Callback = Callable[["SearchResult"], Any]

STOPPED_BY_CALLBACK = "stopped by the callback"
NOTHING_FEASIBLE = "no feasible base was found"

#: How sure a result is of being the optimum of the grid: every base evaluated, or nothing shown.
EXACT = "exact (exhaustive)"
NOT_CONFIRMED = "not confirmed"


class ParameterError(ValueError):
    """A search parameter out of its range (``parameter`` names it, e.g. ``"budget"``): the
    caller's input, not a fault of the search."""

    def __init__(self, parameter: str, message: str):
        self.parameter = parameter
        super().__init__(message)


@dataclass(frozen=True, eq=False)
class SearchResult:
    """What a search found and what it cost.

    Attributes
    ----------
    best_base : ndarray, shape (d,)
        Best base found ([m], yaw [rad]); NaN when no feasible base was found.
    best_indices : ndarray of int, shape (d,)
        Its grid indices; -1 when no feasible base was found.
    best_cost : float
        Its cost; ``inf`` when none was feasible.
    evaluations : int
        Distinct grid points evaluated (the budget's unit).
    wall_s : float
        Wall-clock time of the run [s].
    history : ndarray, shape (iterations,)
        Best-so-far cost after each iteration.
    trace : ndarray, shape (iterations, n_ants, d) for PACS, (evaluations, d) otherwise
        PACS: every ant's base per iteration. Other methods: the distinct bases evaluated, in
        order (empty for the exhaustive search, whose order is the cost map's C order).
    method : str
    message : str
    success : bool
        True when a feasible base was found and the run was not cut short by the callback.
    seed : int or None
        The seed given to ``np.random.default_rng``.
    iterations : int
    objective_calls : int
        Batched calls made to the objective.
    cost_map : ndarray, shape space.shape, optional
        Exhaustive search only: every grid point's cost (NaN where not evaluated).
    info : dict
        Method-specific details (e.g. PACS's final pheromones, the parameters used).
    certificate : str
        How the best base is known to be the grid's optimum: :data:`EXACT` when every base was
        evaluated, a local-optimality statement from ``auto`` (``"local optimum within 2 grid
        steps; two independent searches agree"``), otherwise :data:`NOT_CONFIRMED`.
    """

    best_base: NDArray[np.float64]
    best_indices: NDArray[np.intp]
    best_cost: float
    evaluations: int
    wall_s: float
    history: NDArray[np.float64]
    trace: NDArray[np.float64]
    method: str
    message: str
    success: bool
    seed: int | None
    iterations: int = 0
    objective_calls: int = 0
    cost_map: NDArray[np.float64] | None = None
    info: dict[str, Any] = field(default_factory=dict)
    certificate: str = NOT_CONFIRMED

    @property
    def feasible(self) -> bool:
        """Whether a feasible base was found."""
        return bool(np.isfinite(self.best_cost))


def build_result(
    space: SearchSpace,
    best_cost: float,
    best_flat: int,
    *,
    method: str,
    seed: int | None,
    started_s: float,
    history: list[float],
    trace: NDArray[np.float64],
    evaluations: int,
    objective_calls: int,
    message: str,
    notes: str = "",
    success: bool | None = None,
    info: dict[str, Any] | None = None,
    cost_map: NDArray[np.float64] | None = None,
    certificate: str | None = None,
) -> SearchResult:
    """The one way a :class:`SearchResult` is made, by every strategy.

    Parameters
    ----------
    space : SearchSpace
    best_cost : float
        ``inf`` when nothing feasible was found.
    best_flat : int
        Flat (C-order) grid index of the best base; -1 when none.
    method, seed
        Recorded as given.
    started_s : float
        ``time.perf_counter()`` at the start of the run.
    history : list of float
        Best-so-far cost after each iteration.
    trace : ndarray
        See :attr:`SearchResult.trace`.
    evaluations, objective_calls : int
    message : str
        Why the run ended; ``notes`` (the strategy's own) and, when nothing feasible was found,
        :data:`NOTHING_FEASIBLE` are appended.
    success : bool, optional
        Whether a feasible base was found, unless given (False for a run cut short).
    info : dict, optional
    cost_map : ndarray, shape space.shape, optional
    certificate : str, optional
        See :attr:`SearchResult.certificate`; by default :data:`EXACT` when ``evaluations``
        covers the space, else :data:`NOT_CONFIRMED`.
    """
    found = bool(np.isfinite(best_cost)) and best_flat >= 0
    if found:
        best_indices = space.unravel(np.int64(best_flat))
        best_base = space.bases(best_indices)
    else:
        best_indices = np.full(space.dims, -1, dtype=np.intp)
        best_base = np.full(space.dims, np.nan)
    text = "; ".join(filter(None, [message, notes, "" if found else NOTHING_FEASIBLE]))
    return SearchResult(
        best_base=best_base,
        best_indices=best_indices,
        best_cost=float(best_cost) if found else float(np.inf),
        evaluations=evaluations,
        wall_s=time.perf_counter() - started_s,
        history=np.array(history, dtype=float),
        trace=trace,
        method=method,
        message=text,
        success=found if success is None else success,
        seed=seed,
        iterations=len(history),
        objective_calls=objective_calls,
        cost_map=cost_map,
        info={} if info is None else info,
        certificate=certificate or (EXACT if evaluations >= space.size else NOT_CONFIRMED),
    )


def call_back(callback: Callback | None, intermediate: Callable[[], SearchResult]) -> bool:
    """Run the user's callback on a lazily built intermediate result; True means stop."""
    if callback is None:
        return False
    try:
        return bool(callback(intermediate()))
    except StopIteration:
        return True
