"""What the evaluator returns: every criterion of a task at many bases, with why a base fails."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .kernels.chain import FloatArray
from .kernels.reasons import Reason
from .model.task import Criterion


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Every criterion of a task at ``N`` bases, for the configuration kept at each base.

    Arrays are NaN (criteria) or +inf (``cost``) where a base is infeasible. Joint axes are the
    robot's joints, zero-based.

    Attributes
    ----------
    bases : ndarray, shape (N, 3) or (N, 4)
        ``x, y, z`` [m] (and ``yaw`` [rad]) of each base.
    criterion : Criterion
        The criterion ``cost`` follows and ``auto`` chose configurations by.
    cost : ndarray, shape (N,)
    feasible : ndarray of bool, shape (N,)
    reason : ndarray of int, shape (N,)
        :class:`~baseplace.kernels.reasons.Reason` codes; for an infeasible base, the furthest
        check any configuration reached.
    limit_joint : ndarray of int, shape (N,)
        For a speed or torque limit, the joint that breaks it most; for a position limit, the first
        joint that leaves its range (-1 otherwise).
    limit_ratio : ndarray, shape (N,)
        Needed over rated speed or torque for ``limit_joint`` (NaN otherwise).
    configuration : ndarray of int, shape (N,)
        Index into ``labels`` of the configuration kept (-1 if none is feasible).
    labels : tuple of str
    move_work_j : ndarray, shape (N, M, n)
        Signed work of every joint in every move [J].
    joint_energy_j : ndarray, shape (N, n)
        Per-joint energy of the cycle: sum over moves of |signed work| (or of the absolute work
        with ``energy="absolute"``) [J].
    energy_j : ndarray, shape (N,)
        Sum of ``joint_energy_j`` over the energy joints, Eq. (5) [J].
    index_ed : ndarray, shape (N,)
        Euclidean norm of ``joint_energy_j`` over the energy joints [J].
    absolute_work_j : ndarray, shape (N,)
        Sum over the energy joints and moves of ``int |tau qd| dt`` [J].
    peak_torque_nm : ndarray, shape (N, n)
        Peak |torque| of every joint over the cycle [N m].
    peak_rate : ndarray, shape (N, n)
        Peak |joint rate| over the cycle [rad/s].
    critic_torque_nm : ndarray, shape (N,)
        Peak |torque| of the critic joint [N m].
    pacs_t : ndarray, shape (N,)
        ``energy_j * critic_torque_nm ** gamma`` with the criterion's gamma.
    q_start : ndarray, shape (N, M, n)
        Joint positions at the start of each move [rad], for plots and reports.
    q_goal : ndarray, shape (N, M, n)
        Joint positions at the goal of each move [rad].
    energy_joints : tuple of int
    critic_joint : int
    clearance_m : ndarray, shape (N,)
        Smallest distance sampled along the cycle between a link and an obstacle, the floor or
        another link [m] (the contact's, for a base in collision); +inf with nothing within
        reach, NaN where the cycle was not checked (no cell, or infeasible before it).
    clearance_at_least : ndarray of bool, shape (N,)
        Where ``clearance_m`` is only a lower bound: it is exact within 5 cm of the cell's
        clearance (and always between links), a bound beyond.
    contact_link, contact_with : ndarray of int, shape (N,)
        What that distance is between, as indices into ``geometry_names`` (-1: none; for the
        footprint reason ``contact_link`` is -1, the pedestal).
    contact_move : ndarray of int, shape (N,)
        Zero-based move of that sample (-1: none).
    contact_time_s : ndarray, shape (N,)
        Time of that sample into its move [s].
    geometry_names : tuple of str
        The links, then the obstacles, keep-out zones and ``floor``.
    """

    bases: FloatArray
    criterion: Criterion
    cost: FloatArray
    feasible: NDArray[np.bool_]
    reason: NDArray[np.int64]
    limit_joint: NDArray[np.int64]
    limit_ratio: FloatArray
    configuration: NDArray[np.int64]
    labels: tuple[str, ...]
    move_work_j: FloatArray
    joint_energy_j: FloatArray
    energy_j: FloatArray
    index_ed: FloatArray
    absolute_work_j: FloatArray
    peak_torque_nm: FloatArray
    peak_rate: FloatArray
    critic_torque_nm: FloatArray
    pacs_t: FloatArray
    q_start: FloatArray
    q_goal: FloatArray
    energy_joints: tuple[int, ...]
    critic_joint: int
    clearance_m: FloatArray
    clearance_at_least: NDArray[np.bool_]
    contact_link: NDArray[np.int64]
    contact_with: NDArray[np.int64]
    contact_move: NDArray[np.int64]
    contact_time_s: FloatArray
    geometry_names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.cost)

    @classmethod
    def concatenate(cls, parts: list[Evaluation]) -> Evaluation:
        """One evaluation from evaluations of consecutive chunks of bases (same task and robot)."""
        if not parts:
            raise ValueError("nothing to concatenate")
        first = parts[0]
        for p in parts[1:]:
            if p.labels != first.labels or p.criterion != first.criterion:
                raise ValueError("evaluations of different tasks or criteria cannot be joined")
        arrays: dict[str, Any] = {
            f.name: np.concatenate([getattr(p, f.name) for p in parts])
            for f in fields(cls)
            if isinstance(getattr(first, f.name), np.ndarray)
        }
        return replace(first, **arrays)

    def reason_text(self, i: int, joint_names: tuple[str, ...] | None = None) -> str:
        """Why base ``i`` is infeasible, in one sentence ("feasible" when it is not)."""
        reason = Reason(int(self.reason[i]))
        if reason == Reason.FOOTPRINT and self.contact_with[i] >= 0:
            zone = self.geometry_names[self.contact_with[i]]
            return f"the pedestal stands in {zone}"
        if reason == Reason.COLLISION and self.contact_with[i] >= 0:
            return f"{self.contact_text(i, 'hits')}"
        j = int(self.limit_joint[i])
        name = (joint_names[j] if joint_names else f"joint {j + 1}") if j >= 0 else ""
        if reason == Reason.POSITION_LIMIT and j >= 0:
            return f"{name} would leave its position range"
        if reason in (Reason.VELOCITY_LIMIT, Reason.TORQUE_LIMIT) and j >= 0:
            what = "speed" if reason == Reason.VELOCITY_LIMIT else "torque"
            ratio = float(self.limit_ratio[i])
            if ratio < 10:
                return f"{name} would need {100.0 * (ratio - 1.0):.0f}% more than its rated {what}"
            return f"{name} would need {ratio:.3g} times its rated {what}"
        return reason.text

    def contact_text(self, i: int, verb: str = "nears") -> str:
        """Where base ``i``'s cycle comes nearest to something, e.g. ``forearm_link hits table in
        move 2 at t = 0.42 s`` (moves counted from 1); empty when nothing was checked."""
        if self.contact_with[i] < 0 or self.contact_link[i] < 0:
            return ""
        link, other = self.geometry_names[self.contact_link[i]], self.geometry_names[self.contact_with[i]]
        move, t = int(self.contact_move[i]) + 1, float(self.contact_time_s[i])
        return f"{link} {verb} {other} in move {move} at t = {t:.2f} s"
