"""Sweeps streamed to disk (the cost maps, or one criterion's cost), so that a sweep of any size
resumes where it was stopped.

A store is a folder: one ``.npy`` file per array of the maps, shape (configurations, bases),
written through memory maps step by step; ``done.npy``, one flag per step, set only once the
step's data is on disk; and ``manifest.json``, which says what the sweep is of (a fingerprint of
the robot, the task, the space and the criterion's energy mode). A sweep killed at any moment
(SIGINT, SIGTERM, SIGKILL) and run again on the same folder redoes at most the steps it was in,
and ends with the maps of an uninterrupted run. A folder that holds a sweep of another problem
is refused, never overwritten.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.lib.format import open_memmap

from .. import __version__
from ..model.task import Criterion
from .files import atomic_write_text
from .problem import InputError, PlacementProblem

FORMAT = 1
#: The arrays of the maps, with their dtypes and the value of a base not evaluated yet.
ARRAYS: dict[str, tuple[type, Any]] = {
    "feasible": (np.bool_, False),
    "reason": (np.int64, 0),
    "index_ed": (np.float64, np.nan),
    "energy_j": (np.float64, np.nan),
    "absolute_work_j": (np.float64, np.nan),
    "critic_torque_nm": (np.float64, np.nan),
}


def fingerprint(problem: PlacementProblem, criterion: Criterion, step: int, content: str = "maps") -> str:
    """A digest of everything the arrays depend on (and of the step the store is cut into, and of
    what the store holds: ``"maps"``, or for one criterion's cost its label)."""
    digest = hashlib.sha256()

    def add(value: Any) -> None:
        if isinstance(value, np.ndarray):
            digest.update(str((value.dtype.str, value.shape)).encode())
            digest.update(np.ascontiguousarray(value).tobytes())
        else:
            digest.update(repr(value).encode())

    chain, robot, task, space = problem.robot.chain, problem.robot, problem.task, problem.space
    parts: list[Any] = [(name, getattr(chain, name)) for name in sorted(vars(chain))]
    parts += [robot.name, robot.ik, robot.position_limits, robot.velocity_limits, robot.torque_limits]
    parts += [(m.start, m.goal, m.duration_s, m.payload_kg) for m in task.moves]
    parts += [task.profile, task.payload_kg, task.configuration, space.names, *space.values]
    parts += [criterion.energy, criterion.energy_joints, criterion.critic_joint, step, __version__, content]
    collision = robot.collision
    parts += [collision.body, collision.a, collision.b, collision.radius, collision.body_names]
    cell = task.cell
    if cell is not None:
        parts += [cell.floor_z, cell.clearance_m, cell.footprint_radius_m, cell.self_collision]
        parts += [cell.self_collision_ignore, cell.self_collision_check]
        for solid in (*cell.obstacles, *cell.keep_out):
            parts += [(solid.name, solid.kind, solid.size, solid.rotation, solid.position)]
            parts += [(solid.vertices, solid.triangles)]
        parts += [len(cell.obstacles)]
    for part in parts:
        for value in part if isinstance(part, tuple) else (part,):
            add(value)
    return digest.hexdigest()


class SweepStore:
    """The on-disk arrays of a cost-map sweep (see the module's notes).

    Parameters
    ----------
    folder : path
    problem : PlacementProblem
    criterion : Criterion
    labels : tuple of str
        The configurations, one row of every array each.
    step : int
        Bases per step.
    arrays : dict, optional
        Name -> (dtype, value of a base not evaluated yet) of the arrays; the maps' by default.
    content : str
        What the arrays are, in the fingerprint: ``"maps"``, or the criterion whose cost they hold.
    """

    def __init__(
        self,
        folder: str | Path,
        problem: PlacementProblem,
        criterion: Criterion,
        labels: tuple[str, ...],
        step: int,
        arrays: dict[str, tuple[type, Any]] = ARRAYS,
        content: str = "maps",
    ):
        self.folder = Path(folder)
        self.step = step
        self.size = problem.space.size
        self.steps = -(-self.size // step)
        manifest = {
            "format": FORMAT,
            "fingerprint": fingerprint(problem, criterion, step, content),
            "bases": self.size,
            "configurations": list(labels),
            "step": step,
            "what": f"{problem.robot.name}, {len(problem.task.moves)} moves, {problem.space.describe()}",
        }
        path = self.folder / "manifest.json"
        shape = (len(labels), self.size)
        if path.exists():
            try:
                found = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise InputError(str(path), "", f"not a sweep's manifest ({exc})") from None
            if found.get("fingerprint") != manifest["fingerprint"]:
                raise InputError(
                    str(self.folder),
                    "",
                    f"holds a sweep of another problem ({found.get('what', 'unknown')}); "
                    "give another folder or remove this one",
                )
            self.arrays = {name: open_memmap(self.folder / f"{name}.npy", mode="r+") for name in arrays}
            self.done = open_memmap(self.folder / "done.npy", mode="r+")
            if self.done.shape != (self.steps,) or any(a.shape != shape for a in self.arrays.values()):
                raise InputError(str(self.folder), "", "the sweep's files are damaged; remove the folder")
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        self.arrays = {}
        for name, (dtype, blank) in arrays.items():
            array = open_memmap(self.folder / f"{name}.npy", mode="w+", dtype=dtype, shape=shape)
            array[:] = blank
            array.flush()
            self.arrays[name] = array
        self.done = open_memmap(self.folder / "done.npy", mode="w+", dtype=np.bool_, shape=(self.steps,))
        self.done[:] = False
        self.done.flush()
        atomic_write_text(path, json.dumps(manifest, indent=2) + "\n")  # last: the store is whole

    def is_done(self, start: int, stop: int) -> bool:
        """Whether every step within bases ``[start, stop)`` is on disk."""
        return bool(self.done[start // self.step : -(-stop // self.step)].all())

    def finish(self, start: int, stop: int) -> None:
        """Flush bases ``[start, stop)`` (whole steps, or the tail), then mark their steps done."""
        for array in self.arrays.values():
            array.flush()
        self.done[start // self.step : -(-stop // self.step)] = True
        self.done.flush()
