"""Sweeps streamed to disk (the cost maps, or one criterion's cost), so that a sweep of any size
resumes where it was stopped.

A store is a folder: one ``.npy`` file per array of the maps, shape (configurations, bases),
written in place step by step; ``done.npy``, one flag per step, set only once the step's data is
on disk; and ``manifest.json``, which says what the sweep is of (a fingerprint of
the robot, the task, the space and the criterion's energy mode). A sweep killed at any moment
(SIGINT, SIGTERM, SIGKILL) and run again on the same folder redoes at most the steps it was in,
and ends with the maps of an uninterrupted run. A folder that holds a sweep of another problem
is refused, never overwritten.

The files are read and written by offset, never mapped into memory: the pages of a memory map
stay in the process's resident memory once touched, so a map of 8 million bases peaked at 2.6 GB.
Reading a store goes block by block (:meth:`SweepStore.read`), and memory stays bounded whatever
the size of the space.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import __version__
from ..model.task import Criterion
from .files import atomic_write_text
from .problem import InputError, PlacementProblem

FORMAT = 1
#: The arrays of the maps, with their dtypes and the value of a base not evaluated yet in
#: memory (a store's files hold zeros there: only the steps marked done are read).
ARRAYS: dict[str, tuple[type, Any]] = {
    "feasible": (np.bool_, False),
    "reason": (np.int64, 0),
    "index_ed": (np.float64, np.nan),
    "energy_j": (np.float64, np.nan),
    "absolute_work_j": (np.float64, np.nan),
    "critic_torque_nm": (np.float64, np.nan),
}
#: Bytes of the maps' arrays per base and configuration.
BASE_BYTES = sum(np.dtype(dtype).itemsize for dtype, _ in ARRAYS.values())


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
    """The on-disk arrays of a sweep (see the module's notes).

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
        The files hold zeros where no step has been written: only the steps marked done are read.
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
            try:
                self.files = {name: _NpyFile.open(self.folder / f"{name}.npy", shape) for name in arrays}
                self._done = _NpyFile.open(self.folder / "done.npy", (self.steps,))
            except (OSError, ValueError):
                raise InputError(
                    str(self.folder), "", "the sweep's files are damaged; remove the folder"
                ) from None
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        self.files = {
            name: _NpyFile.create(self.folder / f"{name}.npy", np.dtype(dtype), shape)
            for name, (dtype, _) in arrays.items()
        }
        self._done = _NpyFile.create(self.folder / "done.npy", np.dtype(np.bool_), (self.steps,))
        atomic_write_text(path, json.dumps(manifest, indent=2) + "\n")  # last: the store is whole

    @property
    def done(self) -> NDArray[np.bool_]:
        """Per step (steps,), whether its data is on disk."""
        return self._done.read(0, 0, self.steps)

    def is_done(self, start: int, stop: int) -> bool:
        """Whether every step within bases ``[start, stop)`` is on disk."""
        first, last = start // self.step, -(-stop // self.step)
        return bool(self._done.read(0, first, last).all())

    def write(self, row: int, start: int, values: Mapping[str, ArrayLike]) -> None:
        """Write configuration ``row``'s values of bases ``[start, start + len)``, one 1-D array
        per name of the store (all of them)."""
        for name, file in self.files.items():
            file.write(row, start, values[name])

    def read(self, start: int, stop: int, names: Sequence[str] | None = None) -> dict[str, np.ndarray]:
        """Arrays ``names`` (every one by default) at bases ``[start, stop)``, (configurations,
        stop - start) each, read from the files (not mapped into memory, so a pass over a large
        store holds only this block)."""
        return {name: self.files[name].read_rows(start, stop) for name in names or self.files}

    def finish(self, start: int, stop: int) -> None:
        """Sync bases ``[start, stop)`` (whole steps, or the tail) to disk, then mark their steps
        done."""
        for file in self.files.values():
            file.sync()
        first, last = start // self.step, -(-stop // self.step)
        self._done.write(0, first, np.ones(last - first, dtype=np.bool_))
        self._done.sync()


@dataclass(frozen=True)
class _NpyFile:
    """A ``.npy`` file of a C-ordered 1-D or 2-D array, read and written in place by offset
    (a seek, then a read or a write): no memory map, whose pages would stay in the process's
    resident memory."""

    path: Path
    dtype: np.dtype[Any]
    shape: tuple[int, ...]
    offset: int  # bytes of the header

    @classmethod
    def create(cls, path: Path, dtype: np.dtype[Any], shape: tuple[int, ...]) -> _NpyFile:
        """A new file of zeros (sparse: nothing is written but the header)."""
        header = {"descr": np.lib.format.dtype_to_descr(dtype), "fortran_order": False, "shape": shape}
        with open(path, "wb") as fh:
            np.lib.format.write_array_header_1_0(fh, header)
            offset = fh.tell()
            fh.truncate(offset + int(np.prod(shape)) * dtype.itemsize)
        return cls(path, dtype, shape, offset)

    @classmethod
    def open(cls, path: Path, shape: tuple[int, ...]) -> _NpyFile:
        """An existing file, checked to hold an array of ``shape`` (ValueError if not)."""
        with open(path, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            read_header = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            found, fortran, dtype = read_header(fh)
            offset = fh.tell()
            size = os.fstat(fh.fileno()).st_size
        if tuple(found) != shape or fortran or size != offset + int(np.prod(shape)) * dtype.itemsize:
            raise ValueError(f"{path}: not an array of shape {shape}")
        return cls(path, dtype, shape, offset)

    @property
    def _columns(self) -> int:
        return self.shape[-1]

    def _at(self, row: int, start: int) -> int:
        return self.offset + (row * self._columns + start) * self.dtype.itemsize

    def write(self, row: int, start: int, values: ArrayLike) -> None:
        """Write ``values`` (1-D) into row ``row`` from column ``start`` on."""
        array = np.ascontiguousarray(values, dtype=self.dtype)
        if array.ndim != 1 or not (0 <= start and start + len(array) <= self._columns):
            raise ValueError(f"{self.path}: {array.shape} values from column {start} do not fit a row")
        data = array.data.cast("B")
        with open(self.path, "r+b") as fh:
            fh.seek(self._at(row, start))
            fh.write(data)

    def read(self, row: int, start: int, stop: int, out: np.ndarray | None = None) -> np.ndarray:
        """Row ``row``'s values at columns ``[start, stop)`` (into ``out`` if given)."""
        if not 0 <= start <= stop <= self._columns:
            raise ValueError(f"{self.path}: columns [{start}, {stop}) are not within a row")
        out = np.empty(stop - start, dtype=self.dtype) if out is None else out
        with open(self.path, "rb") as fh:
            fh.seek(self._at(row, start))
            if fh.readinto(out.data.cast("B")) != out.nbytes:
                raise OSError(f"{self.path}: shorter than its header says")
        return out

    def read_rows(self, start: int, stop: int) -> np.ndarray:
        """Every row's values at columns ``[start, stop)``, (rows, stop - start)."""
        rows = self.shape[0] if len(self.shape) == 2 else 1
        out = np.empty((rows, stop - start), dtype=self.dtype)
        for row in range(rows):
            self.read(row, start, stop, out[row])
        return out

    def sync(self) -> None:
        """Put what was written on disk (it survives a killed process at once, a power cut from
        here on)."""
        with open(self.path, "rb") as fh:
            os.fsync(fh.fileno())
