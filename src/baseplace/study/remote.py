"""Exhaustive passes on Dask (``--dask ADDRESS`` or ``--dask local``; ``connect`` in Python).

The chunks of bases go through :mod:`baseplace.distributed` (one ``client.submit`` per chunk, the
results gathered in order), so a run on Dask gives the same numbers as a run in this process. Dask
is imported only when a run asks for it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..distributed import TASK_CHUNKS, dask_objective, evaluate_on_dask
from ..evaluate import chunk_bases, evaluate, make_objective
from ..evaluation import Evaluation
from ..model.robot import RobotModel
from ..model.task import Criterion, Task
from ..search import SearchSpace
from .problem import FloatArray, InputError, PlacementProblem

#: ``--dask local``: a cluster of worker processes on this machine, for this run only.
LOCAL = "local"
#: Evaluator chunks (:func:`~baseplace.evaluate.chunk_bases`) per step of a sweep in this process:
#: one objective call of the exhaustive search, and the unit a stored sweep is resumed by.
SWEEP_CHUNKS = 8
#: Steps of an exhaustive search, or of the cost maps, in this process evaluated in one pass over
#: the threads: a pass ends when its last thread does, so fewer, longer passes leave a core idle
#: less often. The search keeps only the costs; the maps go into their arrays (or the store) at
#: the end of each pass, so a stopped sweep loses at most this many steps.
READ_AHEAD_STEPS = 4
#: Dask tasks per worker thread in one round trip: keeps every worker busy while a round ends.
TASKS_PER_THREAD = 2
#: Longest wait [s] for a scheduler to answer.
CONNECT_TIMEOUT_S = 3.0
#: Longest wait [s] for a scheduler's first worker.
WORKER_TIMEOUT_S = 10.0

Evaluator = Callable[[RobotModel, Task, FloatArray, Criterion], Evaluation]


def sweep_chunk(robot: RobotModel, task: Task) -> int:
    """Bases per step of a sweep over the whole space: :data:`SWEEP_CHUNKS` evaluator chunks."""
    return SWEEP_CHUNKS * chunk_bases(robot, task)


@dataclass(frozen=True, eq=False)
class Remote:
    """Where an exhaustive pass runs: a ``dask.distributed.Client``.

    Attributes
    ----------
    client : dask.distributed.Client
    address : str
        As given to ``--dask``.
    threads : int
        Worker threads of the cluster when the run started.
    task_chunks : int
        Evaluator chunks per Dask task.

    Notes
    -----
    The evaluator works through its bases :func:`~baseplace.evaluate.chunk_bases` at a time, and
    a base's absolute work can differ in the last bit with the other bases of its chunk
    (vectorised sums). So that a run on Dask gives the very numbers of a local run, every Dask
    task and every round trip starts at a multiple of that chunk, as the local passes do.
    """

    client: Any
    address: str
    threads: int
    task_chunks: int = TASK_CHUNKS

    def task_size(self, robot: RobotModel, task: Task) -> int:
        """Bases per Dask task: ``task_chunks`` whole chunks of the evaluator."""
        return max(self.task_chunks, 1) * chunk_bases(robot, task)

    def block(self, robot: RobotModel, task: Task) -> int:
        """Bases per round trip to the cluster: a few tasks for every worker thread, in whole
        tasks and whole steps of a local sweep."""
        task_size = self.task_size(robot, task)
        unit = math.lcm(task_size, sweep_chunk(robot, task))
        wanted = task_size * max(self.threads, 1) * TASKS_PER_THREAD
        return -(-wanted // unit) * unit

    def evaluator(self) -> Evaluator:
        """:func:`~baseplace.evaluate.evaluate`, its chunks run on the cluster."""

        def run(robot: RobotModel, task: Task, bases: FloatArray, criterion: Criterion) -> Evaluation:
            size = self.task_size(robot, task)
            return evaluate_on_dask(robot, task, bases, criterion, client=self.client, chunk_size=size)

        return run

    def grid_objective(
        self, problem: PlacementProblem, criterion: Criterion, start: int = 0
    ) -> Callable[[FloatArray], FloatArray]:
        """The exhaustive search's objective on the cluster (see :class:`ReadAhead`), for a search
        that asks for the bases from flat index ``start`` on (a resumed one)."""
        robot, task = problem.robot, problem.task
        size = self.task_size(robot, task)
        objective = dask_objective(robot, task, criterion, client=self.client, chunk_size=size)
        return ReadAhead(objective, problem.space, self.block(robot, task), start)


def local_grid_objective(
    problem: PlacementProblem, criterion: Criterion, start: int = 0
) -> Callable[[FloatArray], FloatArray]:
    """The exhaustive search's objective in this process: :data:`READ_AHEAD_STEPS` of its steps
    at a time (see :class:`ReadAhead`), from flat index ``start`` on (a resumed search)."""
    robot, task = problem.robot, problem.task
    block = READ_AHEAD_STEPS * sweep_chunk(robot, task)
    return ReadAhead(make_objective(robot, task, criterion), problem.space, block, start)


def local_evaluator() -> Evaluator:
    """:func:`~baseplace.evaluate.evaluate` in this process."""

    def run(robot: RobotModel, task: Task, bases: FloatArray, criterion: Criterion) -> Evaluation:
        return evaluate(robot, task, bases, criterion)

    return run


class ReadAhead:
    """An objective for the exhaustive search that evaluates ``block`` bases ahead.

    The exhaustive search asks for the space's bases in C order, a few thousand at a time; this
    evaluates the next ``block`` of them in one call of ``objective`` (one that spreads over a
    cluster) and answers the search's calls from them, so that the search itself (its chunks,
    iterations and history) is the same as in one process. A call for other bases than the next
    ones is passed straight to ``objective``.
    """

    def __init__(
        self, objective: Callable[[FloatArray], FloatArray], space: SearchSpace, block: int, start: int = 0
    ):
        if block < 1:
            raise ValueError("block must be at least 1")
        self.objective, self.space, self.block = objective, space, block
        self._start = start  # flat index of the first base held
        self._bases: FloatArray = np.zeros((0, space.dims))
        self._costs: FloatArray = np.zeros(0)
        self._next = start  # flat index of the base the search should ask for next

    def __call__(self, bases: FloatArray) -> FloatArray:
        arr = np.asarray(bases, dtype=float)
        stop = self._next + len(arr)
        if self._start + len(self._costs) < stop <= self.space.size:
            self._read_on(stop)
        lo, hi = self._next - self._start, stop - self._start
        if hi <= len(self._costs) and np.array_equal(arr, self._bases[lo:hi]):
            self._next = stop
            return self._costs[lo:hi].copy()
        return np.asarray(self.objective(arr), dtype=float)

    def _read_on(self, stop: int) -> None:
        """Keep the bases not asked for yet, and evaluate the next ones up to ``stop`` at least."""
        keep = self._next - self._start
        start = self._start + len(self._costs)
        stop = max(stop, min(self._next + self.block, self.space.size))
        bases = self.space.bases(self.space.unravel(np.arange(start, stop)))
        costs = np.asarray(self.objective(bases), dtype=float)
        self._bases = np.concatenate([self._bases[keep:], bases])
        self._costs = np.concatenate([self._costs[keep:], costs])
        self._start = self._next


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _probe(address: str, timeout: float) -> None:
    """Raise :class:`InputError` unless a scheduler answers at ``address`` within ``timeout`` [s].

    A connection of its own: ``Client(address, timeout=...)`` would keep that timeout for its
    later calls too (a broadcast to a large cluster may well take longer).
    """
    import asyncio

    from distributed.comm.core import connect as open_comm
    from distributed.security import Security

    async def knock() -> None:
        comm = await open_comm(address, timeout=timeout, **Security().get_connection_args("client"))
        await comm.close()

    try:
        asyncio.run(knock())
    except ValueError as exc:  # not an address: no port, an unknown scheme
        raise InputError("--dask", "", f"{address!r} is not a scheduler address ({exc})") from None
    except Exception as exc:  # refused, timed out, unknown host, TLS not configured
        raise InputError("--dask", "", f"cannot reach {address}: {exc}") from None


@contextmanager
def connect(address: str | None) -> Iterator[Remote | None]:
    """The cluster ``--dask`` names for the duration of a run (None without ``--dask``).

    ``local`` starts a ``LocalCluster`` of one single-threaded worker process per core and closes
    it at the end; any other value is a scheduler's address (``tcp://host:8786``). A scheduler
    that does not answer within :data:`CONNECT_TIMEOUT_S`, or has no worker, raises
    :class:`InputError`.
    """
    if address is None:
        yield None
        return
    from dask.distributed import Client, LocalCluster

    with ExitStack() as stack:
        if address == LOCAL:
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=_cores(),
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    # one core per worker process: its evaluator takes no threads of its own
                    env={"NUMBA_NUM_THREADS": "1"},
                )
            )
            client = stack.enter_context(Client(cluster))
        else:
            _probe(address, CONNECT_TIMEOUT_S)
            client = stack.enter_context(Client(address))
            try:
                client.wait_for_workers(1, timeout=WORKER_TIMEOUT_S)
            except (OSError, TimeoutError):
                raise InputError(
                    "--dask", "", f"the scheduler at {address} has no worker (waited {WORKER_TIMEOUT_S:g} s)"
                ) from None
        from distributed.client import FutureCancelledError
        from distributed.scheduler import KilledWorker

        threads = sum(client.nthreads().values())
        try:
            yield Remote(client=client, address=address, threads=threads)
        except (OSError, TimeoutError, FutureCancelledError, KilledWorker) as exc:
            # the cluster, not the task: a worker died, the scheduler went away
            where = "the local cluster" if address == LOCAL else address
            raise InputError("--dask", "", f"the run on {where} failed: {type(exc).__name__}: {exc}") from exc
