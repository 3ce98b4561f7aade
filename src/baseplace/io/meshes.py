"""Triangle meshes from files (STL, OBJ, PLY, ... as trimesh reads them), size-limited."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: The largest mesh file read [bytes].
MAX_MESH_FILE_BYTES = 64 * 2**20


class MeshReadError(ValueError):
    """A mesh file that cannot be used: ``str()`` is ``"<file>: <reason>"``."""

    def __init__(self, file: Path, reason: str):
        self.file, self.reason = file, reason
        super().__init__(f"{file}: {reason}")


def read_mesh(path: str | Path) -> tuple[NDArray[np.float64], NDArray[np.int64], bool]:
    """Vertices (V, 3), triangles (T, 3) and whether the surface is closed (watertight).

    Raises
    ------
    MeshReadError
        A file that is missing, not a regular file, too large, or not a mesh trimesh can read.
    """
    import trimesh  # only where a mesh is read: it is slow to import

    file = Path(path)
    if not file.is_file():
        raise MeshReadError(file, "no such file")
    if file.stat().st_size > MAX_MESH_FILE_BYTES:
        raise MeshReadError(file, f"larger than {MAX_MESH_FILE_BYTES // 2**20} MiB")
    try:
        loaded: Any = trimesh.load(str(file), force="mesh")
        vertices = np.asarray(loaded.vertices, dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(loaded.faces, dtype=np.int64).reshape(-1, 3)
        closed = bool(loaded.is_watertight)
    except Exception as exc:  # whatever trimesh raises for a file it cannot read
        raise MeshReadError(file, f"not a mesh trimesh can read ({type(exc).__name__}: {exc})") from None
    if not len(faces) or not np.all(np.isfinite(vertices)):
        raise MeshReadError(file, "no triangles with finite vertices")
    return vertices, faces, closed
