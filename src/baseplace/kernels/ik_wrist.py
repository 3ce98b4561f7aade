"""Closed-form inverse kinematics of the wrist point for a column–shoulder–elbow arm.

The geometry is the paper's (modified DH rows 1–4): joint 1 about the vertical column of height
``shoulder_height``, joint 2 the shoulder, an upper arm of length ``upper_arm`` along x2, joint 3 the
elbow, and a forearm of length ``forearm`` along -y3 to the wrist centre. In the arm's vertical plane
(reach ``r`` along joint 1's heading, height ``h`` above the shoulder)::

    r = upper_arm cos(q2) + forearm sin(q2 + q3)
    h = upper_arm sin(q2) - forearm cos(q2 + q3)

so ``q3 = pi/2`` stretches the arm. Four branches: shoulder ``front`` (joint 1 heads towards the
point) or ``back`` (heads away, reaching over), each with elbow ``up`` or ``down`` (the elbow above
or below the shoulder–wrist line).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike

from .chain import FloatArray
from .frames import wrap

WRIST_BRANCHES = ("front-up", "front-down", "back-up", "back-down")


@numba.njit(cache=True, nogil=True)
def _wrist_points(
    points: FloatArray,
    shoulder_height: float,
    upper_arm: float,
    forearm: float,
    out: FloatArray,
    reach: np.ndarray,
) -> None:
    """:func:`wrist_point_ik` of points (P, 3) into ``out`` (P, 4, 3) and ``reach`` (P, 4)."""
    for i in range(points.shape[0]):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        horizontal = math.hypot(x, y)
        height = z - shoulder_height
        heading = math.atan2(y, x)
        # sin(q3) from the law of cosines on the shoulder–elbow–wrist triangle
        s3 = (horizontal**2 + height**2 - upper_arm**2 - forearm**2) / (2 * upper_arm * forearm)
        # a hair of tolerance keeps points exactly at full stretch reachable
        reachable = abs(s3) <= 1.0 + 1e-12
        q3_a = math.asin(min(max(s3, -1.0), 1.0))  # cos(q3) >= 0
        q3_b = math.pi - q3_a  # cos(q3) <= 0
        # front: reach r = +horizontal; back: joint 1 turned by pi, r = -horizontal. Elbow up
        # <=> cross(wrist, elbow) has the sign of the reach, which is cos(q3) > 0 at the front.
        for branch in range(4):
            q1 = heading if branch < 2 else heading + math.pi
            r = horizontal if branch < 2 else -horizontal
            q3 = q3_a if branch == 0 or branch == 3 else q3_b
            a = upper_arm + forearm * math.sin(q3)
            b = forearm * math.cos(q3)
            q2 = math.atan2(height, r) - math.atan2(-b, a)  # (r, h) is (a, -b) rotated by q2
            reach[i, branch] = reachable
            for j, angle in enumerate((q1, q2, q3)):
                out[i, branch, j] = wrap(angle) if reachable else np.nan


def wrist_point_ik(
    points: ArrayLike, shoulder_height: float, upper_arm: float, forearm: float
) -> tuple[FloatArray, np.ndarray]:
    """Joint angles 1–3 that put the wrist centre at ``points``, on every branch.

    Parameters
    ----------
    points : array-like, shape (..., 3)
        Wrist-centre positions in the base frame [m].
    shoulder_height, upper_arm, forearm : float
        Arm dimensions [m].

    Returns
    -------
    q : ndarray, shape (..., 4, 3)
        Joint angles [rad] for the branches in :data:`WRIST_BRANCHES` order; NaN where unreachable.
    reachable : ndarray of bool, shape (..., 4)
    """
    p = np.asarray(points, dtype=float)
    flat = np.ascontiguousarray(p.reshape(-1, 3))
    out = np.empty((len(flat), 4, 3))
    reach = np.empty((len(flat), 4), dtype=np.bool_)
    _wrist_points(flat, float(shoulder_height), float(upper_arm), float(forearm), out, reach)
    return out.reshape(*p.shape[:-1], 4, 3), reach.reshape(*p.shape[:-1], 4)
