"""Sweeps too large for one machine, on Dask.

The batched evaluator is a pure function of (robot, task, bases, criterion), so a sweep splits into
independent chunks of bases. Dask schedules them: on a laptop with its default threaded scheduler
(the dynamics kernel releases the GIL), or on a cluster through a ``dask.distributed.Client``.
Nothing here is a scheduler of our own.

Example
-------
>>> from dask.distributed import Client  # doctest: +SKIP
>>> client = Client("tcp://scheduler:8786")  # doctest: +SKIP
>>> ev = evaluate_on_dask(robot, task, bases, client=client, chunk_size=100_000)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .evaluate import chunk_bases, evaluate
from .evaluation import Evaluation
from .kernels.chain import FloatArray
from .model.robot import RobotModel
from .model.task import Criterion, Task

#: Evaluator chunks (:func:`~baseplace.evaluate.chunk_bases`) per Dask task: a second or more of
#: work, enough to amortise a task's scheduling and transfer.
TASK_CHUNKS = 10


def task_bases(robot: RobotModel, task: Task) -> int:
    """Bases per Dask task: :data:`TASK_CHUNKS` whole chunks of the evaluator."""
    return TASK_CHUNKS * chunk_bases(robot, task)


def evaluate_on_dask(
    robot: RobotModel,
    task: Task,
    bases: ArrayLike,
    criterion: Criterion | None = None,
    *,
    client: Any = None,
    chunk_size: int | None = None,
    **options: int,
) -> Evaluation:
    """:func:`~baseplace.evaluate.evaluate`, with chunks of bases run as Dask tasks.

    Parameters
    ----------
    robot, task, bases, criterion
        As for :func:`~baseplace.evaluate.evaluate`; ``bases`` has shape (N, 3) or (N, 4).
    client : dask.distributed.Client, optional
        Where to run; Dask's default scheduler when None.
    chunk_size : int, optional
        Bases per Dask task; :func:`task_bases` by default.
    **options
        Passed to :func:`~baseplace.evaluate.evaluate` (``n_nodes``, ``chunk_size`` inside a task is
        the evaluator's own memory bound).

    Returns
    -------
    Evaluation
        The same arrays, in the same order, as one call to ``evaluate`` would give.
    """
    from dask.base import compute
    from dask.delayed import delayed

    base_arr = np.asarray(bases, dtype=float)
    if chunk_size is None:
        chunk_size = task_bases(robot, task)
    if chunk_size < 1:
        raise ValueError("chunk_size must be at least 1")
    chunks = [base_arr[i : i + chunk_size] for i in range(0, len(base_arr), chunk_size)]
    if not chunks:
        return evaluate(robot, task, base_arr, criterion, **options)
    if client is None:
        tasks = [delayed(evaluate)(robot, task, c, criterion, **options) for c in chunks]
        parts = list(compute(*tasks))
    else:
        # send the model and task once to every worker, not once per chunk; under keys of this
        # call's own (hash=False): content-hashed keys are shared with an earlier call's, whose
        # release would delete the data this call's tasks need ("lost dependencies")
        robot_f, task_f = client.scatter([robot, task], broadcast=True, hash=False)
        futures = [
            client.submit(evaluate, robot_f, task_f, c, criterion, pure=False, **options) for c in chunks
        ]
        parts = client.gather(futures)
    return Evaluation.concatenate(parts)


def dask_objective(
    robot: RobotModel,
    task: Task,
    criterion: Criterion | None = None,
    *,
    client: Any = None,
    chunk_size: int | None = None,
) -> Callable[[FloatArray], FloatArray]:
    """A batched cost function ``bases (N, d) -> cost (N,)`` whose batches run on Dask.

    Give it to the exhaustive search with a large chunk, so that each call spreads over the cluster.
    """

    def objective(bases: FloatArray) -> FloatArray:
        return evaluate_on_dask(robot, task, bases, criterion, client=client, chunk_size=chunk_size).cost

    return objective
