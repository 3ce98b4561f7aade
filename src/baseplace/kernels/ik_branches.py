"""The branch of numeric IK solutions, in compiled code: the signs of the arm's geometry that
name its configuration (shoulder, elbow, wrist; defined in :mod:`baseplace.model.ik_labels`).

The numeric solver finds thousands of solutions per batch of targets; labelling them through
numpy's forward kinematics took 5-23% of its time on the arms of the benchmark. Here each
solution's joint axes and origins come from the solver's own forward pass
(:func:`~baseplace.kernels.ik_levenberg.tool_and_jacobian`), a few hundred flops per solution.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import Chain, FloatArray
from .ik_levenberg import ChainArrays, chain_arrays, tool_and_jacobian


@numba.njit(cache=True, nogil=True, inline="always")
def _dot(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    return a0 * b0 + a1 * b1 + a2 * b2


@numba.njit(cache=True, nogil=True)
def _frames(
    q: FloatArray, joints: NDArray[np.int64], arrays: ChainArrays, z: FloatArray, o: FloatArray
) -> None:
    """Axis ``z`` and origin ``o`` (J, 3) of each of the ``joints`` at ``q``, and in row J of ``o``
    the tool point, in the base frame (a prismatic joint's origin moved along its axis, as in
    :func:`~baseplace.kernels.kinematics.forward_kinematics`)."""
    offset, place_r, place_p, prismatic, tool_r, tool_p = arrays
    n = q.shape[0]
    rot, pos, jac, axes = np.empty((3, 3)), np.empty(3), np.empty((6, n)), np.empty((n, 6))
    tool_and_jacobian(q, offset, place_r, place_p, prismatic, tool_r, tool_p, rot, pos, jac, axes)
    for a in range(joints.shape[0]):
        i = joints[a]
        travel = q[i] + offset[i] if prismatic[i] else 0.0
        for c in range(3):
            z[a, c] = axes[i, c]
            o[a, c] = axes[i, 3 + c] + travel * axes[i, c]
    for c in range(3):
        o[joints.shape[0], c] = pos[c]


# numpy's error model: a degenerate elbow (the wrist on joint 2's axis) divides by zero into NaN,
# a sign that is not negative, as in numpy, rather than raising
@numba.njit(cache=True, nogil=True, error_model="numpy")
def _branch_codes(
    q: FloatArray,
    joints: NDArray[np.int64],
    signs: NDArray[np.bool_],
    arrays: ChainArrays,
    out: NDArray[np.int64],
) -> None:
    """The branch code of each solution q (M, n) into ``out`` (M,); ``signs`` is (shoulder,
    elbow, wrist, planar arm)."""
    shoulder, elbow, wrist, planar = signs[0], signs[1], signs[2], signs[3]
    n_joints = joints.shape[0]
    z, o = np.empty((n_joints, 3)), np.empty((n_joints + 1, 3))
    w = 4 if n_joints >= 5 else n_joints  # the wrist point: joint 5's origin, else the tool
    for m in range(q.shape[0]):
        _frames(q[m], joints, arrays, z, o)
        code = 0
        if shoulder:
            c0 = z[0, 1] * z[1, 2] - z[0, 2] * z[1, 1]
            c1 = z[0, 2] * z[1, 0] - z[0, 0] * z[1, 2]
            c2 = z[0, 0] * z[1, 1] - z[0, 1] * z[1, 0]
            ahead = _dot(o[w, 0] - o[0, 0], o[w, 1] - o[0, 1], o[w, 2] - o[0, 2], c0, c1, c2)
            code = 2 * code + (1 if ahead < 0 else 0)
        if elbow:
            # in the arm's plane (square to joint 2's axis); its end is joint 4's origin on a
            # planar arm, else the wrist point
            end = 3 if planar else w
            l0, l1, l2 = o[end, 0] - o[1, 0], o[end, 1] - o[1, 1], o[end, 2] - o[1, 2]
            e0, e1, e2 = o[2, 0] - o[1, 0], o[2, 1] - o[1, 1], o[2, 2] - o[1, 2]
            along_l = _dot(l0, l1, l2, z[1, 0], z[1, 1], z[1, 2])
            along_e = _dot(e0, e1, e2, z[1, 0], z[1, 1], z[1, 2])
            l0, l1, l2 = l0 - along_l * z[1, 0], l1 - along_l * z[1, 1], l2 - along_l * z[1, 2]
            e0, e1, e2 = e0 - along_e * z[1, 0], e1 - along_e * z[1, 1], e2 - along_e * z[1, 2]
            along = _dot(e0, e1, e2, l0, l1, l2) / _dot(l0, l1, l2, l0, l1, l2)
            above = _dot(e0 - along * l0, e1 - along * l1, e2 - along * l2, z[0, 0], z[0, 1], z[0, 2])
            code = 2 * code + (1 if above < 0 else 0)
        if wrist:
            c0 = z[3, 1] * z[5, 2] - z[3, 2] * z[5, 1]
            c1 = z[3, 2] * z[5, 0] - z[3, 0] * z[5, 2]
            c2 = z[3, 0] * z[5, 1] - z[3, 1] * z[5, 0]
            flip = _dot(c0, c1, c2, z[4, 0], z[4, 1], z[4, 2])
            code = 2 * code + (1 if flip < 0 else 0)
        out[m] = code


def branch_codes(
    chain: Chain,
    q: FloatArray,
    joints: tuple[int, ...],
    shoulder: bool,
    elbow: bool,
    wrist: bool,
    planar_arm: bool,
) -> NDArray[np.int64]:
    """The branch code (M,) of each solution q (M, n): one bit per sign used, shoulder first.

    Parameters
    ----------
    chain : Chain
    q : ndarray, shape (M, n)
        Joint positions [rad or m].
    joints : tuple of int
        The zero-based joints the signs are taken on.
    shoulder, elbow, wrist, planar_arm : bool
        Which signs the geometry has (:class:`~baseplace.model.ik_labels.Branches`).
    """
    q = np.ascontiguousarray(q, dtype=float)
    needed = max(6 if wrist else 0, 4 if planar_arm else 0, 3 if shoulder or elbow else 0)
    if q.ndim != 2 or q.shape[1] != chain.n_joints:
        raise ValueError(f"q: expected shape (M, {chain.n_joints}), got {q.shape}")
    if len(joints) < needed or any(not 0 <= j < chain.n_joints for j in joints):
        raise ValueError(f"joints {joints} do not give these signs on a chain of {chain.n_joints} joints")
    out = np.empty(len(q), dtype=np.int64)
    signs = np.array([shoulder, elbow, wrist, planar_arm])
    _branch_codes(q, np.array(joints, dtype=np.int64), signs, chain_arrays(chain), out)
    return out
