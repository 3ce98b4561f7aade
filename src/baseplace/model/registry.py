"""Built-in robots by name, and :func:`load_robot`."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .industrial import puma560, ur5e, ur10e
from .paper_arm import paper_arm
from .robot import RobotModel

#: name -> (factory, one-line description)
BUILTIN_ROBOTS: dict[str, tuple[Callable[[], RobotModel], str]] = {
    "paper-arm": (paper_arm, "the paper's normalised 6-DOF arm: 1 m links, 10 kg thin bars"),
    "puma560": (puma560, "Unimation Puma 560: Armstrong-Khatib-Burdick parameters, Corke's DH"),
    "ur5e": (ur5e, "Universal Robots UR5e: UR's DH, masses, inertias and limits (ROS 2 description)"),
    "ur10e": (ur10e, "Universal Robots UR10e: UR's DH, masses, inertias and limits (ROS 2 description)"),
}


class UnknownRobotError(ValueError):
    """The name is neither a built-in robot nor a readable robot file."""


def load_robot(name_or_path: str | Path, tip: str | None = None) -> RobotModel:
    """Load a built-in robot by name, or a robot from a URDF file.

    Parameters
    ----------
    name_or_path : str or Path
        A built-in name (see :data:`BUILTIN_ROBOTS`) or a path to a ``.urdf`` file.
    tip : str, optional
        For URDF files: the link the chain ends at.
    """
    key = str(name_or_path)
    if key in BUILTIN_ROBOTS:
        return BUILTIN_ROBOTS[key][0]()
    path = Path(key)
    if path.suffix.lower() == ".urdf":
        from ..io.urdf import load_urdf  # the I/O layer, only when a file is asked for

        return load_urdf(path, tip=tip)
    raise UnknownRobotError(
        f"unknown robot {key!r}: expected one of {', '.join(sorted(BUILTIN_ROBOTS))} "
        "or a path to a .urdf file"
    )
