"""Local search on the grid: neighbourhoods of a base, a budget-aware prober and the three moves
that coarse-to-fine and ``auto`` make from a start (pattern search, ring polish, valley step).

Every neighbourhood is in grid indices. Position axes step by ``h``; the yaw axis, whose few
values are far apart, steps by one value at most. Nothing here wraps yaw around: -180 deg and
+180 deg are two grid values, as the task file gives them.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .objective import CachedObjective
from .space import SearchSpace

IntArray = NDArray[np.intp]

#: Largest Chebyshev radius of the ring polish [grid steps].
RING_RADIUS = 3

#: Steps [grid steps] at which the valley step probes along the valley's axis, both ways.
VALLEY_STEPS = (2, 4, 8, 16, 32)

#: Layers [grid steps] a valley trace (:func:`trace_valley`) advances between cross-sections, and
#: the cheapest bases around its start whose principal axis gives its direction.
TRACE_STEP = 2
TRACE_AXIS_POINTS = 10


def within_steps(points: IntArray, others: IntArray, axes: list[int], steps: int) -> NDArray[np.bool_]:
    """Whether each of ``points`` (n, d) lies within ``steps`` grid steps (Chebyshev, on the
    ``axes``) of any of ``others`` (m, d), in blocks of a few MB whatever n and m."""
    near = np.zeros(len(points), dtype=bool)
    block = 256
    for i in range(0, len(points), block):
        for j in range(0, len(others), block):
            gap = np.abs(points[i : i + block, None, axes] - others[None, j : j + block, axes])
            near[i : i + block] |= (gap.max(axis=2, initial=0) <= steps).any(axis=1)
    return near


class Spent(Exception):
    """The run is over: its budget (or the phase's share) is spent, every base is evaluated,
    or the callback asked to stop (``stopped``)."""

    def __init__(self, stopped: bool = False) -> None:
        super().__init__("stopped by the callback" if stopped else "budget spent")
        self.stopped = stopped


class Prober:
    """Costs of grid points through a shared cache, one batch at a time; raises :class:`Spent`
    after the batch that asks for more than the cache's budget (which a caller may lower for a
    phase of its run), or when ``report()`` returns True.

    Parameters
    ----------
    cache : CachedObjective
    report : callable
        Called after every batch (the history is already appended); True stops the run.
    """

    def __init__(self, cache: CachedObjective, report: Callable[[], bool]):
        self.cache = cache
        self.space: SearchSpace = cache.space
        self.report = report
        self.history: list[float] = []
        pos = [i for i, n in enumerate(self.space.shape) if n > 1 and self.space.names[i] != "yaw"]
        yaw = [i for i, n in enumerate(self.space.shape) if n > 1 and self.space.names[i] == "yaw"]
        self.position_axes: list[int] = pos
        self.yaw_axes: list[int] = yaw

    @property
    def free(self) -> list[int]:
        return sorted(self.position_axes + self.yaw_axes)

    def costs(self, indices: IntArray) -> NDArray[np.float64]:
        """Costs (n,) of grid indices (n, d); ``inf`` beyond the budget."""
        if len(indices) == 0:
            return np.zeros(0)
        costs = self.cache(indices)
        self.history.append(self.cache.best_cost)
        if self.report():
            raise Spent(stopped=True)
        if self.cache.exhausted or self.cache.complete:
            raise Spent()
        return costs

    def offsets(self, radius: int, ring: bool) -> IntArray:
        """Index offsets (m, d): every combination of ``-radius..radius`` (``ring``: Chebyshev
        norm exactly ``radius``; otherwise only the values -radius, 0, radius: a pattern) on the
        position axes and -1, 0, 1 on the yaw axis, without the zero offset."""
        d = self.space.dims
        steps = np.arange(-radius, radius + 1) if ring else np.array([-radius, 0, radius])
        axes = [steps if i in self.position_axes else np.array([-1, 0, 1]) for i in self.free]
        if not axes:
            return np.zeros((0, d), dtype=np.intp)
        grid = np.array(list(itertools.product(*axes)), dtype=np.intp).reshape(-1, len(axes))
        if ring:  # radius 1 keeps yaw-only offsets too (position norm 0)
            pos = [k for k, i in enumerate(self.free) if i in self.position_axes]
            norm = np.abs(grid[:, pos]).max(axis=1) if pos else np.ones(len(grid), dtype=np.intp)
            keep = norm == radius if radius > 1 else np.any(grid != 0, axis=1)
            grid = grid[keep]
        else:
            grid = grid[np.any(grid != 0, axis=1)]
        out = np.zeros((len(grid), d), dtype=np.intp)
        out[:, self.free] = grid
        return out

    def around(self, centre: IntArray, offsets: IntArray) -> IntArray:
        """The distinct grid points ``centre + offsets`` clipped onto the grid, without ``centre``,
        in the order of ``offsets``."""
        points, flat = self._clipped(centre[None, :] + offsets)
        keep = _first_of_each(flat)
        chosen: IntArray = points[keep[flat[keep] != self.space.ravel(centre)]]
        return chosen

    def distinct(self, points: IntArray) -> IntArray:
        """Grid indices (n, d) clipped onto the grid, each once, in their order."""
        clipped, flat = self._clipped(points)
        chosen: IntArray = clipped[_first_of_each(flat)]
        return chosen

    def _clipped(self, points: IntArray) -> tuple[IntArray, NDArray[np.intp]]:
        top = np.array(self.space.shape, dtype=np.intp) - 1
        clipped: IntArray = np.clip(points, 0, top)
        return clipped, self.space.ravel(clipped)


def _first_of_each(flat: NDArray[np.intp]) -> NDArray[np.intp]:
    """Positions (ascending) of the first occurrence of each value of ``flat``."""
    _, first = np.unique(flat, return_index=True)
    return np.sort(first)


def best_of(indices: IntArray, costs: NDArray[np.float64]) -> tuple[IntArray, float] | None:
    """The cheapest finite point of a batch, first in order among equals; None when none is."""
    if len(costs) == 0 or not np.isfinite(costs).any():
        return None
    k = int(np.argmin(costs))
    return indices[k], float(costs[k])


@dataclass
class Walker:
    """A pattern search under way: where it is, what that costs, its step [grid steps]."""

    point: IntArray
    cost: float
    step: int


def race(probe: Prober, walkers: list[Walker], keep: int = 2) -> list[Walker]:
    """Advance the walkers side by side, one pattern step each per round (one batch of
    evaluations): a walker moves to the cheapest of its neighbours at ``+-step`` if that is
    cheaper, else halves its step; one whose step has reached 0 has converged and stays. After
    every round the costlier half is dropped, until ``keep`` are left (``keep=0``: until every
    walker left has converged). Returns the survivors, then the dropped ones, each group
    cheapest first (stable)."""
    active = list(walkers)
    dropped: list[Walker] = []
    while len(active) > keep and any(w.step > 0 for w in active):
        moving = [w for w in active if w.step > 0]
        batches = [probe.around(w.point, probe.offsets(w.step, ring=False)) for w in moving]
        costs = probe.costs(np.concatenate(batches)) if batches else np.zeros(0)
        start = 0
        for walker, batch in zip(moving, batches, strict=True):
            found = best_of(batch, costs[start : start + len(batch)])
            start += len(batch)
            if found is not None and found[1] < walker.cost:
                walker.point, walker.cost = found
            else:
                walker.step //= 2
        active.sort(key=lambda w: w.cost)
        half = max(keep, -(-len(active) // 2))
        dropped = active[half:] + dropped
        active = active[:half]
    return active + sorted(dropped, key=lambda w: w.cost)


def pattern_search(probe: Prober, start: IntArray, cost: float, step: int) -> tuple[IntArray, float]:
    """From ``start``, move to the cheapest of its pattern neighbours at ``+-step`` while one is
    cheaper; then halve the step, down to 1 (a race of one walker)."""
    (walker,) = race(probe, [Walker(start, cost, step)], keep=0)
    return walker.point, walker.cost


def ring_polish(probe: Prober, start: IntArray, cost: float) -> tuple[IntArray, float]:
    """Every base at Chebyshev distance 1, 2, ... :data:`RING_RADIUS`; on a cheaper one, move there
    and start again from distance 1."""
    best, best_cost = start, cost
    radius = 1
    while radius <= RING_RADIUS:
        candidates = probe.around(best, probe.offsets(radius, ring=True))
        found = best_of(candidates, probe.costs(candidates))
        if found is not None and found[1] < best_cost:
            best, best_cost = found
            radius = 1
        else:
            radius += 1
    return best, best_cost


def valley_axis(probe: Prober, centre: IntArray, count: int = 8) -> NDArray[np.float64] | None:
    """The principal axis (in index steps over the position axes, its largest component one
    step) of the cheapest ``count`` evaluated bases within :data:`RING_RADIUS` of ``centre``: the
    direction of a narrow valley the cheap bases lie along. None when there are too few of them."""
    pos = probe.position_axes
    if len(pos) < 2:
        return None
    near = [probe.around(centre, probe.offsets(r, ring=True)) for r in range(1, RING_RADIUS + 1)]
    points = np.concatenate([centre[None, :], *near])
    points = points[[int(f) in probe.cache for f in probe.space.ravel(points)]]
    costs = probe.cache(points) if len(points) else np.zeros(0)  # all known: no evaluation
    return _principal_axis(points[:, pos], costs, count)


def _principal_axis(points: IntArray, costs: NDArray[np.float64], count: int) -> NDArray[np.float64] | None:
    """The principal axis (largest component +-1) of the ``count`` cheapest finite points (m, p),
    or None when fewer than p + 1 are finite."""
    finite = np.isfinite(costs)
    if finite.sum() < points.shape[1] + 1:
        return None
    cheapest = points[finite][np.argsort(costs[finite], kind="stable")[:count]].astype(float)
    _, _, vt = np.linalg.svd(cheapest - cheapest.mean(axis=0), full_matrices=False)
    axis: NDArray[np.float64] = vt[0] / np.abs(vt[0]).max()
    return axis


def valley_step(probe: Prober, start: IntArray, cost: float) -> tuple[IntArray, float]:
    """Probe along the valley axis at :data:`VALLEY_STEPS` both ways; the cheapest probe if it is
    cheaper than ``start``, else ``start``."""
    axis = valley_axis(probe, start)
    if axis is None:
        return start, cost
    steps = np.array([s * sign for s in VALLEY_STEPS for sign in (1, -1)], dtype=float)
    offsets = np.zeros((len(steps), probe.space.dims), dtype=np.intp)
    offsets[:, probe.position_axes] = np.rint(steps[:, None] * axis[None, :]).astype(np.intp)
    candidates = probe.around(start, offsets)
    found = best_of(candidates, probe.costs(candidates))
    if found is not None and found[1] < cost:
        return found
    return start, cost


def descend(probe: Prober, start: IntArray, cost: float, step: int) -> tuple[IntArray, float]:
    """Pattern search from ``step``, ring polish, then valley steps (each followed by a pattern
    search from step 1 and a ring polish) until the valley step finds nothing cheaper."""
    best, best_cost = pattern_search(probe, start, cost, step)
    best, best_cost = ring_polish(probe, best, best_cost)
    while True:
        moved, moved_cost = valley_step(probe, best, best_cost)
        if moved_cost >= best_cost:
            return best, best_cost
        best, best_cost = pattern_search(probe, moved, moved_cost, 1)
        best, best_cost = ring_polish(probe, best, best_cost)


def trace_valley(
    probe: Prober, start: IntArray, cost: float, limit: float
) -> tuple[IntArray, float, IntArray]:
    """Follow the narrow valley through ``start`` both ways, to the space's edges or to where its
    floor rises above ``limit``; returns the cheapest base seen, its cost, and the nodes the
    trace went through (m, d), ascending along its main axis. Yaw stays at ``start``'s.

    The valley's axis is the principal axis of the :data:`TRACE_AXIS_POINTS` cheapest bases
    within Chebyshev distance 2 of ``start`` (position axes); the position axis it runs most
    along is the trace's main axis. The trace moves :data:`TRACE_STEP` layers along it at a
    time (to the last layer at an edge), each time evaluating a cross-section (the predicted
    node and its neighbours one step away on each other position axis), moving to its cheapest
    node and bending its direction half way towards the step it took; then, in the layer it
    stepped over, the nodes around the straight line between the two nodes either side.
    A grid samples a thin valley unevenly (the cost at a node depends on how near the valley
    passes), so its floor is a row of local minima and its best node is only found by looking
    along all of it.
    """
    pos = probe.position_axes
    offsets = np.concatenate([probe.offsets(r, ring=True) for r in (1, 2)])
    box = probe.around(start, offsets[np.all(offsets[:, probe.yaw_axes] == 0, axis=1)])
    box_costs = probe.costs(box)
    points, costs = np.concatenate([start[None], box]), np.concatenate([[cost], box_costs])
    axis = _principal_axis(points[:, pos], costs, TRACE_AXIS_POINTS)
    best, best_cost = start, cost
    cheapest = best_of(box, box_costs)
    if cheapest is not None and cheapest[1] < cost:
        best, best_cost = cheapest
    if axis is None:
        return best, best_cost, best[None, :]
    main = int(np.argmax(np.abs(axis)))
    # the same way round whatever sign the SVD gives: the order of evaluation, and so what a
    # budget that ends during a trace leaves, does not depend on the linear-algebra library
    step = TRACE_STEP * axis / axis[main]
    ahead, behind = (_one_way(probe, best, sign * step, main, limit) for sign in (1, -1))
    nodes = np.array([*behind[::-1], best, *ahead])
    gaps = [_between(a, b, pos, main) for a, b in zip(nodes[:-1], nodes[1:], strict=True)]
    seen = np.concatenate([nodes, *gaps])
    found = best_of(seen, probe.cache(seen))  # all evaluated on the way
    if found is not None and found[1] < best_cost:
        best, best_cost = found
    return best, best_cost, nodes


def _one_way(
    probe: Prober, start: IntArray, drift: NDArray[np.float64], main: int, limit: float
) -> list[IntArray]:
    """The nodes a trace (:func:`trace_valley`) goes through from ``start`` (not included), its
    first step ``drift`` (p,) over the position axes (``main`` the index of the main one among
    them), to the space's edge or above ``limit``; the layers it steps over are evaluated as it
    goes, so that a budget ending during the trace keeps what it has seen."""
    pos = probe.position_axes
    edge = (probe.space.shape[pos[main]] - 1) if drift[main] > 0 else 0
    cross = _cross_section(probe.space.dims, pos, pos[main])
    point = start
    path: list[IntArray] = []
    while point[pos[main]] != edge:
        ahead = point.copy()
        ahead[pos] = np.rint(point[pos] + drift).astype(np.intp)
        if (ahead[pos[main]] - edge) * np.sign(drift[main]) > 0:
            ahead[pos[main]] = edge  # the last layer, nearer than a whole step
        candidates = probe.distinct(ahead[None, :] + cross)
        step = best_of(candidates, probe.costs(candidates))
        if step is None or step[1] > limit:
            break
        taken = (step[0] - point)[pos].astype(float)
        drift = 0.5 * drift + 0.5 * taken * TRACE_STEP / max(abs(taken[main]), 1.0)
        probe.costs(probe.distinct(_between(point, step[0], pos, main)))
        point = step[0]
        path.append(point)
    return path


def _between(a: IntArray, b: IntArray, pos: list[int], main: int) -> IntArray:
    """The nodes (m, d) around the straight line from ``a`` to ``b`` in each layer of the main
    position axis (``pos[main]``) strictly between them: on every other position axis, the two
    values either side of the line (one where it passes through a node)."""
    axis = pos[main]
    low, high = sorted((int(a[axis]), int(b[axis])))
    out = np.zeros((0, len(a)), dtype=np.intp)
    for layer in range(low + 1, high):
        line = a[pos] + (layer - a[axis]) / (b[axis] - a[axis]) * (b[pos] - a[pos]).astype(float)
        values = [[layer] if k == main else sorted({math.floor(v), math.ceil(v)}) for k, v in enumerate(line)]
        nodes = np.repeat(a[None, :], math.prod(len(v) for v in values), axis=0)
        nodes[:, pos] = list(itertools.product(*values))
        out = np.concatenate([out, nodes])
    return out


def _cross_section(dims: int, position_axes: list[int], along: int) -> IntArray:
    """Offsets (m, d): none, and one step either way on each position axis but ``along``."""
    out = [np.zeros(dims, dtype=np.intp)]
    for axis in position_axes:
        for sign in (-1, 1):
            if axis != along:
                out.append(np.zeros(dims, dtype=np.intp))
                out[-1][axis] = sign
    return np.array(out)
