"""Whole turns of limited revolute joints along a path of points, compiled: the loop over points
depends on the previous point's choice, so numpy needs one pass (and several temporaries) per
point where this needs none."""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import FloatArray

#: Slack [rad] on a joint range when a turn is tried.
RANGE_TOLERANCE = 1e-9


@numba.njit(cache=True, nogil=True)
def carry_turns_in_place(
    q: FloatArray, low: FloatArray, high: FloatArray, limited: NDArray[np.bool_]
) -> None:
    """For each path (B) of points (P, n) in ``q`` (B, P, n), and each ``limited`` joint (n,),
    every point after the first takes, of its angle's turns nearest the previous point's (that
    one, and a turn either side), the one inside ``[low, high]`` nearest the previous angle; a
    joint with none inside, or a NaN, keeps its angle."""
    turn = 2.0 * math.pi
    for b in range(q.shape[0]):
        for p in range(1, q.shape[1]):
            for j in range(q.shape[2]):
                if not limited[j]:
                    continue
                previous, current = q[b, p - 1, j], q[b, p, j]
                nearest = current + turn * np.rint((previous - current) / turn)
                best, best_distance = current, math.inf
                for candidate in (nearest, nearest - turn, nearest + turn):
                    if low[j] - RANGE_TOLERANCE <= candidate <= high[j] + RANGE_TOLERANCE:
                        distance = abs(candidate - previous)
                        if distance < best_distance:
                            best, best_distance = candidate, distance
                if best_distance < math.inf:
                    q[b, p, j] = best
