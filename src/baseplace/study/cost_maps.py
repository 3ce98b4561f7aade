"""Every criterion over the whole search space: the exhaustive pass behind ``map`` and the optimum rows."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..evaluate import configurations
from ..kernels.reasons import Reason
from ..model.task import Criterion
from ..search import SearchSpace
from .problem import FloatArray, PlacementProblem, Progress, quiet
from .remote import READ_AHEAD_STEPS, Remote, local_evaluator, sweep_chunk
from .store import ARRAYS, SweepStore


@dataclass(frozen=True, eq=False)
class CostMaps:
    """Every criterion over the whole search space, per configuration.

    With ``configuration: auto`` a base's cost under a criterion is the lowest over the
    configurations feasible there, so one pass per configuration gives every criterion's map.

    Attributes
    ----------
    space : SearchSpace
    labels : tuple of str
        Configurations, length k.
    feasible : ndarray of bool, shape (k, *space.shape)
    reason : ndarray of int, shape (k, *space.shape)
    index_ed, energy_j, absolute_work_j, critic_torque_nm : ndarray, shape (k, *space.shape)
        NaN where infeasible.
    wall_s : float
        Time of the whole pass [s].
    """

    space: SearchSpace
    labels: tuple[str, ...]
    feasible: NDArray[np.bool_]
    reason: NDArray[np.int64]
    index_ed: FloatArray
    energy_j: FloatArray
    absolute_work_j: FloatArray
    critic_torque_nm: FloatArray
    wall_s: float

    @property
    def evaluations(self) -> int:
        return self.space.size

    def cost(self, criterion: Criterion) -> tuple[FloatArray, NDArray[np.intp]]:
        """Cost map (space.shape; inf where infeasible) and the configuration kept per base."""
        per = criterion.cost(self.index_ed, self.energy_j, self.critic_torque_nm)
        masked = np.where(self.feasible & np.isfinite(per), per, np.inf)
        choice = np.argmin(masked, axis=0)
        return np.take_along_axis(masked, choice[None], axis=0)[0], choice

    def take(self, values: FloatArray, choice: NDArray[np.intp]) -> FloatArray:
        """A per-configuration map (k, *shape) at the configuration kept per base."""
        return np.asarray(np.take_along_axis(values, choice[None], axis=0)[0], dtype=np.float64)

    def best(self, criterion: Criterion) -> tuple[FloatArray, float]:
        """The optimum base (d,) and its cost; NaN base and inf cost when none is feasible."""
        cost, _ = self.cost(criterion)
        flat = int(np.argmin(cost))
        if not np.isfinite(cost.flat[flat]):
            return np.full(self.space.dims, np.nan), float("inf")
        return self.space.bases(self.space.unravel(np.int64(flat))), float(cost.flat[flat])

    def any_reason(self) -> NDArray[np.int64]:
        """Per base: 0 if some configuration is feasible, else the furthest check reached."""
        stage = np.where(self.reason == Reason.NOT_FINITE, -1, self.reason)
        out = np.where(self.feasible.any(axis=0), 0, stage.max(axis=0))
        return np.where(out < 0, int(Reason.NOT_FINITE), out).astype(np.int64)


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
        maps. The maps returned are then memory maps of its files.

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
    disk = None if store is None else SweepStore(store, problem, criterion, labels, step)
    arrays: dict[str, NDArray[Any]]
    if disk is not None:
        arrays = dict(disk.arrays)
    else:
        arrays = {name: np.full((k, n), blank, dtype=dtype) for name, (dtype, blank) in ARRAYS.items()}
    plain = criterion.with_kind("index-ed")
    for start in range(0, n, chunk):
        stop = min(start + chunk, n)
        if disk is not None and disk.is_done(start, stop):
            progress(stop, n, "bases evaluated (resumed)")
            continue
        bases = space.bases(space.unravel(np.arange(start, stop)))
        for c, task in enumerate(tasks):
            ev = run(problem.robot, task, bases, plain)
            for name, array in arrays.items():
                array[c, start:stop] = getattr(ev, name)
            progress(start + (stop - start) * (c + 1) // k, n, "bases evaluated")
        if disk is not None:
            disk.finish(start, stop)
    shape = (k, *space.shape)
    return CostMaps(
        space=space,
        labels=labels,
        wall_s=time.perf_counter() - t0,
        **{name: array.reshape(shape) for name, array in arrays.items()},
    )
