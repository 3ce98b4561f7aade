"""The data every figure draws, as plain objects: torques along the task, the arm's poses at a
base, the task's points, and a slice through the cost maps. Nothing here draws."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from ..kernels.reasons import Reason
from ..kernels.trajectories import sample_trajectory
from ..model.robot import RobotModel
from ..model.task import Criterion, Move, Task
from ..search import SearchSpace
from .cost_maps import CostMaps
from .problem import FloatArray


@dataclass(frozen=True)
class TorqueProfile:
    """Joint torques along the task at one base.

    Attributes
    ----------
    label : str
    time_s : ndarray, shape (m,)
        Time from the start of the cycle [s]; moves follow one another.
    torque_nm : ndarray, shape (m, n)
    joints : tuple of int
        Zero-based joints worth drawing (the energy joints and the critic joint).
    critic_joint : int
    """

    label: str
    time_s: FloatArray
    torque_nm: FloatArray
    joints: tuple[int, ...]
    critic_joint: int


def torque_profile(
    robot: RobotModel, task: Task, ev: Evaluation, label: str, samples: int = 201
) -> TorqueProfile:
    """Torques of the configuration ``ev`` kept at its first base, by inverse dynamics along the
    trajectory (with each move's payload)."""
    times, torques = [], []
    offset = 0.0
    for move, t, (q, qd, qdd) in along_moves(task, ev, samples):
        payload = task.payload_kg if move.payload_kg is None else move.payload_kg
        torques.append(robot.with_payload(payload).inverse_dynamics(q, qd, qdd))
        times.append(t + offset)
        offset += move.duration_s
    joints = tuple(sorted({*ev.energy_joints, ev.critic_joint}))
    return TorqueProfile(label, np.concatenate(times), np.concatenate(torques), joints, ev.critic_joint)


@dataclass(frozen=True)
class ArmPoses:
    """Where the arm is, in world coordinates, for the 3-D figure.

    Attributes
    ----------
    label : str
    base : ndarray, shape (d,)
    joints_xyz : ndarray, shape (P, n + 1, 3)
        Base origin and every body frame's origin, at each move's start and at the last goal.
    tool_path : ndarray, shape (m, 3)
        Tool point along the whole cycle.
    links_xyz : ndarray, shape (P, C, 2, 3)
        Both ends of every collision capsule's segment at the same poses.
    """

    label: str
    base: FloatArray
    joints_xyz: FloatArray
    tool_path: FloatArray
    links_xyz: FloatArray


def arm_poses(robot: RobotModel, task: Task, ev: Evaluation, label: str, samples: int = 60) -> ArmPoses:
    """The arm at the start and goal of each move and the tool's path, at the first base of ``ev``."""
    base = np.asarray(ev.bases[0], dtype=float)
    q_keys = np.array([ev.q_start[0, m] for m in range(len(task.moves))] + [ev.q_goal[0, -1]])
    kin = robot.forward_kinematics(q_keys)
    points = np.concatenate(
        [np.zeros((len(q_keys), 1, 3)), kin.frames[..., :3, 3], kin.tool_point[:, None]], axis=1
    )
    path = np.concatenate(
        [robot.forward_kinematics(q).tool_point for _, _, (q, _, _) in along_moves(task, ev, samples)]
    )
    return ArmPoses(
        label,
        base,
        to_world(base, points),
        to_world(base, path),
        capsule_ends(robot, base, q_keys),
    )


def to_world(base: FloatArray, points: FloatArray) -> FloatArray:
    """Points (..., 3) in the robot's base frame, in the world, for a base ``(x, y, z[, yaw])``."""
    yaw = float(base[3]) if base.size == 4 else 0.0
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray(points @ rot.T + base[:3], dtype=np.float64)


def capsule_ends(robot: RobotModel, base: FloatArray, q: FloatArray) -> FloatArray:
    """Both ends of every collision capsule's segment in the world, shape (m, C, 2, 3), for
    joint positions ``q`` (m, n) at a base ``(x, y, z[, yaw])``."""
    caps = robot.collision
    body = body_frames(robot, q)[:, caps.body]
    r, t = body[..., :3, :3], body[..., :3, 3]
    ends = np.stack(
        [np.einsum("mcij,cj->mci", r, caps.a) + t, np.einsum("mcij,cj->mci", r, caps.b) + t], axis=2
    )
    return to_world(base, ends)


def body_frames(robot: RobotModel, q: FloatArray) -> FloatArray:
    """Poses of bodies ``0..n`` (0: the base) in the robot's base frame, shape (m, n + 1, 4, 4),
    for joint positions ``q`` (m, n)."""
    frames = robot.forward_kinematics(q).frames
    return np.concatenate([np.broadcast_to(np.eye(4), (len(q), 1, 4, 4)), frames], axis=1)


def along_moves(
    task: Task, ev: Evaluation, samples: int
) -> Iterator[tuple[Move, FloatArray, tuple[FloatArray, FloatArray, FloatArray]]]:
    """Per move: the move, ``samples`` times from its start [s], and ``(q, qd, qdd)`` at those
    times for the configuration ``ev`` kept at its first base."""
    for m, move in enumerate(task.moves):
        t = np.linspace(0.0, move.duration_s, samples)
        yield move, t, sample_trajectory(task.profile, ev.q_start[0, m], ev.q_goal[0, m], move.duration_s, t)


def task_points(task: Task) -> FloatArray:
    """The task's places in world coordinates, shape (M + 1, 3): every move's start and the last goal."""

    def point(target: FloatArray) -> FloatArray:
        return target[:3] if target.ndim == 1 else target[:3, 3]

    return np.array([point(m.start) for m in task.moves] + [point(task.moves[-1].goal)])


@dataclass(frozen=True)
class Marker:
    """A base drawn on a cost-map slice.

    Attributes
    ----------
    label : str
    base : ndarray, shape (d,)
    xy : ndarray, shape (2,)
        Its coordinates on the slice's two axes.
    off_slice : tuple of int
        The held coordinates on which the base lies off the slice.
    """

    label: str
    base: FloatArray
    xy: FloatArray
    off_slice: tuple[int, ...]


@dataclass(frozen=True, eq=False)
class SurfaceSlice:
    """The cost over two coordinates of the space, the others held at the optimum's values.

    Attributes
    ----------
    axes : tuple of int
        The two coordinates drawn (indices into the space's names).
    names : tuple of str
        The space's coordinate names.
    values_a, values_b : ndarray, shapes (na,) and (nb,)
        The drawn coordinates' values [m]: every ``stride``-th of the space's.
    cost : ndarray, shape (na, nb)
        Cost on the slice; ``inf`` where infeasible.
    in_the_cell : ndarray of bool, shape (na, nb)
        Infeasible because of the cell (the pedestal's footprint or a collision) rather than
        reach or a limit.
    stride : int
        1, or for a plane of more than :data:`MAX_PLANE_BASES` bases the step between the bases
        drawn along both coordinates (:func:`plane_lattice`).
    held : dict of int to float
        The other coordinates shown in a title (the position ones, and a yaw with several
        values), each at its held value; on the optimum's when the coordinate has several values.
    at_optimum : tuple of int
        The held coordinates whose value is the optimum's (those with several values).
    markers : list of Marker
    """

    axes: tuple[int, int]
    names: tuple[str, ...]
    values_a: FloatArray
    values_b: FloatArray
    cost: FloatArray
    in_the_cell: NDArray[np.bool_]
    stride: int
    held: dict[int, float]
    at_optimum: tuple[int, ...]
    markers: list[Marker]


#: Bases of one plane a figure or the report draws at most (500 x 500): more than a figure has
#: pixels for, and a report page of a 4-million-base plane took 55 MB (and the command 1.3 GB).
MAX_PLANE_BASES = 250_000


def plane_lattice(
    n_a: int, n_b: int, keep_a: int, keep_b: int, max_bases: int | None = None
) -> tuple[NDArray[np.int64], NDArray[np.int64], int]:
    """The indices drawn of a plane of ``n_a x n_b`` bases: every one, or when there are more
    than ``max_bases`` (:data:`MAX_PLANE_BASES`), every ``stride``-th along both coordinates, on
    the lattice through index ``(keep_a, keep_b)`` (the optimum's, which stays drawn). Returns
    rows, columns, stride."""
    max_bases = max_bases or MAX_PLANE_BASES
    stride = 1  # the smallest that fits: a few steps, about the square root of the excess

    def drawn(step: int) -> int:
        return math.ceil((n_a - keep_a % step) / step) * math.ceil((n_b - keep_b % step) / step)

    while drawn(stride) > max_bases:
        stride += 1
    return np.arange(keep_a % stride, n_a, stride), np.arange(keep_b % stride, n_b, stride), stride


def plane_axes(space: SearchSpace) -> tuple[int, int] | None:
    """The two coordinates a surface is drawn over (x and y, or the two with several values);
    None when the space has fewer than two free position coordinates."""
    free = [i for i, n in enumerate(space.shape[:3]) if n > 1]
    if len(free) == 2:
        return free[0], free[1]
    if len(free) == 3:
        return 0, 1
    return None


def surface_slice(
    maps: CostMaps, criterion: Criterion, markers: Sequence[tuple[str, FloatArray]] = ()
) -> SurfaceSlice | None:
    """A slice of the cost under ``criterion`` through the optimum (see :class:`SurfaceSlice`),
    with ``(label, base)`` markers; None when the space has no plane to draw."""
    space = maps.space
    axes = plane_axes(space)
    if axes is None:
        return None
    a, b = axes
    flat = maps.best_index(criterion)
    fixed = [0] * space.dims if flat is None else [int(i) for i in np.unravel_index(flat, space.shape)]
    rows, columns, stride = plane_lattice(space.shape[a], space.shape[b], fixed[a], fixed[b])
    ((plane, reason),) = maps.planes(criterion, axes, [fixed], rows, columns)
    in_the_cell = (reason == Reason.FOOTPRINT) | (reason == Reason.COLLISION)
    others = [i for i in range(space.dims) if i not in axes and (i < 3 or space.shape[i] > 1)]
    held = {i: float(space.values[i][fixed[i]]) for i in others}
    shown = []
    for label, base in markers:
        arr = np.asarray(base, dtype=float)
        off = tuple(i for i in others if i < len(arr) and not np.isclose(arr[i], held[i]))
        shown.append(Marker(label, arr, arr[[a, b]], off))
    return SurfaceSlice(
        axes=(a, b),
        names=tuple(space.names),
        values_a=space.values[a][rows],
        values_b=space.values[b][columns],
        cost=plane,
        in_the_cell=np.asarray(in_the_cell, dtype=np.bool_),
        stride=stride,
        held=held,
        at_optimum=tuple(i for i in others if space.shape[i] > 1),
        markers=shown,
    )
