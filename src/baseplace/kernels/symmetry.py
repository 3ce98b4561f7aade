"""Exact yaw symmetry: when joint 1 turns about the vertical through the base origin, a base's
yaw only adds to joint 1, and bases that differ by their yaw alone move the arm alike in the world,
so their dynamics are computed once."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .chain import REVOLUTE, Chain, FloatArray
from .spatial import wrap_angle


def turns_about_base_vertical(chain: Chain, tol: float = 1e-12) -> bool:
    """Whether joint 1 is revolute about the base's z axis through its origin: then a base yaw
    only adds to joint 1, and the arm's world motion (its dynamics) is the same at every yaw."""
    if chain.n_joints == 0 or chain.joint_type[0] != REVOLUTE:
        return False
    rotation, translation = chain.joint_rotation[0], chain.joint_translation[0]
    return bool(abs(rotation[2, 2] - 1.0) <= tol and np.all(np.abs(translation[:2]) <= tol))


#: Joint angles [rad] closer than this count as the same when bases share their dynamics.
SAME_ANGLE_RAD = 1e-12


def yaw_sources(
    bases: FloatArray, q_start: FloatArray, delta: FloatArray, revolute: NDArray[np.bool_]
) -> NDArray[np.intp]:
    """For each base (N,), the first base of the chunk whose dynamics it shares (itself if none).

    Two bases share their dynamics when they stand at the same (x, y, z) and, on every
    configuration, joints 2..n start at the same angles (revolute ones up to whole turns) and
    every joint moves by the same amount over every move: then only joint 1's angle differs, by the
    yaw, and the arm moves the same way in the world (the robot must turn its joint 1 about the
    vertical through the base origin). A limited joint that takes another turn at some yaw, or a
    configuration reachable at one yaw only, makes the bases differ.
    """
    n = len(bases)
    if bases.shape[1] < 4 or n < 2:
        return np.arange(n)
    _, first, group = np.unique(bases[:, :3], axis=0, return_index=True, return_inverse=True)
    reference = first[group.ravel()]
    start_gap = q_start[..., 1:] - q_start[reference][..., 1:]
    start_gap = np.where(revolute[1:], wrap_angle(start_gap), start_gap)
    mine = np.concatenate([q_start, delta], axis=-1).reshape(n, -1)
    gaps = np.concatenate([start_gap, delta - delta[reference]], axis=-1).reshape(n, -1)
    close = np.abs(np.nan_to_num(gaps, nan=0.0)) <= SAME_ANGLE_RAD
    alike = np.isnan(mine) == np.isnan(mine[reference])  # the same configurations unsolved
    return np.where(close.all(axis=-1) & alike.all(axis=-1), reference, np.arange(n))
