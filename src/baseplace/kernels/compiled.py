"""One batch loop compiled twice: on one thread for small batches, over all threads for large ones.

Numba's on-disk cache files a compiled function under its Python function's qualified name and
line, not under the ``parallel`` flag: two ``njit`` wrappers of the same function, one with
``parallel=True``, would share one cache entry, and whichever was compiled first would be loaded
for both (a "parallel" kernel that never starts a thread, or a serial one that wakes them all).
:func:`serial_and_parallel` compiles two copies of the function under distinct names instead.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

import numba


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
