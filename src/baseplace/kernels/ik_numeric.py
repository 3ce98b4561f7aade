"""Numeric inverse kinematics for any chain: damped least squares from several starts."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .chain import Chain, FloatArray
from .kinematics import geometric_jacobian


def pose_error(tool: FloatArray, target: FloatArray) -> FloatArray:
    """Error of tool poses against targets in the base frame.

    ``target`` of shape (..., 3) is a point (3 error rows); of shape (..., 4, 4) a pose (6 rows: the
    point's offset [m], then the rotation vector that takes the tool onto the target [rad]).
    """
    if target.shape[-1] == 3 and (target.ndim < 2 or target.shape[-2:] != (4, 4)):
        return target - tool[..., :3, 3]
    linear = target[..., :3, 3] - tool[..., :3, 3]
    r_err = target[..., :3, :3] @ np.swapaxes(tool[..., :3, :3], -1, -2)
    flat = r_err.reshape(-1, 3, 3)
    finite = np.all(np.isfinite(flat), axis=(-1, -2))
    angular = np.full((len(flat), 3), np.nan)
    if np.any(finite):
        from scipy.spatial.transform import Rotation  # 0.3 s to import: only for pose targets

        angular[finite] = Rotation.from_matrix(flat[finite]).as_rotvec()
    angular = angular.reshape(*r_err.shape[:-2], 3)
    return np.concatenate([linear, angular], axis=-1)


def damped_least_squares(
    chain: Chain,
    targets: ArrayLike,
    q_start: ArrayLike,
    *,
    damping: float = 1e-3,
    max_iterations: int = 200,
    tolerance: float = 1e-10,
) -> tuple[FloatArray, np.ndarray]:
    """Refine joint positions towards targets by damped least squares.

    Parameters
    ----------
    chain : Chain
    targets : array-like, shape (..., 3) or (..., 4, 4)
        Tool points or poses in the base frame.
    q_start : array-like, shape (..., n)
        Initial guesses, broadcast against the targets' batch shape.
    damping : float
        Damping factor lambda; the step solves (J J^T + lambda^2 I) y = e.
    max_iterations : int
    tolerance : float
        Convergence threshold on the error's norm [m and rad].

    Returns
    -------
    q : ndarray, shape (..., n)
    converged : ndarray of bool, shape (...)
    """
    target = np.asarray(targets, dtype=float)
    q = np.array(q_start, dtype=float)
    pose = target.ndim >= 2 and target.shape[-2:] == (4, 4)
    batch = target.shape[:-2] if pose else target.shape[:-1]
    q = np.broadcast_to(q, (*np.broadcast_shapes(batch, q.shape[:-1]), q.shape[-1])).copy()
    rows = 6 if pose else 3
    eye = np.eye(rows) * damping**2
    error_norm = np.full(q.shape[:-1], np.inf)
    for _ in range(max_iterations):
        jac, kin = geometric_jacobian(chain, q)
        error = pose_error(kin.tool, target)
        error_norm = np.linalg.norm(error, axis=-1)
        active = error_norm > tolerance
        if not np.any(active):
            break
        j = jac[..., :rows, :]
        jjt = j @ np.swapaxes(j, -1, -2) + eye
        step = np.swapaxes(j, -1, -2) @ np.linalg.solve(jjt, error[..., None])
        # a step of more than about a radian overshoots far from the solution: scale it down
        step = step[..., 0]
        scale = np.minimum(1.0, 0.5 / np.maximum(np.abs(step).max(axis=-1, keepdims=True), 1e-300))
        q = np.where(active[..., None], q + step * scale, q)
    return q, error_norm <= max(tolerance * 1e3, 1e-8)
