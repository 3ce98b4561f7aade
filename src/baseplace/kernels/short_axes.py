"""Reductions over a short axis (joints, configurations, moves) of a large batch.

numpy reduces an axis of a few elements one output element at a time: ``a.max(-1)`` over the 6
joints of 1,924 bases x 4 configurations takes ~390 us here, where five elementwise ``maximum``
passes over the joints' slices take ~25 us. The evaluator's small reductions, done once per chunk
of bases while the other threads wait for the interpreter, go through these instead. A small
array (a search's step of a few bases) is reduced by numpy directly: there the passes' calls would
cost more than they save.
"""

from __future__ import annotations

import numpy as np

#: Arrays of at most this many elements are reduced by ``ufunc.reduce`` itself.
SMALL = 4096


def reduce_short(ufunc: np.ufunc, a: np.ndarray, axis: int) -> np.ndarray:
    """``ufunc.reduce(a, axis)`` as elementwise ``ufunc`` passes over the axis' slices.

    Parameters
    ----------
    ufunc : numpy.ufunc
        A binary ufunc (``np.maximum``, ``np.minimum``, ``np.logical_or`` ...).
    a : ndarray
        Non-empty along ``axis``.
    axis : int

    Returns
    -------
    ndarray
        ``a``'s shape without ``axis``; the same values as ``ufunc.reduce`` (NaN propagates
        through ``np.maximum`` as through ``a.max``).
    """
    a = np.asarray(a)
    if a.size <= SMALL:
        return np.asarray(ufunc.reduce(a, axis=axis))
    slices = np.moveaxis(a, axis, 0)
    out = np.array(slices[0], copy=True)
    for part in slices[1:]:
        ufunc(out, part, out=out)
    return out


def largest(a: np.ndarray, axis: int = -1) -> np.ndarray:
    """``a.max(axis)`` over a short axis."""
    return reduce_short(np.maximum, a, axis)


def all_along(a: np.ndarray, axis: int = -1) -> np.ndarray:
    """``a.all(axis)`` of a boolean array over a short axis."""
    return reduce_short(np.logical_and, a, axis)
