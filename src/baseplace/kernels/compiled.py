"""How the compiled kernels use the cores: one batch loop compiled serial and parallel, and
batches spread over Python threads.

Numba's on-disk cache files a compiled function under its Python function's qualified name and
line, not under the ``parallel`` flag: two ``njit`` wrappers of the same function, one with
``parallel=True``, would share one cache entry, and whichever was compiled first would be loaded
for both (a "parallel" kernel that never starts a thread, or a serial one that wakes them all).
:func:`serial_and_parallel` compiles two copies of the function under distinct names instead.
"""

from __future__ import annotations

import os
import threading
import types
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar, cast

import numba
from numba.np.ufunc.parallel import threading_layer

T = TypeVar("T")
R = TypeVar("R")


def serial_and_parallel(fn: Callable[..., Any], **options: Any) -> tuple[Any, Any]:
    """Two numba dispatchers of ``fn`` (whose batch loop is a ``numba.prange``): serial, parallel.

    Parameters
    ----------
    fn : callable
        A plain Python function that numba can compile; its ``prange`` runs as ``range`` in the
        serial copy.
    **options
        ``numba.njit`` options of both copies (``cache=True`` is the point).

    Returns
    -------
    serial, parallel : numba dispatchers
    """
    compiled = []
    for suffix, parallel in (("serial", False), ("parallel", True)):
        copy = types.FunctionType(fn.__code__, fn.__globals__, f"{fn.__name__}_{suffix}", fn.__defaults__)
        copy.__qualname__ = f"{fn.__qualname__}_{suffix}"
        copy.__module__ = fn.__module__
        copy.__doc__ = fn.__doc__
        compiled.append(numba.njit(parallel=parallel, **options)(copy))
    return compiled[0], compiled[1]


def thread_count() -> int:
    """Threads the compiled kernels may use (numba's setting, ``NUMBA_NUM_THREADS`` by default)."""
    return int(numba.get_num_threads())


_POOLS: dict[int, ThreadPoolExecutor] = {}
_POOLS_LOCK = threading.Lock()
_WORKER = threading.local()  # .unstarted: the items of its map_on_threads call not begun yet


_SERIAL_ONLY = False  # a forked child of a process that started numba's threads


def _after_fork_in_child() -> None:
    """A forked child has none of the pools' threads, and maybe a lock held by one of them. Nor
    can it start numba's threads again when its parent had started them (GNU OpenMP is not
    fork-safe: numba would end the process), so its kernels all run their serial copies."""
    global _POOLS_LOCK, _SERIAL_ONLY
    _POOLS.clear()
    _POOLS_LOCK = threading.Lock()
    try:
        cast(Callable[[], str], threading_layer)()  # ValueError until they are started
    except ValueError:  # the parent never started them
        return
    _SERIAL_ONLY = True


os.register_at_fork(after_in_child=_after_fork_in_child)


def spread(work: int, threshold: int) -> bool:
    """Whether a batch of ``work`` items should run on the parallel copy of a kernel.

    When it is at least ``threshold``, and this thread is not one of :func:`map_on_threads`'
    workers, whose batches run side by side, each on one thread, except the last ones: once no
    item is left to start, a worker's kernels take the threads that the others leave idle as
    they finish, so that a pass does not end on one busy core. Never in a forked child of a
    process that started numba's threads.
    """
    if work < threshold or _SERIAL_ONLY:
        return False
    unstarted = getattr(_WORKER, "unstarted", None)
    return unstarted is None or unstarted[0] == 0


def _as_worker(fn: Callable[[T], R], unstarted: list[int]) -> Callable[[T], R]:
    def run(item: T) -> R:
        with _POOLS_LOCK:
            unstarted[0] -= 1
        _WORKER.unstarted = unstarted
        try:
            return fn(item)
        finally:
            _WORKER.unstarted = None

    return run


def map_on_threads(fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
    """``[fn(item) for item in items]``, run on :func:`thread_count` Python threads.

    For batches that each go through numpy and compiled (``nogil``) kernels: a whole batch per
    thread keeps both cores busy through the numpy steps too, where numba's ``prange`` inside one
    batch leaves them serial. Inside a worker every kernel runs its serial copy until the last
    items (:func:`spread`), and a call of this function runs its items there, one after another.
    The results come in the order of ``items``, each computed exactly as on one thread (the
    serial and parallel copies of a kernel give the same bits).
    """
    threads = thread_count()
    if threads < 2 or len(items) < 2 or getattr(_WORKER, "unstarted", None) is not None:
        return [fn(item) for item in items]
    with _POOLS_LOCK:
        if threads not in _POOLS:
            _POOLS[threads] = ThreadPoolExecutor(threads, thread_name_prefix="baseplace")
        pool = _POOLS[threads]
    return list(pool.map(_as_worker(fn, [len(items)]), items))
