"""Inverse-kinematics solvers a :class:`~baseplace.model.robot.RobotModel` can carry.

Every solver returns, for a batch of targets, one joint vector per *configuration* (a labelled
branch such as ``front-up``) and a reason code per configuration, so callers can keep one branch
across the points of a move.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kernels.chain import Chain, FloatArray
from ..kernels.ik_wrist import WRIST_BRANCHES, wrist_point_ik
from ..kernels.reasons import Reason
from ..kernels.turns import carry_turns_in_place, fit_turns_in_place


def is_pose(targets: NDArray[np.float64]) -> bool:
    return targets.ndim >= 2 and targets.shape[-2:] == (4, 4)


class IKSolver(Protocol):
    """What a robot's inverse-kinematics solver provides.

    Callers ask a solver what it can do (:attr:`is_numeric`, :attr:`accepts_poses`) rather than
    test its type.
    """

    @property
    def is_numeric(self) -> bool:
        """True for an iterative solver: along a move, each configuration is continued from the
        previous point's solution (``near``), so that a branch stays a branch."""
        ...

    @property
    def accepts_poses(self) -> bool:
        """False for a solver that places one point of the arm only (the paper arm's wrist
        centre): it takes no tool poses and no tool offset."""
        ...

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the configurations, in the order of the solution axis."""
        ...

    def solve(
        self, chain: Chain, targets: FloatArray, near: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        """Solutions of shape (..., k, n) and reason codes of shape (..., k) for targets (..., 3)
        or (..., 4, 4). ``near`` (..., k, n), when given, asks a numeric solver to continue each
        configuration from those joint values (the previous point of a move)."""
        ...


@dataclass(frozen=True)
class WristPointIK:
    """Closed form for the paper's arm: the wrist centre from joints 1–3, the wrist held at zero.

    The wrist joints (4 onwards) carry no mass in the paper's model and the task fixes no tool
    orientation, so they stay at zero.
    """

    shoulder_height: float
    upper_arm: float
    forearm: float
    labels: tuple[str, ...] = WRIST_BRANCHES

    @property
    def is_numeric(self) -> bool:
        return False

    @property
    def accepts_poses(self) -> bool:
        return False

    def solve(
        self, chain: Chain, targets: FloatArray, near: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        if is_pose(targets):
            raise ValueError(
                "this robot's closed-form IK places the wrist centre only: give points, not poses"
            )
        arm, reachable = wrist_point_ik(targets, self.shoulder_height, self.upper_arm, self.forearm)
        q = np.zeros((*arm.shape[:-1], chain.n_joints))
        q[..., :3] = arm
        reason = np.where(reachable, Reason.FEASIBLE, Reason.UNREACHABLE).astype(np.int64)
        return q, reason


def fit_position_limits(
    q: ArrayLike, limits: FloatArray, revolute: NDArray[np.bool_]
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Move revolute angles by whole turns into their limits where possible.

    Parameters
    ----------
    q : array-like, shape (..., n)
    limits : ndarray, shape (n, 2)
        Lower and upper bounds [rad or m]; infinite for an unlimited joint.
    revolute : ndarray of bool, shape (n,)

    Returns
    -------
    q : ndarray, shape (..., n)
        For each limited revolute joint, the turn of the angle inside the range closest to the
        range's middle.
    within : ndarray of bool, shape (...)
        Whether every joint is inside its range.
    """
    out = np.array(q, dtype=float)
    low, high = limits[:, 0], limits[:, 1]
    limited = np.isfinite(low) & np.isfinite(high) & revolute
    flat = np.ascontiguousarray(out.reshape(-1, out.shape[-1]))
    within = np.empty(len(flat), dtype=np.bool_)
    fit_turns_in_place(flat, np.asarray(low, dtype=float), np.asarray(high, dtype=float), limited, within)
    return flat.reshape(out.shape), within.reshape(out.shape[:-1])


def carry_turns(q: ArrayLike, limits: FloatArray, revolute: NDArray[np.bool_]) -> FloatArray:
    """Choose whole turns along a path of points the way a controller moves a limited joint.

    Parameters
    ----------
    q : array-like, shape (..., P, n)
        Joint positions at ``P`` consecutive points, each already inside its range where possible.
    limits : ndarray, shape (n, 2)
    revolute : ndarray of bool, shape (n,)

    Returns
    -------
    q : ndarray, shape (..., P, n)
        For each revolute joint with a finite range wider than a turn (a UR's +-360 deg), every
        point after the first takes the turn inside the range nearest the previous point's angle,
        so the joint goes the short way unless its range forbids it. Other joints are unchanged.
    """
    out = np.array(q, dtype=float)
    low, high = limits[:, 0], limits[:, 1]
    limited = revolute & np.isfinite(low) & np.isfinite(high)
    if not np.any(limited) or out.shape[-2] < 2 or out.size == 0:
        return out
    paths = np.ascontiguousarray(out.reshape(-1, *out.shape[-2:]))
    carry_turns_in_place(paths, np.asarray(low, dtype=float), np.asarray(high, dtype=float), limited)
    return paths.reshape(out.shape)
