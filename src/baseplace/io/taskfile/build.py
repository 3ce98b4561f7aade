"""From checked specs to baseplace's objects: the robot, the task, the criterion, the search space.

Here degrees become radians and 1-based joint numbers become 0-based indices, and the checks that
need more than one field (a table's row counts, a joint number against the robot) are made.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...kernels import bounds
from ...kernels.dh import chain_from_dh
from ...kernels.spatial import homogeneous, rpy_to_matrix
from ...model.registry import BUILTIN_ROBOTS, load_robot
from ...model.robot import RobotModel
from ...model.task import Criterion, Move, Task
from ...search.space import SearchSpace, parse_range
from ...study import PlacementProblem
from .cell import build_cell
from .errors import TaskFileError, describe_value
from .schema import (
    PARAMETER_KEYS,
    CriterionSpec,
    DHRobotSpec,
    LimitsSpec,
    MethodSpec,
    PoseSpec,
    TaskSpec,
    UrdfRobotSpec,
)


@dataclass(frozen=True)
class SearchMethod:
    """A search strategy with its seed, budget and keyword parameters for ``run_search``.

    Attributes
    ----------
    name : str
        One of :data:`baseplace.search.METHODS`.
    seed : int
    budget : int or None
        Distinct evaluations; the strategy's default when None.
    params : dict
        Method parameters by their search keyword (PACS: ``max_iterations``, ``n_ants``, ``q0``,
        ``rho``, ``xi``).
    """

    name: str = "auto"
    seed: int = 0
    budget: int | None = None
    params: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class TaskFile:
    """A loaded, validated task file.

    Attributes
    ----------
    path : Path
    robot : RobotModel
    robot_label : str
        How the file named the robot (a built-in name, a URDF path or the inline robot's name).
    task : Task
    criterion : Criterion
    human : ndarray, shape (3,) or (4,)
        The human base ``x, y, z`` [m] (and yaw [rad]); the search space's centre when the file
        gives none.
    human_given : bool
        Whether the file gave the human base.
    space : SearchSpace
    method : SearchMethod
    """

    path: Path
    robot: RobotModel
    robot_label: str
    task: Task
    criterion: Criterion
    human: NDArray[np.float64]
    human_given: bool
    space: SearchSpace
    method: SearchMethod

    @property
    def name(self) -> str:
        return self.path.name

    @cached_property
    def problem(self) -> PlacementProblem:
        """What the studies work on: robot, task, space, criterion and the human base."""
        return PlacementProblem(
            robot=self.robot,
            task=self.task,
            space=self.space,
            criterion=self.criterion,
            human=self.human if self.human_given else None,
            source=str(self.path),
        )

    def human_base(self) -> NDArray[np.float64]:
        """The human base in the search space's coordinates (yaw 0 added when the space has yaw)."""
        return self.problem.human_base()


def build_task_file(spec: TaskSpec, name: str, folder: Path) -> TaskFile:
    """The task file's objects from its checked document.

    Parameters
    ----------
    spec : TaskSpec
    name : str
        The file's name in error messages.
    folder : Path
        Where a URDF path in the file is relative to.

    Raises
    ------
    TaskFileError
        For what one field alone cannot show wrong (see the module docstring).
    """
    robot, robot_label = _build_robot(spec.robot, name, folder)
    if spec.tool is not None:
        try:
            robot = robot.with_tool(_rotation(spec.tool), spec.tool.position)
        except ValueError as exc:
            raise TaskFileError(name, "tool", str(exc)) from None
    moves = []
    for i, m in enumerate(spec.moves):
        start = _target(m.start)
        goal = _target(m.goal)
        for end, target in (("start", start), ("goal", goal)):
            if target.shape == (4, 4) and not robot.ik.accepts_poses:
                raise TaskFileError(
                    name,
                    f"moves[{i}].{end}",
                    f"{robot.name} places its wrist centre only: give points [x, y, z], not poses",
                )
        if start.shape != goal.shape:
            raise TaskFileError(name, f"moves[{i}]", "start and goal must both be points or both be poses")
        moves.append(Move(start=start, goal=goal, duration_s=m.duration, payload_kg=m.payload))
    if len({mv.is_pose for mv in moves}) > 1:
        raise TaskFileError(name, "moves", "give every move as points or every move as poses, not a mix")

    labels = tuple(robot.ik.labels)
    if spec.configuration != "auto" and spec.configuration not in labels:
        raise TaskFileError(
            name,
            "configuration",
            f"unknown configuration {spec.configuration!r} for {robot.name}: "
            f"expected auto or one of {', '.join(labels)}",
        )
    cell = None if spec.cell is None else build_cell(spec.cell, name, folder, robot.collision.body_names)
    task = Task(
        moves=tuple(moves),
        profile=spec.profile,
        payload_kg=spec.payload,
        configuration=spec.configuration,
        cell=cell,
    )
    criterion = _build_criterion(spec.criterion, robot, name)
    space = _build_space(spec.search, name)
    if spec.human is None:
        centre = space.bases(space.centre_indices())
        human = np.array(centre[:3] if space.dims == 3 else centre, dtype=float)
    else:
        human = np.array(spec.human, dtype=float)
        if human.size == 4:
            human[3] = np.deg2rad(human[3])
    return TaskFile(
        path=Path(name),
        robot=robot,
        robot_label=robot_label,
        task=task,
        criterion=criterion,
        human=human,
        human_given=spec.human is not None,
        space=space,
        method=_build_method(spec.method),
    )


def _rotation(pose: PoseSpec) -> NDArray[np.float64]:
    """The rotation a pose's ``rpy_deg`` [deg] describes (radians from here on)."""
    return rpy_to_matrix(np.deg2rad(pose.rpy_deg))


def _target(value: list[float] | PoseSpec) -> NDArray[np.float64]:
    if isinstance(value, PoseSpec):
        return homogeneous(_rotation(value), value.position)
    return np.array(value, dtype=float)


def _build_robot(spec: str | UrdfRobotSpec | DHRobotSpec, name: str, folder: Path) -> tuple[RobotModel, str]:
    if isinstance(spec, str):
        if spec in BUILTIN_ROBOTS:
            return load_robot(spec), spec
        if spec.lower().endswith(".urdf"):
            return _load_urdf(folder / spec, None, name, "robot"), spec
        raise TaskFileError(
            name,
            "robot",
            f"unknown robot {spec!r}: expected a built-in robot ({', '.join(sorted(BUILTIN_ROBOTS))}), "
            "a path to a .urdf file, or an inline DH table",
        )
    if isinstance(spec, UrdfRobotSpec):
        return _load_urdf(folder / spec.urdf, spec.tip, name, "robot.urdf"), spec.urdf
    return _build_dh_robot(spec, name), spec.name


def _load_urdf(path: Path, tip: str | None, name: str, where: str) -> RobotModel:
    if not path.is_file():
        raise TaskFileError(name, where, f"no such URDF file {str(path)!r}")
    try:
        return load_robot(path, tip=tip)
    except (ValueError, OSError, ImportError) as exc:
        raise TaskFileError(name, where, f"cannot load {path.name}: {exc}") from None


def _build_dh_robot(spec: DHRobotSpec, name: str) -> RobotModel:
    n = len(spec.rows)
    if n == 0:
        raise TaskFileError(name, "robot.rows", "the DH table needs at least one row")
    for what, values in (("mass", spec.mass), ("com", spec.com), ("inertia", spec.inertia)):
        if len(values) != n:
            raise TaskFileError(
                name, f"robot.{what}", f"expected {n} entries (one per DH row), got {len(values)}"
            )
    if spec.joint_types is not None and len(spec.joint_types) != n:
        raise TaskFileError(name, "robot.joint_types", f"expected {n} entries, got {len(spec.joint_types)}")
    types = spec.joint_types or ["revolute"] * n
    revolute = np.array([t == "revolute" for t in types])
    rows = np.array(spec.rows, dtype=float)
    if spec.angle_unit == "deg":
        rows[:, [1, 3]] = np.deg2rad(rows[:, [1, 3]])  # alpha and theta (modified); theta and alpha
    inertia = np.empty((n, 3, 3))
    for i, value in enumerate(spec.inertia):
        try:
            inertia[i] = _inertia_matrix(value)
        except ValueError as exc:
            raise TaskFileError(name, f"robot.inertia[{i}]", str(exc)) from None
    unphysical = [str(i) for i in range(n) if bounds.breaks_triangle_inequality(inertia[i])]
    if unphysical:
        warnings.warn(
            f"{name}: robot.inertia[{', '.join(unphysical)}]: the principal moments break the "
            "triangle inequality (I1 <= I2 + I3), which every rigid body obeys; used as given",
            stacklevel=2,
        )
    tool_r = tool_p = None
    if spec.tool is not None:
        tool_r, tool_p = _rotation(spec.tool), np.array(spec.tool.position)
    try:
        chain = chain_from_dh(
            rows,
            convention=spec.convention,
            mass=spec.mass,
            com=spec.com,
            inertia=inertia,
            joint_types=types,
            tool_rotation=tool_r,
            tool_translation=tool_p,
        )
    except ValueError as exc:
        raise TaskFileError(name, "robot", str(exc)) from None
    limits = spec.limits or LimitsSpec()
    kwargs: dict[str, Any] = {}
    entries: tuple[tuple[str, list[Any] | None], ...] = (
        ("position", limits.position),
        ("velocity", limits.velocity),
        ("torque", limits.torque),
    )
    for what, given in entries:
        if given is None:
            continue
        if len(given) != n:
            raise TaskFileError(
                name, f"robot.limits.{what}", f"expected {n} entries (one per joint), got {len(given)}"
            )
        arr = np.array(given, dtype=float)
        if what in ("position", "velocity"):
            scale = np.where(revolute, np.pi / 180.0, 1.0)
            arr = arr * (scale[:, None] if arr.ndim == 2 else scale)
        if what == "position" and np.any(arr[:, 0] > arr[:, 1]):
            raise TaskFileError(name, "robot.limits.position", "a joint's low limit is above its high limit")
        kwargs[f"{what}_limits"] = arr
    energy = spec.energy_joints or list(range(1, n + 1))
    for where, joints in (("robot.energy_joints", energy), ("robot.critic_joint", [spec.critic_joint])):
        bad = [j for j in joints if not 1 <= j <= n]
        if bad:
            raise TaskFileError(name, where, f"joint {bad[0]} does not exist: the robot has joints 1..{n}")
    return RobotModel(
        name=spec.name,
        chain=chain,
        energy_joints=tuple(j - 1 for j in energy),
        critic_joint=spec.critic_joint - 1,
        source=f"inline DH table in {Path(name).name}",
        **kwargs,
    )


def _inertia_matrix(value: Any) -> NDArray[np.float64]:
    """An inline table's inertia entry as a physical 3x3 matrix (see :func:`bounds.inertia_kg_m2`)."""
    shape_error = ValueError(
        "expected 3 principal moments, 6 numbers (ixx, iyy, izz, ixy, ixz, iyz) or a 3x3 matrix"
    )
    if not isinstance(value, list):
        raise shape_error
    if len(value) == 3 and all(isinstance(row, list) and len(row) == 3 for row in value):
        out = np.array([[bounds.real(v, "") for v in row] for row in value])
    elif len(value) in (3, 6):
        arr = np.array([bounds.real(v, "") for v in value])
        if arr.size == 3:
            out = np.diag(arr)
        else:
            ixx, iyy, izz, ixy, ixz, iyz = arr
            out = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    else:
        raise shape_error
    return bounds.inertia_kg_m2(out, "")


def _build_criterion(spec: str | CriterionSpec, robot: RobotModel, name: str) -> Criterion:
    if isinstance(spec, str):
        return Criterion(kind=spec)
    n = robot.n_joints
    joints = tuple(j - 1 for j in spec.joints) if spec.joints else ()
    for where, js in (
        ("criterion.joints", spec.joints or []),
        ("criterion.critic_joint", [spec.critic_joint]),
    ):
        bad = [j for j in js if j is not None and not 1 <= j <= n]
        if bad:
            raise TaskFileError(name, where, f"joint {bad[0]} does not exist: {robot.name} has joints 1..{n}")
    return Criterion(
        kind=spec.name,
        gamma=spec.gamma,
        energy=spec.energy,
        energy_joints=joints,
        critic_joint=None if spec.critic_joint is None else spec.critic_joint - 1,
    )


def _build_space(spec: dict[str, Any], name: str) -> SearchSpace:
    allowed = ("x", "y", "z", "yaw")
    for key in spec:
        if key not in allowed:
            raise TaskFileError(
                name, f"search.{key}", "unknown field: expected x, y, z and optionally yaw (degrees)"
            )
    for key in ("x", "y", "z"):
        if key not in spec:
            raise TaskFileError(
                name, f"search.{key}", 'this field is required (a range such as "-1:0.01:1" or a number)'
            )
    for key, value in spec.items():
        if isinstance(value, bool) or value is None or not isinstance(value, str | int | float | list):
            raise TaskFileError(
                name,
                f"search.{key}",
                f'expected a range such as "-1:0.01:1" or a number, got {describe_value(value)}',
            )
        try:
            if isinstance(value, list):
                value = [bounds.real(v, "") for v in value]
            elif not isinstance(value, str):
                value = bounds.real(value, "")
            parse_range(value)
        except (ValueError, TypeError) as exc:
            raise TaskFileError(name, f"search.{key}", str(exc)) from None
    try:
        return SearchSpace.from_ranges(spec)
    except ValueError as exc:
        raise TaskFileError(name, "search", str(exc)) from None


def _build_method(spec: str | MethodSpec) -> SearchMethod:
    if isinstance(spec, str):
        return SearchMethod(name=spec)
    params = {
        param: getattr(spec, key) for key, param in PARAMETER_KEYS.items() if getattr(spec, key) is not None
    }
    return SearchMethod(name=spec.name, seed=spec.seed, budget=spec.budget, params=params)
