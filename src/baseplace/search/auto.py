"""``auto``: the exhaustive search when it is affordable, otherwise a portfolio with a check.

1. The coarse lattice of coarse-to-fine is evaluated first (one base alone before it, so that
   loading the compiled kernels is not timed). Its rate says how many bases this machine
   evaluates in :data:`EXHAUSTIVE_SECONDS`; with no ``max_exhaustive`` given, that is the limit.
2. A space within the limit is evaluated whole (the lattice is not evaluated twice): the exact
   optimum and the cost map, certified :data:`~.result.EXACT`.
3. Otherwise coarse-to-fine and differential evolution share the budget and the cache
   (:func:`shares`); in a volume whose best cost nearly vanishes (:data:`VALLEY_RATIO`) after
   coarse-to-fine, DE gets :data:`VALLEY_DE_SHARE` of the budget, and where DE is the first to
   find such a base it stops once it has spent that share; then the thin valleys through the
   best base and the next cheapest are traced from end to end (:func:`_trace_valleys`); lines
   along each axis through the best base look for an optimum on a face of the space
   (:func:`_axis_lines`), and a check evaluates every
   base within :func:`check_radius` grid steps of the best one, moving on to any cheaper base it finds,
   until it finds none (certified) or the budget is spent (:data:`~.result.NOT_CONFIRMED`). The
   certificate also says whether the two searches, which start from nothing in common, ended
   at the same base.
4. The budget left goes on searching: in a volume, pattern searches from the cheapest bases
   seen far from the best and from those searched (:func:`_search_apart`); on a plane, or
   when no such base is left, more coarse-to-fine (new lattices and starts). A cheaper base
   found is checked again.

A caller's ``starts`` (bases worth searching from: the study layer gives the bases beneath each
target) go to coarse-to-fine before its lattice's starts (see :mod:`.coarse_to_fine`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import coarse_to_fine, de
from .local import IntArray, Prober, Spent, best_of, descend, pattern_search, trace_valley, within_steps
from .objective import CachedObjective, Objective
from .result import (
    EXACT,
    NOT_CONFIRMED,
    STOPPED_BY_CALLBACK,
    Callback,
    ParameterError,
    SearchResult,
    build_result,
    call_back,
)
from .space import SWEEP_CHUNK, SearchSpace
from .strategy import AUTO_DEFAULT_BUDGETS, check_budget, make_rng

#: Values along each position axis at which :func:`_axis_lines` probes through the best base
#: (both ends included): optima often lie on a face of the space (the highest pedestal, the
#: edge of the floor), where neither search's local steps may reach from an optimum inside.
LINE_VALUES = 6

#: The exhaustive search is chosen when this machine evaluates the whole space in about this
#: long [s], at the rate measured on the coarse lattice.
EXHAUSTIVE_SECONDS = 10.0

#: Shares of the budget (coarse-to-fine, then differential evolution; the check gets the rest)
#: by the number of free coordinates: on planes coarse-to-fine does better, in volumes DE (see
#: the README's table from benchmarks/bench_search.py). A valley (:data:`VALLEY_RATIO`) gives DE
#: :data:`VALLEY_DE_SHARE` instead.
SHARES = {2: (0.75, 0.15), 3: (0.35, 0.5)}

#: A space of three position axes is searched as a valley when, after coarse-to-fine, its best
#: cost is below this share of the median cost on its first lattice: the cost nearly vanishes
#: along a thin valley (an absolute value of a signed work through zero), which a grid samples
#: unevenly. (At 2%, three of the benchmark's six such tasks, their optima at 0.1-1.3% of the
#: median, went untraced in 7-10 runs of 10, coarse-to-fine's best then at 3-7.5% of it; at 5%,
#: one of them in 5 runs.)
VALLEY_RATIO = 0.05
#: A valley's trace ends where its floor rises above this share of that median (there, it has
#: left the valley).
VALLEY_FLOOR = 0.1
#: DE's share in a valley (instead of :data:`SHARES`; the traces may then spend all but the
#: check's share; a valley that DE finds stops it once it has spent this much) and how many
#: valleys are traced at most.
VALLEY_DE_SHARE = 0.15
TRACES = 3
#: How far [grid steps, Chebyshev on the position axes] from the nodes traced so far a new
#: valley trace starts, and from the bases searched so far a search of the budget left
#: (:func:`_search_apart`); and the first step [grid steps] of those searches.
APART = 5
APART_STEP = 2


def _plane_or_volume(space: SearchSpace) -> int:
    """2 for a space of at most two free coordinates, 3 for one of more: the key of
    :data:`SHARES` and :data:`~.strategy.AUTO_DEFAULT_BUDGETS`."""
    free = sum(n > 1 for n in space.shape)
    return min(max(free, 2), 3)


def shares(space: SearchSpace) -> tuple[float, float]:
    """The budget's shares for coarse-to-fine and DE on ``space`` (:data:`SHARES`)."""
    return SHARES[_plane_or_volume(space)]


def default_budget(space: SearchSpace) -> int:
    """Distinct evaluations of ``auto`` given no budget
    (:data:`~.strategy.AUTO_DEFAULT_BUDGETS`)."""
    return AUTO_DEFAULT_BUDGETS[_plane_or_volume(space)]


def check_radius(space: SearchSpace) -> int:
    """Chebyshev radius [grid steps] of the local-optimality check: 2 with at most three free
    coordinates (124 neighbours in 3-D), 1 with four."""
    free = sum(n > 1 for n in space.shape)
    return 2 if free <= 3 else 1


def run(
    objective: Objective,
    space: SearchSpace,
    *,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    initial: ArrayLike | None = None,
    max_exhaustive: int | None = None,
    chunk: int = SWEEP_CHUNK,
    starts: ArrayLike | None = None,
) -> SearchResult:
    """The exhaustive search when affordable, otherwise coarse-to-fine and DE with a local check.

    Parameters
    ----------
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``.
    space : SearchSpace
    budget : int, optional
        Distinct evaluations when the space is not searched exhaustively (default
        :func:`default_budget`).
    seed : int, optional
        Seeds ``np.random.default_rng``; DE gets a seed drawn from it.
    callback : callable, optional
        Called after every batch of evaluations; True or StopIteration stops.
    initial : array_like, shape (d,), optional
        DE's first population includes it.
    max_exhaustive : int, optional
        Evaluate the whole space when it has at most this many bases; by default what this
        machine evaluates in :data:`EXHAUSTIVE_SECONDS` at the rate measured on the lattice.
        0 never does.
    chunk : int
        Bases per objective call of the exhaustive pass.
    starts : array_like, shape (k, d), optional
        Bases worth searching from ([m], yaw [rad]), each snapped to its nearest grid point:
        coarse-to-fine searches the cheapest few first
        (:data:`~.coarse_to_fine.HINTS`). The exhaustive path ignores them.

    Returns
    -------
    SearchResult
        ``certificate`` says how the optimum is known. ``info`` holds ``path`` ("exhaustive" or
        "portfolio"), ``max_exhaustive`` and ``why`` (what was chosen and why), the measured
        ``rate_bases_per_s`` (None when ``max_exhaustive`` was given), and for the portfolio
        each search's best cost and base (``coarse_to_fine``, ``de``), ``valleys_traced``
        (begun), and ``starts``, the number of the caller's starts given. The
        exhaustive path returns the ``cost_map``.
    """
    t0 = time.perf_counter()
    if max_exhaustive is not None and (int(max_exhaustive) != max_exhaustive or max_exhaustive < 0):
        raise ParameterError(
            "max_exhaustive", f"max_exhaustive must be an integer >= 0, got {max_exhaustive}"
        )
    budget = check_budget(budget, default_budget(space))
    hints = _hints(space, starts)
    rng = make_rng(seed)
    cache = CachedObjective(objective, space, budget)
    info: dict[str, Any] = {"starts": 0 if hints is None else len(hints)}
    certificate = NOT_CONFIRMED

    def current(message: str, success: bool | None = None) -> SearchResult:
        whole = info.get("path") == "exhaustive"
        return build_result(
            space,
            cache.best_cost,
            cache.best_flat,
            method="auto",
            seed=seed,
            started_s=t0,
            history=probe.history,
            trace=np.zeros((0, space.dims)) if whole else space.bases(cache.evaluated_indices()),
            evaluations=cache.evaluations,
            objective_calls=cache.calls,
            message=message,
            success=success,
            info=dict(info),
            certificate=certificate,
            cost_map=cache.cost_map().reshape(space.shape) if whole else None,
        )

    probe = Prober(cache, lambda: call_back(callback, lambda: current("running", False)))
    try:
        first = coarse_to_fine.first_lattice(probe, rng)
        limit, rate = max_exhaustive, None
        if limit is None:
            rate = first.rate_bases_per_s
            # a lattice too small to time is a space too small to search any other way
            limit = int(rate * EXHAUSTIVE_SECONDS) if np.isfinite(rate) else space.size
        info.update(max_exhaustive=limit, rate_bases_per_s=rate)
        info["path"] = "exhaustive" if space.size <= limit else "portfolio"
        info["why"] = _why(space.size, limit, rate, info["starts"])
        if info["path"] == "exhaustive":
            cache.set_budget(None)
            for indices in space.all_indices(chunk):
                probe.costs(indices)
        else:
            certificate = _portfolio(probe, rng, first, initial, info, hints)
    except Spent as end:
        if end.stopped and not (cache.exhausted or cache.complete):
            return current(STOPPED_BY_CALLBACK, False)
    if cache.complete:
        certificate = EXACT
        return current(f"every base of the space ({space.size}) evaluated")
    return current(f"{cache.evaluations} distinct evaluations")


def _hints(space: SearchSpace, starts: ArrayLike | None) -> IntArray | None:
    """Grid indices (k, d) of the caller's ``starts``; :class:`ParameterError` for a wrong shape
    or a coordinate that is not finite."""
    if starts is None:
        return None
    points = np.asarray(starts, dtype=float)
    if points.size == 0:
        return None
    if points.ndim != 2 or points.shape[1] != space.dims or not np.isfinite(points).all():
        raise ParameterError(
            "starts", f"starts must be finite bases of shape (k, {space.dims}), got shape {points.shape}"
        )
    indices: IntArray = space.nearest_indices(points)
    return indices


def _why(size: int, limit: int, rate: float | None, starts: int = 0) -> str:
    """One sentence: which path was chosen for a space of ``size`` bases (with ``starts`` given),
    and why."""
    if rate is None:
        bound = f"--max-exhaustive {limit}"
    else:
        bound = (
            f"the {limit:,} this machine evaluates in {EXHAUSTIVE_SECONDS:g} s "
            f"({rate:,.0f} bases/s, measured on the first lattice)"
        )
    if size <= limit:
        return f"exhaustive: the space's {size:,} bases are within {bound}"
    searches = "coarse-to-fine"
    if starts:
        first = min(starts, coarse_to_fine.HINTS)
        searches += f" (first from the cheapest {first} of the {starts} starts given)"
    return f"{searches}, DE and a local check: the space's {size:,} bases are more than {bound}"


def _portfolio(
    probe: Prober,
    rng: np.random.Generator,
    first: coarse_to_fine.Lattice,
    initial: ArrayLike | None,
    info: dict[str, Any],
    hints: IntArray | None = None,
) -> str:
    """Coarse-to-fine (from ``hints`` first), DE, then the local check, through one cache;
    returns the certificate."""
    cache, space = probe.cache, probe.space
    assert cache.budget is not None
    radius = check_radius(space)
    total = cache.budget
    # what a check costs, but never more than a fifth of a small budget
    reserve = min(len(probe.around(space.centre_indices(), _box(probe, radius))), total // 5)
    c2f_share, de_share = shares(space)
    _phase(
        probe,
        int(np.ceil(c2f_share * total)),
        lambda: coarse_to_fine.search(probe, rng, {}, first=first, hints=hints),
    )
    info["coarse_to_fine"] = _best_record(space, cache.best_cost, cache.best_flat)
    median = _lattice_median(probe, first)
    floor = _valley_floor(probe, median)
    info["valleys_traced"] = 0
    if floor is not None:
        de_share = VALLEY_DE_SHARE
    de_budget = min(int(de_share * total), total - cache.evaluations - reserve)
    if de_budget > 0:
        # a valley that DE finds and coarse-to-fine did not gets the traces too: DE stops there,
        # once it has spent what it gets in a valley
        de_start = cache.evaluations

        def found_valley(_: SearchResult) -> bool:
            spent = cache.evaluations - de_start
            return spent >= VALLEY_DE_SHARE * total and _valley_floor(probe, median) is not None

        found = de.run(
            lambda bases: probe.costs(space.nearest_indices(bases)),
            space,
            budget=de_budget,
            seed=int(rng.integers(2**63)),
            initial=initial,
            callback=found_valley if floor is None and median is not None else None,
        )
        flat = int(space.ravel(found.best_indices)) if found.feasible else -1
        info["de"] = _best_record(space, found.best_cost, flat)
        floor = _valley_floor(probe, median)
    if floor is not None:
        _phase(probe, total - reserve, lambda: _trace_valleys(probe, floor, info))
    _phase(probe, total - reserve, lambda: _axis_lines(probe, LINE_VALUES))
    certificate = _check(probe, radius, info)
    if len(probe.position_axes) >= 3 and cache.best_flat >= 0:
        certificate = _search_apart(probe, radius, info, certificate, reserve)
    # budget left after the check (in a volume, once no base seen is left to search from): more
    # coarse-to-fine (new lattices and starts), keeping enough for a check of any cheaper base
    # it finds (nothing, while nothing feasible is known)
    while total - cache.evaluations > (2 * reserve if cache.best_flat >= 0 else 0):
        before, spent = cache.best_cost, cache.evaluations
        keep = reserve if cache.best_flat >= 0 else 0
        _phase(probe, total - keep, lambda: coarse_to_fine.search(probe, rng, {}))
        if cache.best_cost < before:
            certificate = _check(probe, radius, info)  # Spent if the budget ends first
        if cache.evaluations == spent:
            break
    return certificate


def _phase(probe: Prober, end: int, search: Callable[[], None]) -> None:
    """Run ``search`` with the cache's budget lowered to ``end`` distinct evaluations; a phase that
    spends it ends quietly, the callback's stop and a complete space end the run."""
    cache = probe.cache
    total = cache.budget
    cache.set_budget(min(end, total) if total is not None else end)
    try:
        search()
    except Spent as stop:
        if stop.stopped or cache.complete:
            raise
    finally:
        cache.set_budget(total)


def _axis_lines(probe: Prober, count: int) -> None:
    """Probe ``count`` evenly spaced values of every position axis through the best base, the
    other coordinates held; descend (:func:`~.local.descend`) from the cheapest if it is cheaper.
    A line crosses the basins the searches' lattices and populations missed at the space's
    faces: on one of the benchmark's million-base tasks both searches ended at the bottom face
    of the space, 8% above the optimum straight above them on the top face."""
    cache, space = probe.cache, probe.space
    if cache.best_flat < 0:
        return
    best, before = space.unravel(np.int64(cache.best_flat)), cache.best_cost
    lines = []
    for axis in probe.position_axes:
        for value in np.unique(np.linspace(0, space.shape[axis] - 1, count).round().astype(np.intp)):
            point = best.copy()
            point[axis] = value
            lines.append(point)
    points = np.unique(np.array(lines), axis=0)
    costs = probe.costs(points)
    k = int(np.argmin(costs))
    if costs[k] < before:
        descend(probe, points[k], float(costs[k]), 2)


def _lattice_median(probe: Prober, lattice: coarse_to_fine.Lattice) -> float | None:
    """The median feasible cost on the first ``lattice`` (an even sample of the space) when the
    space has three position axes and that median is positive; None otherwise."""
    costs = lattice.costs[np.isfinite(lattice.costs)]
    if len(probe.position_axes) < 3 or not len(costs):
        return None
    median = float(np.median(costs))
    return median if median > 0.0 else None


def _valley_floor(probe: Prober, median: float | None) -> float | None:
    """The cost above which a valley's trace ends (:data:`VALLEY_FLOOR` of the lattice's
    ``median``, :func:`_lattice_median`) when the best cost so far is below
    :data:`VALLEY_RATIO` of that median (the cost nearly vanishes somewhere); None otherwise."""
    if median is None or probe.cache.best_flat < 0:
        return None
    return VALLEY_FLOOR * median if probe.cache.best_cost < VALLEY_RATIO * median else None


def _trace_valleys(probe: Prober, floor: float, info: dict[str, Any]) -> None:
    """Trace (:func:`~.local.trace_valley`) the valley through the best base, then through the
    cheapest base seen more than :data:`APART` grid steps from every node traced so far,
    while that one lies below ``floor`` (is in a valley), :data:`TRACES` valleys at most: the
    best base's valley need not hold the optimum. Counts them in ``info["valleys_traced"]``."""
    space = probe.space
    start, cost = space.unravel(np.int64(probe.cache.best_flat)), probe.cache.best_cost
    traced = []
    while True:
        info["valleys_traced"] += 1
        traced.append(trace_valley(probe, start, cost, floor)[2])
        following = _cheapest_apart(probe, np.concatenate(traced))
        if len(traced) == TRACES or following is None or following[1] > floor:
            return
        start, cost = following


def _search_apart(probe: Prober, radius: int, info: dict[str, Any], certificate: str, reserve: int) -> str:
    """Pattern searches (from a step of :data:`APART_STEP`) from the cheapest base seen more
    than :data:`APART` grid steps from the best base and from every base these searches started
    from or reached, while more than ``reserve`` evaluations are left; a cheaper base found is
    checked (:func:`_check`). Returns the certificate. In a volume the lattice at half the
    stride would cost eight times the first, more than is left; the bases that DE and the
    lattice have seen are better starts: on one of the benchmark's tasks, the runs that missed
    the optimum had seen a base 6 grid steps from it and never searched from there."""
    cache, space = probe.cache, probe.space
    total = cache.budget
    assert total is not None
    pos = probe.position_axes
    searched = [space.unravel(np.int64(cache.best_flat))]
    # per base seen, in the cache's evaluation order (it only grows): its cost, and whether it
    # lies within APART of a base searched; each pass tests only what is new on either side
    costs, near = np.zeros(0), np.zeros(0, dtype=bool)
    tested = 0
    while total - cache.evaluations > reserve:
        seen = cache.evaluated_indices()
        old = len(near)
        near[:old] |= within_steps(seen[:old], np.array(searched[tested:]), pos, APART)
        near = np.concatenate([near, within_steps(seen[old:], np.array(searched), pos, APART)])
        costs = np.concatenate([costs, cache(seen[old:])])  # all evaluated: no evaluation
        tested = len(searched)
        following = best_of(seen[~near], costs[~near])
        if following is None:
            break
        before = cache.best_cost
        searched.append(following[0])

        def search(start: IntArray = following[0], cost: float = following[1]) -> None:
            searched.append(pattern_search(probe, start, cost, APART_STEP)[0])

        _phase(probe, total - reserve, search)
        if cache.best_cost < before:
            certificate = _check(probe, radius, info)  # Spent if the budget ends first
            searched.append(space.unravel(np.int64(cache.best_flat)))
    return certificate


def _cheapest_apart(probe: Prober, traced: IntArray) -> tuple[IntArray, float] | None:
    """The cheapest base seen more than :data:`APART` grid steps (Chebyshev, position
    axes) from every base of ``traced`` (m, d), and its cost; None if there is none."""
    seen = probe.cache.evaluated_indices()
    far = ~within_steps(seen, traced, probe.position_axes, APART)
    return best_of(seen[far], probe.cache(seen[far]))  # all evaluated: no evaluation


def _check(probe: Prober, radius: int, info: dict[str, Any]) -> str:
    """Evaluate every base within ``radius`` of the best, moving to a cheaper one while there is
    one; the certificate once there is none (:class:`Spent` when the budget ends first)."""
    cache, space = probe.cache, probe.space
    if cache.best_flat < 0:
        return NOT_CONFIRMED
    box = _box(probe, radius)
    while True:
        best = space.unravel(np.int64(cache.best_flat))
        before = cache.best_cost
        probe.costs(probe.around(best, box))
        if cache.best_cost >= before:
            break
    text = f"local optimum within {radius} grid step{'s' if radius > 1 else ''}"
    if "de" not in info:
        return f"{text}; only coarse-to-fine ran (no budget was left for DE)"
    if info["coarse_to_fine"]["flat"] == info["de"]["flat"] == cache.best_flat:
        return f"{text}; two independent searches agree"
    return f"{text}; the two searches ended at different bases"


def _box(probe: Prober, radius: int) -> IntArray:
    """Offsets of every base within Chebyshev ``radius`` (yaw: one value either way)."""
    return np.concatenate([probe.offsets(r, ring=True) for r in range(1, radius + 1)])


def _best_record(space: SearchSpace, cost: float, flat: int) -> dict[str, Any]:
    found = flat >= 0 and np.isfinite(cost)
    return {
        "cost": float(cost) if found else float("inf"),
        "flat": int(flat) if found else -1,
        "base": space.bases(space.unravel(np.int64(flat))).tolist() if found else None,
    }
