"""Task files: one YAML document that says which robot, which moves, and where to search.

The file is parsed in two steps. :func:`parse_task_text` checks the document's shape with pydantic
models (unknown or misspelt fields are errors) and :func:`load_task_file` then builds the model
objects: a :class:`~baseplace.model.robot.RobotModel`, a :class:`~baseplace.model.task.Task`, a
:class:`~baseplace.model.task.Criterion`, the human base and a
:class:`~baseplace.search.space.SearchSpace`. Every problem raises one :class:`TaskFileError` that
names the file and the field, e.g. ``example3.yaml: moves[0].goal: expected 3 numbers, got 2``.

Units in the file: metres, seconds, kilograms, and **degrees** for every angle a person types
(``rpy_deg``, the human base's yaw, the search's ``yaw``); an inline DH table states its own
``angle_unit: deg`` or ``rad``. Inside baseplace every angle is in radians.

Fields (only ``robot``, ``moves`` and ``search`` are required; anything else is an error):

``robot``
    A built-in name (``baseplace robots``), a path to a ``.urdf`` file relative to the task file,
    ``{urdf: PATH, tip: LINK}``, or an inline DH table ``{name, convention: modified|standard,
    angle_unit: deg|rad (required), rows, joint_types, mass, com, inertia, limits: {position, velocity,
    torque}, energy_joints, critic_joint, tool: {position, rpy_deg}}`` (joints numbered from 1;
    limits in deg, deg/s, N m, or m, m/s, N for prismatic joints).
``moves``
    A list of ``{start, goal, duration, payload}``; ``start``/``goal`` are ``[x, y, z]`` [m] or
    ``{position: [x, y, z], rpy_deg: [roll, pitch, yaw]}``; ``duration`` [s] > 0; ``payload`` [kg]
    (optional) replaces the task's payload for that move.
``profile``
    ``cubic`` (default), ``quintic`` or ``trapezoidal``.
``payload``
    Point mass at the tool [kg], default 0.
``tool``
    ``{position: [x, y, z], rpy_deg: [roll, pitch, yaw]}``: a tool centre point mounted on the
    robot's flange (its last frame); task poses then place this point. Not for ``paper-arm``,
    whose task points are wrist centres.
``configuration``
    ``auto`` (default: the cheapest feasible by the criterion) or one of the robot's labels.
``criterion``
    ``index-ed`` (default), ``energy``, ``pacs-t``, ``absolute-work``, ``peak-torque``, or
    ``{name, gamma, energy: signed|absolute, joints: [1-based], critic_joint: 1-based}``.
``human``
    The designer's base ``[x, y, z]`` or ``[x, y, z, yaw_deg]``; the search space's centre if absent.
``search``
    ``{x, y, z, yaw}``: MATLAB ranges ``"start:step:stop"`` (both ends included) or numbers;
    ``yaw`` is optional and in degrees.
``method``
    A name of :data:`baseplace.search.METHODS` (``pacs`` by default), or ``{name, seed, budget,
    max_iterations, ants, q0, rho, xi}`` (the last five for PACS only; their defaults are the
    paper's, :data:`baseplace.search.pacs.DEFAULTS`).

A minimal file::

    robot: paper-arm
    moves:
      - start: [1.2, 0.8, 0.6]
        goal: [1.4, -0.6, 1.2]
        duration: 1.0
    human: [0, 0, 0]
    search:
      x: "-1:0.01:1"
      y: "-1:0.01:1"
      z: 0

The code: :mod:`.schema` (the pydantic models), :mod:`.loading` (YAML and the error messages),
:mod:`.build` (specs to model objects), :mod:`.errors` (:class:`TaskFileError`).
"""

from __future__ import annotations

from .build import SearchMethod, TaskFile
from .errors import TaskFileError
from .loading import load_task_file, parse_task_text
from .schema import (
    PARAMETER_KEYS,
    CriterionSpec,
    DHRobotSpec,
    LimitsSpec,
    MethodSpec,
    MoveSpec,
    PoseSpec,
    TaskSpec,
    UrdfRobotSpec,
)

__all__ = [
    "PARAMETER_KEYS",
    "CriterionSpec",
    "DHRobotSpec",
    "LimitsSpec",
    "MethodSpec",
    "MoveSpec",
    "PoseSpec",
    "SearchMethod",
    "TaskFile",
    "TaskFileError",
    "TaskSpec",
    "UrdfRobotSpec",
    "load_task_file",
    "parse_task_text",
]
