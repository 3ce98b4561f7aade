"""The arm along its whole cycle at one base: joint paths, torques, power and where its links are,
sampled in time for the report's animation and its plots. Nothing here draws."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..evaluation import Evaluation
from ..model.robot import RobotModel
from ..model.task import Task
from .figure_data import along_moves, body_frames, capsule_ends, to_world
from .problem import FloatArray

#: Samples per move of a cycle, and the most over a whole cycle (a task of many moves gets fewer
#: per move, at least two: its start and goal).
SAMPLES_PER_MOVE = 41
MAX_CYCLE_SAMPLES = 600


@dataclass(frozen=True, eq=False)
class Cycle:
    """The arm along the whole task at one base, in the configuration kept there.

    Attributes
    ----------
    label : str
    base : ndarray, shape (d,)
    configuration : str
    time_s : ndarray, shape (m,)
        Time from the start of the cycle [s]; the moves follow one another, and each move's
        goal and the next one's start are both sampled.
    move : ndarray of int, shape (m,)
        Zero-based move of each sample.
    q, qd, torque_nm, power_w : ndarray, shape (m, n)
        Joint positions [rad or m], rates [rad/s or m/s], torques [N m or N] (with each move's
        payload) and mechanical power ``torque * rate`` [W].
    links_xyz : ndarray, shape (m, C, 2, 3)
        Both ends of every collision capsule's segment in the world [m].
    radius_m : ndarray, shape (C,)
        The capsules' radii.
    tool_xyz : ndarray, shape (m, 3)
        The tool point in the world [m].
    drawn_xyz : ndarray, shape (m, V, 3), or None
        The vertices of the robot's drawing meshes (:attr:`RobotModel.drawing`) in the world [m];
        None for a robot without them.
    """

    label: str
    base: FloatArray
    configuration: str
    time_s: FloatArray
    move: np.ndarray
    q: FloatArray
    qd: FloatArray
    torque_nm: FloatArray
    power_w: FloatArray
    links_xyz: FloatArray
    radius_m: FloatArray
    tool_xyz: FloatArray
    drawn_xyz: FloatArray | None = None

    def energy_j(self, joint: int) -> float:
        """Work of ``joint``'s drive over the cycle, the trapezoidal integral of |power| [J]
        (a check on the samples, not the criterion's quadrature)."""
        power = np.abs(self.power_w[:, joint])
        total = 0.0
        for m in np.unique(self.move):
            at = self.move == m
            total += float(np.trapezoid(power[at], self.time_s[at]))
        return total


def samples_per_move(moves: int) -> int:
    """Samples per move: :data:`SAMPLES_PER_MOVE`, fewer for a long task, at least 2."""
    return max(2, min(SAMPLES_PER_MOVE, MAX_CYCLE_SAMPLES // max(moves, 1)))


def cycle(robot: RobotModel, task: Task, ev: Evaluation, label: str, samples: int | None = None) -> Cycle:
    """The arm along the task at the first base of ``ev`` (see :class:`Cycle`).

    Parameters
    ----------
    robot : RobotModel
    task : Task
    ev : Evaluation
        Its first base must be feasible (its configuration and joint paths are used).
    label : str
    samples : int, optional
        Per move; :func:`samples_per_move` by default.
    """
    if not ev.feasible[0]:
        raise ValueError(f"{label}: the base is infeasible, it has no cycle to draw")
    samples = samples or samples_per_move(len(task.moves))
    base = np.asarray(ev.bases[0], dtype=float)
    times, moves, qs, qds, torques = [], [], [], [], []
    offset = 0.0
    for m, (move, t, (q, qd, qdd)) in enumerate(along_moves(task, ev, samples)):
        payload = task.payload_kg if move.payload_kg is None else move.payload_kg
        torques.append(robot.with_payload(payload).inverse_dynamics(q, qd, qdd))
        times.append(t + offset)
        moves.append(np.full(len(t), m))
        qs.append(q)
        qds.append(qd)
        offset += move.duration_s
    q_all, qd_all, tau = np.concatenate(qs), np.concatenate(qds), np.concatenate(torques)
    return Cycle(
        label=label,
        base=base,
        configuration=ev.labels[int(ev.configuration[0])],
        time_s=np.concatenate(times),
        move=np.concatenate(moves),
        q=q_all,
        qd=qd_all,
        torque_nm=tau,
        power_w=tau * qd_all,
        links_xyz=capsule_ends(robot, base, q_all),
        radius_m=np.array(robot.collision.radius),
        tool_xyz=to_world(base, robot.forward_kinematics(q_all).tool_point),
        drawn_xyz=None
        if robot.drawing is None
        else to_world(base, robot.drawing.posed(body_frames(robot, q_all))),
    )
