"""Coarse-to-fine: a coarse lattice over the whole grid, then local searches from its best points.

1. The lattice: every ``s``-th value of each position axis from a random offset, and every yaw,
   with the smallest stride ``s`` that keeps it within ``lattice_share`` of the budget.
2. Its feasible points by cost are the starts; a start within ``s`` grid steps (Chebyshev, on
   the position axes) of an earlier start is skipped, so that the starts cover distinct basins.
3. :data:`RACE` starts at a time are raced (:func:`~.local.race`: pattern steps at ``+-h``, ``h``
   from ``s // 2`` halving to 1, the costlier half dropped after every round); the two left go on
   with :func:`~.local.descend`: the pattern search to its end, a ring polish, and valley steps
   along the principal axis of the cheapest nearby bases (the optima of these tasks lie in narrow
   diagonal valleys, which axis moves miss). The dropped starts wait their turn again.
4. With budget left after every start, a new lattice at half the stride and new offsets.

Starts the caller knows of (``hints``: bases worth searching from, such as the bases beneath
each target) go first: the :data:`HINTS` cheapest of them, more than a stride apart, are each
pattern-searched to its end, then join the race at the front of the queue. A narrow basin,
which the lattice's points around it hide behind a ring of dearer bases, is then not left to
chance.

Every random choice (the offsets) comes from the run's generator; the same seed gives the same
result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .local import IntArray, Prober, Spent, Walker, descend, pattern_search, race, within_steps
from .objective import CachedObjective, Objective
from .result import STOPPED_BY_CALLBACK, Callback, ParameterError, SearchResult, build_result, call_back
from .space import SearchSpace
from .strategy import check_budget, make_rng

#: Share of the budget the first lattice may take.
LATTICE_SHARE = 0.2

#: Starts raced side by side (:func:`~.local.race`) before the two best are searched to the end.
RACE = 8

#: Largest number of the caller's starts (``hints``) searched before the lattice's.
HINTS = 3


def lattice_stride(space: SearchSpace, position_axes: list[int], points: float) -> int:
    """The smallest integer stride whose lattice over the position axes (every yaw) has at most
    ``points`` points (the largest axis length when even one point per axis is more)."""
    shape = np.array(space.shape)
    others = int(np.prod([n for i, n in enumerate(space.shape) if i not in position_axes]))
    longest = int(shape[position_axes].max()) if position_axes else 1
    for stride in range(1, longest + 1):
        count = others * int(np.prod([-(-shape[i] // stride) for i in position_axes]))
        if count <= points:
            return stride
    return max(longest, 1)


def lattice(space: SearchSpace, position_axes: list[int], stride: int, rng: np.random.Generator) -> IntArray:
    """Grid indices (m, d) of a lattice: every ``stride``-th value from a random offset on each
    position axis, every value of the other axes, in C order."""
    axes = []
    for i, n in enumerate(space.shape):
        if i in position_axes:
            offset = int(rng.integers(0, min(stride, n)))
            axes.append(np.arange(offset, n, stride))
        else:
            axes.append(np.arange(n))
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.reshape(-1) for m in mesh], axis=1).astype(np.intp)


def starts(
    probe: Prober, points: IntArray, costs: NDArray[np.float64], spacing: int, taken: list[IntArray]
) -> list[tuple[IntArray, float]]:
    """Feasible lattice points by cost (ties in lattice order), each more than ``spacing`` grid
    steps from every earlier start and from every point in ``taken`` (local optima reached)."""
    chosen: list[tuple[IntArray, float]] = []
    for k in np.argsort(costs, kind="stable"):
        if not np.isfinite(costs[k]):
            break
        point = points[k]
        if _near(probe, point, [c[0] for c in chosen] + taken, spacing):
            continue
        chosen.append((point, float(costs[k])))
    return chosen


@dataclass(frozen=True)
class Lattice:
    """An evaluated lattice: its ``stride``, ``points`` (m, d) and ``costs`` (m,), and the rate
    [bases/s] of the faster of the two batches its points after the first went in (inf when it
    was too small to time; NaN for a lattice that was not timed)."""

    stride: int
    points: IntArray
    costs: NDArray[np.float64]
    rate_bases_per_s: float


def first_lattice(probe: Prober, rng: np.random.Generator, lattice_share: float = LATTICE_SHARE) -> Lattice:
    """Evaluate the first lattice for the cache's budget left. Its first point goes alone and
    the rest in two halves; the rate is the faster half's, so that loading the compiled kernels
    (on the first calls of each kind) is not counted."""
    cache = probe.cache
    left = cache.remaining
    budget = probe.space.size if left is None else left
    stride = lattice_stride(probe.space, probe.position_axes, lattice_share * budget)
    points = lattice(probe.space, probe.position_axes, stride, rng)
    parts = [points[:1], *np.array_split(points[1:], 2)] if len(points) > 2 else [points]
    costs, rates = [], []
    for part in parts:
        started = time.perf_counter()
        costs.append(probe.costs(part))
        seconds = time.perf_counter() - started
        if len(part) > 1 and seconds > 0:
            rates.append(len(part) / seconds)
    return Lattice(stride, points, np.concatenate(costs), max(rates, default=float("inf")))


def search(
    probe: Prober,
    rng: np.random.Generator,
    done: dict[str, Any],
    lattice_share: float = LATTICE_SHARE,
    first: Lattice | None = None,
    hints: IntArray | None = None,
) -> None:
    """Run coarse-to-fine through ``probe`` until it raises :class:`~.local.Spent` or the finest
    lattice (stride 1: the whole grid) is done, recording in ``done`` (for ``info``) the lattice
    strides, the number of starts and the local optima reached (flat indices). ``first``: the
    first lattice, already evaluated; ``hints``: grid indices (k, d) of the caller's starts."""
    done.update(strides=[], starts=0, optima=[])
    taken: list[IntArray] = []
    current = first or first_lattice(probe, rng, lattice_share)
    searched = search_hints(probe, hints, current.stride) if hints is not None and len(hints) else []
    while True:
        done["strides"].append(current.stride)
        step = max(current.stride // 2, 1)
        lattice_starts = starts(probe, current.points, current.costs, current.stride, taken)
        # lattice starts within a stride of a hint's walker are in a basin already searched
        hint_points = [w.point for w in searched]
        queue = [*searched] + [
            Walker(p, c, step) for p, c in lattice_starts if not _near(probe, p, hint_points, current.stride)
        ]
        searched = []
        done["starts"] += len(queue)
        while queue:
            ran = race(probe, queue[:RACE])
            queue = [*ran[2:], *queue[RACE:]]
            for walker in ran[:2]:
                best, _ = descend(probe, walker.point, walker.cost, walker.step)
                done["optima"].append(int(probe.space.ravel(best)))
                taken.append(best)
            queue = [w for w in queue if not _near(probe, w.point, taken, current.stride)]
        if current.stride == 1:
            return
        stride = max(current.stride // 2, 1)
        points = lattice(probe.space, probe.position_axes, stride, rng)
        current = Lattice(stride, points, probe.costs(points), float("nan"))


def search_hints(probe: Prober, hints: IntArray, stride: int) -> list[Walker]:
    """The :data:`HINTS` cheapest feasible ``hints`` more than ``stride`` apart, each
    pattern-searched from a step of ``stride // 2`` to its end, as walkers at step 1 (in the
    hints' order by cost) for the race of the lattice's starts that follows. At most a tenth of
    the budget left goes to evaluating hints (evenly spread over them when there are more)."""
    left = probe.cache.remaining
    most = len(hints) if left is None else max(HINTS, left // 10)
    if len(hints) > most:  # many targets: an even share of them, not the budget
        hints = hints[np.unique(np.linspace(0, len(hints) - 1, most).round().astype(np.intp))]
    chosen = starts(probe, hints, probe.costs(hints), stride, [])[:HINTS]
    return [Walker(*pattern_search(probe, p, c, max(stride // 2, 1)), 1) for p, c in chosen]


def _near(probe: Prober, point: IntArray, others: list[IntArray], spacing: int) -> bool:
    """Whether ``point`` is within ``spacing`` grid steps (Chebyshev, position axes) of any of ``others``."""
    return bool(others) and bool(within_steps(point[None], np.array(others), probe.position_axes, spacing)[0])


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    lattice_share: float = LATTICE_SHARE,
) -> SearchResult:
    """Coarse-to-fine search of the grid (see the module's description).

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``.
    space : SearchSpace
    budget : int, optional
        Distinct evaluations (default :data:`~.strategy.DEFAULT_BUDGET`).
    seed : int, optional
        Seeds ``np.random.default_rng`` (the lattice offsets).
    callback : callable, optional
        Called after every batch of evaluations; True or StopIteration stops.
    initial : array_like, optional
        Unused (the lattice covers the whole grid); accepted so that every method takes the same
        arguments.
    lattice_share : float
        Share of the budget the first lattice may take, in (0, 1].

    Returns
    -------
    SearchResult
        ``trace`` holds the evaluated bases in order, shape (evaluations, d); ``info`` the
        lattice strides, the number of starts and the local optima reached (flat indices).
    """
    del initial
    t0 = time.perf_counter()
    if not 0 < lattice_share <= 1:
        raise ParameterError("lattice_share", f"lattice_share must be in (0, 1], got {lattice_share}")
    cache = CachedObjective(objective, space, check_budget(budget))
    rng = make_rng(seed)
    state: dict[str, Any] = {}

    def current(message: str, success: bool | None = None) -> SearchResult:
        return build_result(
            space,
            cache.best_cost,
            cache.best_flat,
            method="coarse-to-fine",
            seed=seed,
            started_s=t0,
            history=probe.history,
            trace=space.bases(cache.evaluated_indices()),
            evaluations=cache.evaluations,
            objective_calls=cache.calls,
            message=message,
            success=success,
            info=dict(state),
        )

    probe = Prober(cache, lambda: call_back(callback, lambda: current("running", False)))
    try:
        search(probe, rng, state, lattice_share)
        message = f"every base of the space ({space.size}) evaluated"
    except Spent as end:
        if end.stopped and not cache.exhausted:
            return current(STOPPED_BY_CALLBACK, False)
        message = (
            f"every base of the space ({space.size}) evaluated"
            if cache.complete
            else f"budget of {cache.budget} distinct evaluations spent"
        )
    return current(message)
