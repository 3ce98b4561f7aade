"""An ant colony's picks from one coordinate's pheromone, compiled.

PACS picks a value about 1,500 times in a 500-evaluation run, each pick a scan of one
coordinate's pheromone (a few hundred values). As numpy, every pick took four array calls; these
loops take one call. The random numbers are drawn by the caller, in the same order as before,
so a seeded run is unchanged; the sums run in numpy's order (``cumsum`` adds left to right), so
a pick is the same value to the last bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray


@numba.njit(cache=True, nogil=True)
def greatest_values(tau: NDArray[np.float64]) -> tuple[int, int]:
    """The first index of the largest value of ``tau`` (n,), and how many values equal it;
    ``(-1, 0)`` for no values or a NaN among them."""
    first, ties = -1, 0
    best = -math.inf
    for j in range(len(tau)):
        value = tau[j]
        if math.isnan(value):
            return -1, 0
        if ties == 0 or value > best:
            best, first, ties = value, j, 1
        elif value == best:
            ties += 1
    return first, ties


@numba.njit(cache=True, nogil=True)
def nth_greatest(tau: NDArray[np.float64], nth: int) -> int:
    """The index of the ``nth`` (from 0, left to right) of the values equal to the largest."""
    best = tau.max()
    seen = 0
    for j in range(tau.shape[0]):
        if tau[j] == best:
            if seen == nth:
                return j
            seen += 1
    return -1  # nth is at least the number of ties: the caller's error


@numba.njit(cache=True, nogil=True)
def roulette(tau: NDArray[np.float64], u: float) -> int:
    """The value drawn with probability ``tau[j] / sum(tau)`` by the uniform number ``u`` in
    [0, 1): the first ``j`` whose running sum exceeds ``u * sum(tau)`` (the last value if rounding
    leaves none); -1 for no values or a NaN among them."""
    n = len(tau)
    total = 0.0
    for j in range(n):
        total += tau[j]
    if n == 0 or math.isnan(total):
        return -1
    threshold = u * total
    running = 0.0
    for j in range(n):
        running += tau[j]
        if running > threshold:
            return j
    return n - 1
