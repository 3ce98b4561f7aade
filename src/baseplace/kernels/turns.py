"""Whole turns of limited revolute joints, compiled: into the range at one point, and along a
path of points, where the loop over points depends on the previous point's choice (numpy needs
one pass, and several temporaries, per point where this needs none)."""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import FloatArray

#: Slack [rad] on a joint range when a turn is tried.
RANGE_TOLERANCE = 1e-9


@numba.njit(cache=True, nogil=True)
def fit_turns_in_place(
    q: FloatArray, low: FloatArray, high: FloatArray, limited: NDArray[np.bool_], within: NDArray[np.bool_]
) -> None:
    """For each joint vector of ``q`` (B, n), every ``limited`` joint takes the turn of its angle
    nearest the middle of ``[low, high]``; ``within`` (B,) says whether every joint then lies in
    its range (to :data:`RANGE_TOLERANCE`; a NaN counts as inside). Compiled because every IK
    call of a sweep does it: as numpy, it took ten passes over each chunk's solutions."""
    turn = 2.0 * math.pi
    for b in range(q.shape[0]):
        inside = True
        for j in range(q.shape[1]):
            angle = q[b, j]
            if limited[j]:
                middle = 0.5 * (low[j] + high[j])
                angle = angle - turn * np.rint((angle - middle) / turn)
                q[b, j] = angle
            if not (low[j] - RANGE_TOLERANCE <= angle <= high[j] + RANGE_TOLERANCE or math.isnan(angle)):
                inside = False
        within[b] = inside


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


@numba.njit(cache=True, nogil=True)
def first_joint_outside(q: FloatArray, low: FloatArray, high: FloatArray, joint: NDArray[np.int64]) -> None:
    """For each path (B) of points (P, n) in ``q`` (B, P, n), the lowest-numbered joint outside
    ``[low, high]`` (to :data:`RANGE_TOLERANCE`) at any point, or -1, into ``joint`` (B,). A
    NaN is not outside."""
    for b in range(q.shape[0]):
        joint[b] = -1
        for j in range(q.shape[2]):
            for p in range(q.shape[1]):
                angle = q[b, p, j]
                if angle < low[j] - RANGE_TOLERANCE or angle > high[j] + RANGE_TOLERANCE:
                    joint[b] = j
                    break
            if joint[b] >= 0:
                break
