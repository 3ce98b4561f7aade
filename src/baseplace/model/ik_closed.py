"""Closed-form inverse-kinematics solvers for the built-in industrial arms.

Both solvers read the arm's DH lengths from their fields and the tool frame and joint offsets from
the chain they are given, so a model with another tool (or a payload) keeps a correct solver. They
return all eight configurations, labelled ``front|back - up|down - noflip|flip`` (see
:mod:`baseplace.kernels.ik_spherical`), with :attr:`~baseplace.kernels.reasons.Reason.UNREACHABLE`
where a branch has no solution.

Targets may be tool poses (..., 4, 4) or tool points (..., 3); a point is given the solver's
``point_rotation`` (by default the tool's z axis pointing straight down, its x axis along the base's
x axis), so a pick-and-place task given as points needs no orientations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import Chain, FloatArray
from ..kernels.ik_levenberg import solve_from_starts
from ..kernels.ik_spherical import LABELS_8, puma_ik
from ..kernels.ik_ur import ur_ik
from ..kernels.kinematics import forward_kinematics
from ..kernels.reasons import Reason
from ..kernels.spatial import homogeneous
from .ik import is_pose

#: Tool z axis down, tool x axis along the base's x: the default orientation for point targets.
TOOL_DOWN = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))


def flange_poses(
    chain: Chain, targets: FloatArray, point_rotation: tuple[tuple[float, ...], ...]
) -> FloatArray:
    """Poses of the last body frame, shape (..., 4, 4), that put the tool at ``targets``."""
    if is_pose(targets):
        poses = targets
    else:
        if targets.shape[-1:] != (3,):
            raise ValueError(f"targets: expected shape (..., 3) or (..., 4, 4), got {targets.shape}")
        poses = homogeneous(np.asarray(point_rotation, dtype=float), targets)
    tool = homogeneous(chain.tool_rotation, chain.tool_translation)
    return poses @ np.linalg.inv(tool)


#: A closed-form solution must put the tool within this of the target (metres and radians, on the
#: entries of the 4x4 pose), or it is polished numerically and dropped if that does not help.
POSE_TOLERANCE = 1e-10


def finish(
    chain: Chain, flange: FloatArray, q: FloatArray, ok: NDArray[np.bool_], delicate: NDArray[np.bool_]
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Solutions ``q`` (user coordinates, shape (..., k, n), changed in place) and reason codes,
    after polishing ``delicate`` ones (near a singularity, where the closed form loses digits) by
    a few Levenberg–Marquardt steps on ``chain``; ``flange`` (..., 4, 4) is the last body's target pose."""
    check = ok & delicate
    if np.any(check):
        tool = homogeneous(chain.tool_rotation, chain.tool_translation)
        target = np.broadcast_to((flange @ tool)[..., None, :, :], (*q.shape[:-1], 4, 4))[check]
        free = np.tile([-np.inf, np.inf], (chain.n_joints, 1))  # the limits are applied later
        polished = solve_from_starts(chain, target, q[check][:, None], free, max_iterations=8)[0][:, 0]
        error = np.abs(forward_kinematics(chain, polished).tool - target).max(axis=(-1, -2))
        q[check] = polished
        ok = ok.copy()
        ok[check] = error < POSE_TOLERANCE
    q[~ok] = np.nan
    reason = np.where(ok, Reason.FEASIBLE, Reason.UNREACHABLE).astype(np.int64)
    return q, reason


def _delicate(x: FloatArray, wrist: int, elbow_stretched: float) -> NDArray[np.bool_]:
    """Solutions near a wrist singularity (sin q_wrist ~ 0) or a stretched elbow."""
    return (np.abs(np.sin(x[..., wrist])) < 1e-6) | (np.abs(np.cos(x[..., 2] - elbow_stretched)) > 1 - 1e-6)


def check_joints(chain: Chain) -> None:
    if chain.n_joints != 6:
        raise ValueError(f"closed-form IK is for 6-joint arms, got {chain.n_joints} joints")


class ClosedFormPoses:
    """What the closed forms of the industrial arms can do: tool poses (and points), no iteration."""

    @property
    def is_numeric(self) -> bool:
        return False

    @property
    def accepts_poses(self) -> bool:
        return True


@dataclass(frozen=True)
class SphericalWristIK(ClosedFormPoses):
    """Closed form for a Puma-type arm: shoulder offset ``d3`` and a spherical wrist.

    Attributes
    ----------
    d1, a2, a3, d3, d4 : float
        Standard-DH lengths [m] of :func:`~baseplace.kernels.ik_spherical.puma_ik`.
    point_rotation : 3x3 nested tuple
        Tool orientation used for point targets.
    """

    d1: float
    a2: float
    a3: float
    d3: float
    d4: float
    point_rotation: tuple[tuple[float, ...], ...] = TOOL_DOWN
    labels: tuple[str, ...] = LABELS_8

    def solve(
        self, chain: Chain, targets: FloatArray, near: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        check_joints(chain)
        flange = flange_poses(chain, np.asarray(targets, dtype=float), self.point_rotation)
        x, ok, delicate = self.solve_flange(flange)
        return finish(chain, flange, x - chain.joint_offset, ok, delicate)

    def solve_flange(self, flange: FloatArray) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_]]:
        """Kinematic angles (..., 8, 6), whether each branch is reachable and whether it is near a
        singularity (both (..., 8)), for DH frame 6 at ``flange`` (..., 4, 4)."""
        x, ok = puma_ik(flange, self.d1, self.a2, self.a3, self.d3, self.d4)
        stretched = -np.arctan2(self.d4, self.a3)  # where upper arm and forearm line up
        return x, ok, _delicate(x, 4, stretched)


@dataclass(frozen=True)
class URIK(ClosedFormPoses):
    """Closed form for the Universal Robots geometry.

    Attributes
    ----------
    d1, a2, a3, d4, d5, d6 : float
        Standard-DH lengths [m] of :func:`~baseplace.kernels.ik_ur.ur_ik`.
    point_rotation : 3x3 nested tuple
        Tool orientation used for point targets.
    """

    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float
    point_rotation: tuple[tuple[float, ...], ...] = TOOL_DOWN
    labels: tuple[str, ...] = LABELS_8

    def solve(
        self, chain: Chain, targets: FloatArray, near: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        check_joints(chain)
        flange = flange_poses(chain, np.asarray(targets, dtype=float), self.point_rotation)
        x, ok, delicate = self.solve_flange(flange)
        return finish(chain, flange, x - chain.joint_offset, ok, delicate)

    def solve_flange(self, flange: FloatArray) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_]]:
        """Kinematic angles (..., 8, 6), whether each branch is reachable and whether it is near a
        singularity (both (..., 8)), for DH frame 6 at ``flange`` (..., 4, 4)."""
        x, ok = ur_ik(flange, self.d1, self.a2, self.a3, self.d4, self.d5, self.d6)
        return x, ok, _delicate(x, 4, 0.0)
