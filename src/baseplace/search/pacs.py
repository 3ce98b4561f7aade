"""PACS: the paper's ant colony search over discrete base coordinates (Figs. 3 and 4).

PACS and PACS-T are the same algorithm; PACS-T only changes the objective (energy times peak
critic torque to the power gamma), which the caller supplies. The conventions are those of
``docs/conventions.md``: pheromone ``lambda0 = 1 / C0`` on every value, local update (Eq. 9)
after every pick, global update (Eq. 6) on the best-so-far base's values with
``Delta = 1 / C_bs``.
"""

from __future__ import annotations

import functools
import time
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .objective import CachedObjective, Objective
from .result import Callback, ParameterError, SearchResult
from .space import SearchSpace
from .strategy import Strategy, check_budget, drive, make_rng

#: Costs below this fraction of the first feasible cost deposit pheromone as if they were this
#: fraction: a zero cost (possible with signed energies) gives a large, finite pheromone.
COST_FLOOR = 1e-12

#: The paper's parameters (Section 5): MaxIt, n_a, q0, rho, xi (its "chi = 0.1" is xi).
DEFAULTS: dict[str, float] = {
    "max_iterations": 100,
    "n_ants": 5,
    "q0": 0.7,
    "rho": 0.08,
    "xi": 0.1,
}


def move_towards(tau: NDArray[np.float64], j: int, target: float, rate: float) -> None:
    """``tau[j] <- tau[j] + rate (target - tau[j])`` in place: Eq. 6 (``target = 1 / C_bs``,
    ``rate = rho``) and Eq. 9 (``target = tau0``, ``rate = xi``). Written this way, not as
    ``(1 - rate) tau[j] + rate target``, so that a value at the target stays exactly there and
    ties between untouched values stay ties."""
    tau[j] = tau[j] + rate * (target - tau[j])


@functools.cache
def _picks() -> ModuleType:
    """The compiled picks, imported on a run's first pick: numba is not loaded with the table of
    methods (``baseplace --help`` reads the defaults above)."""
    from ..kernels import pheromone

    return pheromone


def local_pheromone_update(tau: NDArray[np.float64], j: int, tau0: float, xi: float) -> NDArray[np.float64]:
    """Eq. 9 on value ``j``: ``tau[j] <- (1 - xi) tau[j] + xi tau0``.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Pheromone of one coordinate's values.
    j : int
        The value just picked.
    tau0 : float
        Initial pheromone ``1 / C0``.
    xi : float
        Local evaporation, ``0 <= xi <= 1``.

    Returns
    -------
    tau : ndarray, shape (n,)
        A new array. Computed as ``tau[j] + xi (tau0 - tau[j])``, algebraically Eq. 9, so a value
        still at ``tau0`` stays exactly ``tau0`` and ties between untouched values stay ties.
    """
    out = np.array(tau, dtype=float)
    move_towards(out, j, tau0, xi)
    return out


def global_pheromone_update(
    tau: NDArray[np.float64], j: int, best_cost: float, rho: float
) -> NDArray[np.float64]:
    """Eq. 6 on the best-so-far value ``j``: ``tau[j] <- (1 - rho) tau[j] + rho / C_bs``.

    Parameters
    ----------
    tau : ndarray, shape (n,)
    j : int
        Index of the best-so-far base's value of this coordinate.
    best_cost : float
        ``C_bs > 0``. The paper prints ``Delta = C_bs``; the Ant Colony System rule it adapts,
        used here, deposits ``1 / C_bs`` (see docs/conventions.md).
    rho : float
        Global evaporation, ``0 <= rho <= 1``.

    Returns
    -------
    tau : ndarray, shape (n,)
        A new array, ``tau[j] + rho (1 / C_bs - tau[j])``.
    """
    out = np.array(tau, dtype=float)
    move_towards(out, j, 1.0 / best_cost, rho)
    return out


def select_value(tau: NDArray[np.float64], q0: float, rng: np.random.Generator) -> int:
    """The pseudorandom proportional rule (Eqs. 7 and 8, alpha = 1).

    With probability ``q0`` the value of largest pheromone (ties broken uniformly at random),
    otherwise a value drawn with probability ``tau[j] / sum(tau)``.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Positive pheromone levels.
    q0 : float
    rng : numpy.random.Generator

    Returns
    -------
    j : int
    """
    picks = _picks()
    if rng.random() < q0:
        first, ties = picks.greatest_values(tau)
        if ties == 0:
            raise ValueError("select_value needs at least one pheromone value and no NaN")
        return int(first) if ties == 1 else int(picks.nth_greatest(tau, int(rng.integers(ties))))
    j = int(picks.roulette(tau, rng.random()))
    if j < 0:
        raise ValueError("select_value needs at least one pheromone value and no NaN")
    return j


class PACS(Strategy):
    """Ask/tell state of one PACS run (see :func:`run`)."""

    def __init__(
        self,
        space: SearchSpace,
        cache: CachedObjective,
        rng: np.random.Generator,
        initial: ArrayLike | None,
        *,
        n_ants: int,
        q0: float,
        rho: float,
        xi: float,
    ):
        if int(n_ants) != n_ants or n_ants < 1:
            raise ParameterError("n_ants", f"n_ants must be a positive integer, got {n_ants}")
        for name, value in (("q0", q0), ("rho", rho), ("xi", xi)):
            if not 0.0 <= value <= 1.0:
                raise ParameterError(name, f"{name} must lie in [0, 1], got {value}")
        self.space, self.cache, self.rng = space, cache, rng
        self.n_ants, self.q0, self.rho, self.xi = int(n_ants), q0, rho, xi
        start = space.centre_indices() if initial is None else space.nearest_indices(initial)
        self.initial_indices = start
        self.initial_base = space.bases(start)
        self.initial_cost = float(cache(start[None, :])[0])
        self.notes: list[str] = []
        self.cost_floor = 0.0
        if np.isfinite(self.initial_cost):
            self._start_from(self.initial_cost)
            self.best_cost = self.initial_cost
            self.best_flat = int(space.ravel(start))
        else:
            base = np.array2string(space.bases(start), precision=4)
            self.notes.append(
                f"the initial base {base} is infeasible: PACS started from the best feasible "
                "base of the first iteration that found one"
            )
            self.tau0 = 1.0  # placeholder; uniform pheromone, reset when a feasible base appears
            self.cost_floor = 1.0
            self.best_cost = np.inf
            self.best_flat = -1
        self.tau = [np.full(n, self.tau0) for n in space.shape]

    @staticmethod
    def _check_cost(cost: float) -> None:
        if cost < 0:
            raise ValueError(f"PACS needs non-negative costs (pheromone is 1/cost), got {cost}")

    def _start_from(self, cost: float) -> None:
        """Set lambda0 = 1 / cost on every value (the start, or the first feasible base)."""
        self._check_cost(cost)
        self.cost_floor = COST_FLOOR * cost if cost > 0 else COST_FLOOR
        self.tau0 = 1.0 / max(cost, self.cost_floor)
        self.tau = [np.full(n, self.tau0) for n in self.space.shape]

    def ask(self) -> NDArray[np.intp]:
        """Build ``n_ants`` tours, applying the local update after every pick; (n_ants, d)."""
        ants = np.empty((self.n_ants, self.space.dims), dtype=np.intp)
        for k in range(self.n_ants):
            for i, tau in enumerate(self.tau):
                j = select_value(tau, self.q0, self.rng)
                move_towards(tau, j, self.tau0, self.xi)  # Eq. 9, in place: the run owns tau
                ants[k, i] = j
        return ants

    def tell(self, indices: NDArray[np.intp], costs: NDArray[np.float64]) -> None:
        """Update the best so far (``min C^k <= C_bs``), then the global pheromone update."""
        k = int(np.argmin(costs))
        cost = float(costs[k])
        if np.isfinite(cost):
            self._check_cost(cost)
            if not np.isfinite(self.best_cost):
                # First feasible base of a run that started infeasible: start over from it.
                self._start_from(cost)
            if cost <= self.best_cost:
                self.best_cost = cost
                self.best_flat = int(self.space.ravel(indices[k]))
        if np.isfinite(self.best_cost):
            best = self.space.unravel(np.int64(self.best_flat))
            deposit_cost = max(self.best_cost, self.cost_floor)
            for tau, j in zip(self.tau, best.tolist(), strict=True):
                move_towards(tau, j, 1.0 / deposit_cost, self.rho)  # Eq. 6, in place

    def best(self) -> tuple[float, int] | None:
        return self.best_cost, self.best_flat

    def status(self) -> str:
        return "; ".join(self.notes)

    def info(self) -> dict[str, Any]:
        return {
            "pheromone": [t.copy() for t in self.tau],
            "tau0": self.tau0,
            "initial_indices": self.initial_indices.copy(),
            "initial_base": self.initial_base.copy(),
            "initial_cost": self.initial_cost,
            "params": {"n_ants": self.n_ants, "q0": self.q0, "rho": self.rho, "xi": self.xi},
        }


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    max_iterations: int | None = None,
    n_ants: int = int(DEFAULTS["n_ants"]),
    q0: float = DEFAULTS["q0"],
    rho: float = DEFAULTS["rho"],
    xi: float = DEFAULTS["xi"],
    method: str = "pacs",
) -> SearchResult:
    """Search for the cheapest base with PACS (the paper's Fig. 3; Fig. 4 with a PACS-T objective).

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``, non-negative, ``inf`` for infeasible. A cost
        below ``COST_FLOOR`` times the first feasible cost (e.g. zero) deposits pheromone as if it
        were that small, so pheromone stays finite.
    space : SearchSpace
    budget : int, optional
        Ant evaluations; ``MaxIt = budget // n_ants`` (default ``MaxIt * n_ants`` with the
        paper's MaxIt of 100). Distinct
        evaluations, including the initial base's, never exceed it: repeats are free, and the
        run stops if the last iteration would need more new points than are left.
    seed : int, optional
        Seed of the run's only generator, ``np.random.default_rng(seed)``.
    callback : callable, optional
        ``callback(intermediate_result)`` after every iteration; True or StopIteration stops.
    initial : array_like, shape (d,), optional
        The human base O ([m], yaw [rad]), snapped to the nearest grid point; the grid's centre
        when None. If it is infeasible, the run starts from the first iteration's best feasible
        ant and says so in the message.
    max_iterations : int, optional
        MaxIt; overrides ``budget // n_ants`` (the budget still caps distinct evaluations).
    n_ants, q0, rho, xi
        n_a, q0, rho and xi of the paper (defaults in :data:`DEFAULTS`: 5, 0.7, 0.08, 0.1).
    method : str
        Name recorded in the result (``"pacs-t"`` for the PACS-T alias).

    Returns
    -------
    SearchResult
        ``trace`` has shape (iterations, n_ants, d); ``info`` holds the final pheromone
        (a list of arrays, one per coordinate), ``tau0``, the initial base and its cost.
    """
    t0 = time.perf_counter()
    budget = check_budget(budget, default=int(DEFAULTS["max_iterations"] * n_ants))
    if max_iterations is None:
        max_iterations = budget // int(n_ants)
        if max_iterations < 1:
            raise ParameterError("budget", f"budget {budget} is smaller than one iteration of {n_ants} ants")
    rng = make_rng(seed)
    cache = CachedObjective(objective, space, budget)
    colony = PACS(space, cache, rng, initial, n_ants=n_ants, q0=q0, rho=rho, xi=xi)
    return drive(
        colony,
        cache,
        method=method,
        seed=seed,
        callback=callback,
        max_iterations=int(max_iterations),
        trace_asked=True,
        start=t0,
    )


def run_pacs_t(objective: Objective, space: SearchSpace, **kwargs: Any) -> SearchResult:
    """PACS under the name ``"pacs-t"``: the caller supplies the PACS-T objective."""
    kwargs.setdefault("method", "pacs-t")
    return run(objective, space, **kwargs)
