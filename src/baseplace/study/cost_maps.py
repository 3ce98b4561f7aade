"""Every criterion over the whole search space: the exhaustive pass behind ``map`` and the optimum rows."""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluate import configurations
from ..kernels.reasons import Reason
from ..model.task import Criterion
from ..search import SearchSpace
from .problem import FloatArray, PlacementProblem, Progress, quiet
from .remote import READ_AHEAD_STEPS, Remote, local_evaluator, sweep_chunk
from .store import ARRAYS, BASE_BYTES, SweepStore

#: Bytes of the maps' arrays one block holds when a pass reads them (:meth:`CostMaps.blocks`):
#: 102,000 bases of the paper arm's 4 configurations, 8,500 of a 7-joint arm's 48.
BLOCK_BYTES = 16 * 2**20


class Columns(Protocol):
    """Where the maps' arrays are: in memory, or a :class:`~.store.SweepStore` on disk."""

    def read(self, start: int, stop: int, names: Sequence[str] | None = None) -> dict[str, np.ndarray]:
        """Arrays ``names`` (every one by default) at bases ``[start, stop)``, (configurations,
        stop - start) each."""
        ...

    def write(self, row: int, start: int, values: Mapping[str, ArrayLike]) -> None:
        """Configuration ``row``'s values from base ``start`` on, one 1-D array per name."""
        ...

    def is_done(self, start: int, stop: int) -> bool:
        """Whether bases ``[start, stop)`` hold a finished sweep's values already."""
        ...

    def finish(self, start: int, stop: int) -> None:
        """Mark bases ``[start, stop)`` written."""
        ...


@dataclass(frozen=True)
class InMemory:
    """The maps' arrays in memory, (configurations, bases) each (see :class:`Columns`)."""

    arrays: dict[str, np.ndarray]

    def read(self, start: int, stop: int, names: Sequence[str] | None = None) -> dict[str, np.ndarray]:
        return {name: self.arrays[name][:, start:stop] for name in names or self.arrays}

    def write(self, row: int, start: int, values: Mapping[str, ArrayLike]) -> None:
        for name, array in self.arrays.items():
            values_of = np.asarray(values[name])
            array[row, start : start + len(values_of)] = values_of

    def is_done(self, start: int, stop: int) -> bool:
        return False  # nothing survives a stopped run in memory

    def finish(self, start: int, stop: int) -> None:
        pass


@dataclass(frozen=True)
class MapBlock:
    """The maps at bases ``[start, stop)`` under one criterion (see :meth:`CostMaps.blocks`).

    Attributes
    ----------
    start, stop : int
        Flat indices (C order) of the space's bases.
    cost : ndarray, shape (m,)
        The lowest cost over the configurations feasible there; inf where none is.
    choice : ndarray of int, shape (m,)
        The configuration kept (the first where none is feasible).
    columns : dict of str to ndarray, shape (k, m)
        Every array of the maps at these bases.
    """

    start: int
    stop: int
    cost: FloatArray
    choice: NDArray[np.intp]
    columns: dict[str, np.ndarray]

    def chosen(self, name: str) -> np.ndarray:
        """Array ``name`` at the configuration kept per base, (m,)."""
        return np.asarray(np.take_along_axis(self.columns[name], self.choice[None], axis=0)[0])

    def any_reason(self) -> NDArray[np.int64]:
        """Per base: 0 if some configuration is feasible, else the furthest check reached."""
        return _any_reason(self.columns)


def _under(criterion: Criterion, columns: dict[str, np.ndarray]) -> tuple[FloatArray, NDArray[np.intp]]:
    """The cost (m,) under ``criterion`` and the configuration kept (m,) of maps' arrays (k, m)."""
    per = criterion.cost(columns["index_ed"], columns["energy_j"], columns["critic_torque_nm"])
    masked = np.where(columns["feasible"] & np.isfinite(per), per, np.inf)
    choice = np.argmin(masked, axis=0)
    return np.take_along_axis(masked, choice[None], axis=0)[0], choice


def _any_reason(columns: dict[str, np.ndarray]) -> NDArray[np.int64]:
    """Per base of maps' arrays (k, m): 0 if some configuration is feasible, else the furthest
    check reached (a base whose every figure was not finite says so)."""
    stage = np.where(columns["reason"] == Reason.NOT_FINITE, -1, columns["reason"])
    out = np.where(columns["feasible"].any(axis=0), 0, stage.max(axis=0))
    return np.where(out < 0, int(Reason.NOT_FINITE), out).astype(np.int64)


@dataclass(frozen=True, eq=False)
class CostMaps:
    """Every criterion over the whole search space, per configuration.

    With ``configuration: auto`` a base's cost under a criterion is the lowest over the
    configurations feasible there, so one pass per configuration gives every criterion's map.
    The arrays are in memory, or in a sweep's files on disk; :meth:`blocks`, :meth:`best` and
    :meth:`at` read them a block at a time, so that they work on a space of any size, while the
    whole-map attributes (:attr:`feasible` and the others, :meth:`cost`) hold all of it at once.

    Attributes
    ----------
    space : SearchSpace
    labels : tuple of str
        Configurations, length k.
    columns : Columns
        The arrays, (k, space.size) each (:data:`~.store.ARRAYS`).
    wall_s : float
        Time of the whole pass [s].
    """

    space: SearchSpace
    labels: tuple[str, ...]
    columns: Columns
    wall_s: float

    @classmethod
    def of_arrays(
        cls, space: SearchSpace, labels: tuple[str, ...], wall_s: float = 0.0, **arrays: ArrayLike
    ) -> CostMaps:
        """Maps of arrays (k, *space.shape) in memory, one per name of :data:`~.store.ARRAYS`."""
        k = len(labels)
        flat = {name: np.asarray(arrays[name]).reshape(k, space.size) for name in ARRAYS}
        return cls(space=space, labels=labels, columns=InMemory(flat), wall_s=wall_s)

    @property
    def evaluations(self) -> int:
        return self.space.size

    @property
    def block_bases(self) -> int:
        """Bases per block of :meth:`blocks`: :data:`BLOCK_BYTES` of the maps' arrays."""
        return max(1, BLOCK_BYTES // (len(self.labels) * BASE_BYTES))

    def _whole(self, name: str) -> np.ndarray:
        whole = self.columns.read(0, self.space.size, [name])[name]
        return whole.reshape(len(self.labels), *self.space.shape)

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """(k, *space.shape), the whole map."""
        return self._whole("feasible")

    @property
    def reason(self) -> NDArray[np.int64]:
        """(k, *space.shape), the whole map: the reason a configuration is infeasible, 0 if not."""
        return self._whole("reason")

    @property
    def index_ed(self) -> FloatArray:
        """(k, *space.shape), the whole map; NaN where infeasible."""
        return self._whole("index_ed")

    @property
    def energy_j(self) -> FloatArray:
        """(k, *space.shape), the whole map; NaN where infeasible."""
        return self._whole("energy_j")

    @property
    def absolute_work_j(self) -> FloatArray:
        """(k, *space.shape), the whole map; NaN where infeasible."""
        return self._whole("absolute_work_j")

    @property
    def critic_torque_nm(self) -> FloatArray:
        """(k, *space.shape), the whole map; NaN where infeasible."""
        return self._whole("critic_torque_nm")

    def reads(self, names: Sequence[str] | None = None) -> Iterator[tuple[int, int, dict[str, np.ndarray]]]:
        """The maps' arrays ``names`` (every one by default), a block of :attr:`block_bases` at a
        time in flat (C) order.

        Yields
        ------
        start, stop : int
            The block's flat indices ``[start, stop)``.
        columns : dict of str to ndarray, shape (k, stop - start)
        """
        size = self.block_bases
        for start in range(0, self.space.size, size):
            stop = min(start + size, self.space.size)
            yield start, stop, self.columns.read(start, stop, names)

    def blocks(self, criterion: Criterion) -> Iterator[MapBlock]:
        """The maps under ``criterion``, a block of :attr:`block_bases` at a time in flat (C)
        order (:class:`MapBlock`)."""
        for start, stop, columns in self.reads():
            yield MapBlock(start, stop, *_under(criterion, columns), columns)

    def cost(self, criterion: Criterion) -> tuple[FloatArray, NDArray[np.intp]]:
        """Cost map (space.shape; inf where infeasible) and the configuration kept per base: the
        whole map at once."""
        parts = list(self.blocks(criterion))
        cost = np.concatenate([b.cost for b in parts]).reshape(self.space.shape)
        return cost, np.concatenate([b.choice for b in parts]).reshape(self.space.shape)

    def best_index(self, criterion: Criterion) -> int | None:
        """The flat index (C order) of the optimum under ``criterion``, the first among equals;
        None when no base is feasible. Reads the maps a block at a time."""
        best, best_cost = None, np.inf
        for block in self.blocks(criterion):
            i = int(np.argmin(block.cost))
            if block.cost[i] < best_cost:
                best, best_cost = block.start + i, float(block.cost[i])
        return best

    def best(self, criterion: Criterion) -> tuple[FloatArray, float]:
        """The optimum base (d,) and its cost; NaN base and inf cost when none is feasible."""
        flat = self.best_index(criterion)
        if flat is None:
            return np.full(self.space.dims, np.nan), float("inf")
        cost, _ = self.at(criterion, np.array([flat]))
        return self.space.bases(self.space.unravel(np.int64(flat))), float(cost[0])

    def at(self, criterion: Criterion, flat: ArrayLike) -> tuple[FloatArray, NDArray[np.int64]]:
        """The cost under ``criterion`` and :meth:`MapBlock.any_reason` at some bases, reading only
        the blocks that hold them.

        Parameters
        ----------
        criterion : Criterion
        flat : array-like of int, any shape
            Flat indices (C order) of bases of the space.

        Returns
        -------
        cost : ndarray, shape of ``flat``
        reason : ndarray of int, shape of ``flat``
        """
        where = np.asarray(flat, dtype=np.int64)
        if where.size and not (0 <= where.min() and where.max() < self.space.size):
            raise IndexError(f"flat indices must be within [0, {self.space.size})")
        order = np.argsort(where.ravel(), kind="stable")
        wanted = where.ravel()[order]
        cost, reason = np.empty(wanted.size), np.empty(wanted.size, dtype=np.int64)
        size = self.block_bases
        for first in np.unique(wanted // size):
            lo, hi = np.searchsorted(wanted, [first * size, (first + 1) * size])
            start = int(first) * size
            whole = self.columns.read(start, min(start + size, self.space.size))
            columns = {name: array[:, wanted[lo:hi] - start] for name, array in whole.items()}
            cost[lo:hi], reason[lo:hi] = _under(criterion, columns)[0], _any_reason(columns)
        out_cost, out_reason = np.empty(wanted.size), np.empty(wanted.size, dtype=np.int64)
        out_cost[order], out_reason[order] = cost, reason
        return out_cost.reshape(where.shape), out_reason.reshape(where.shape)

    def planes(
        self,
        criterion: Criterion,
        axes: tuple[int, int],
        held: Sequence[Sequence[int]],
        rows: ArrayLike | None = None,
        cols: ArrayLike | None = None,
    ) -> list[tuple[FloatArray, NDArray[np.int64]]]:
        """Slices of the maps over two coordinates, in one pass over the blocks that hold them.

        Parameters
        ----------
        criterion : Criterion
        axes : tuple of int
            The coordinates ``(a, b)`` of the planes.
        held : sequence of index tuples
            One plane per tuple: an index per coordinate of the space (those of ``axes`` are
            ignored).
        rows, cols : array-like of int, optional
            The indices of coordinates a and b in the planes; every one by default.

        Returns
        -------
        list of (cost, reason)
            Per plane the cost and :meth:`MapBlock.any_reason`, (len(rows), len(cols)) each.
        """
        shape = self.space.shape
        a, b = axes
        rows = np.arange(shape[a]) if rows is None else np.asarray(rows, dtype=np.int64)
        cols = np.arange(shape[b]) if cols is None else np.asarray(cols, dtype=np.int64)
        ia, ib = np.meshgrid(rows, cols, indexing="ij")
        flat = [
            np.ravel_multi_index(
                [ia if i == a else ib if i == b else np.full_like(ia, index[i]) for i in range(len(shape))],
                shape,
            )
            for index in held
        ]
        cost, reason = self.at(
            criterion, np.stack(flat) if flat else np.zeros((0, *ia.shape), dtype=np.int64)
        )
        return list(zip(cost, reason, strict=True))

    def any_reason(self) -> NDArray[np.int64]:
        """Per base (space.shape): 0 if some configuration is feasible, else the furthest check
        reached; the whole map at once."""
        parts = [_any_reason(columns) for _, _, columns in self.reads(["feasible", "reason"])]
        return np.concatenate(parts).reshape(self.space.shape)


#: Bytes of results (the :class:`~baseplace.evaluation.Evaluation` arrays) one local pass of the
#: cost maps may hold: a long cycle's per-move arrays limit its pass to fewer steps.
PASS_BYTES = 64 * 2**20


def _steps_per_pass(problem: PlacementProblem, step: int) -> int:
    """Steps of :func:`~.remote.sweep_chunk` bases evaluated per configuration in one local pass:
    :data:`~.remote.READ_AHEAD_STEPS` (a core waits for the other at the end of each pass), fewer
    when a pass's results would pass :data:`PASS_BYTES` (three arrays per move and joint)."""
    per_base = 8 * problem.robot.n_joints * (3 * len(problem.task.moves) + 8)
    return int(np.clip(PASS_BYTES // (step * per_base), 1, READ_AHEAD_STEPS))


def cost_maps(
    problem: PlacementProblem,
    criterion: Criterion | None = None,
    progress: Progress = quiet,
    remote: Remote | None = None,
    store: str | Path | None = None,
) -> CostMaps:
    """Evaluate every base of the search space on every configuration (see :class:`CostMaps`).

    Parameters
    ----------
    problem : PlacementProblem
    criterion : Criterion, optional
        Gives the energy mode and joints of the maps (the problem's by default); the maps hold
        every criterion, :meth:`CostMaps.cost` picks one.
    progress : callable, optional
        ``progress(done, total, note)`` after each configuration's pass over a few steps of
        :func:`~.remote.sweep_chunk` bases (:func:`_steps_per_pass`).
    remote : Remote, optional
        A Dask cluster: the bases go there, ``remote.block`` of them per round trip; the maps
        are the same.
    store : path, optional
        A folder to stream the maps into (:class:`~.store.SweepStore`): memory stays bounded
        whatever the space's size, and a sweep stopped at any moment resumes there, with the same
        maps. The maps returned then read its files (block by block in :meth:`CostMaps.blocks`,
        :meth:`~CostMaps.best` and :meth:`~CostMaps.at`).

    Returns
    -------
    CostMaps
    """
    t0 = time.perf_counter()
    criterion = criterion or problem.criterion
    space = problem.space
    labels = configurations(problem.robot, problem.task)
    tasks = [replace(problem.task, configuration=label) for label in labels]
    run = local_evaluator() if remote is None else remote.evaluator()
    step = sweep_chunk(problem.robot, tasks[0])
    chunk = _steps_per_pass(problem, step) * step if remote is None else remote.block(problem.robot, tasks[0])
    k, n = len(labels), space.size
    columns: SweepStore | InMemory
    if store is not None:
        columns = SweepStore(store, problem, criterion, labels, step)
    else:
        columns = InMemory(
            {name: np.full((k, n), blank, dtype=dtype) for name, (dtype, blank) in ARRAYS.items()}
        )
    plain = criterion.with_kind("index-ed")
    for start in range(0, n, chunk):
        stop = min(start + chunk, n)
        if columns.is_done(start, stop):
            progress(stop, n, "bases evaluated (resumed)")
            continue
        bases = space.bases(space.unravel(np.arange(start, stop)))
        for c, task in enumerate(tasks):
            ev = run(problem.robot, task, bases, plain)
            columns.write(c, start, {name: getattr(ev, name) for name in ARRAYS})
            progress(start + (stop - start) * (c + 1) // k, n, "bases evaluated")
        columns.finish(start, stop)
    return CostMaps(space=space, labels=labels, columns=columns, wall_s=time.perf_counter() - t0)
