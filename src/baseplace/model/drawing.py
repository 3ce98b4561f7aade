"""Triangle meshes fixed in a robot's bodies, for drawing only (the collision check uses capsules).

A URDF robot gets one from its ``<collision>`` elements: a mesh as its convex outline (the convex
hull, its vertices merged on a coarsening grid until at most :data:`MAX_ELEMENT_VERTICES` remain,
so that a page animating it stays a few MB), a box, cylinder or sphere as its surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import FloatArray

#: Most vertices kept of one collision element's outline.
MAX_ELEMENT_VERTICES = 80


@dataclass(frozen=True, eq=False)
class BodyMeshes:
    """Triangles fixed in the bodies of a chain.

    Attributes
    ----------
    body : ndarray of int, shape (V,)
        Body of each vertex (0 = base, ``i`` = moved by joint ``i``).
    vertices : ndarray, shape (V, 3)
        In the body's frame [m].
    triangles : ndarray of int, shape (T, 3)
        Indices into ``vertices``.
    source : str
    """

    body: NDArray[np.int64]
    vertices: FloatArray
    triangles: NDArray[np.int64]
    source: str = ""

    def __post_init__(self) -> None:
        v = len(self.body)
        if (
            np.shape(self.vertices) != (v, 3)
            or np.ndim(self.triangles) != 2
            or np.shape(self.triangles)[1] != 3
        ):
            raise ValueError("body meshes: body (V,), vertices (V, 3) and triangles (T, 3) expected")
        if len(self.triangles) and (np.min(self.triangles) < 0 or np.max(self.triangles) >= v):
            raise ValueError("body meshes: a triangle names a vertex that does not exist")

    def posed(self, frames: FloatArray) -> FloatArray:
        """The vertices in the frame the bodies' poses ``frames`` (..., n + 1, 4, 4) are given in,
        shape (..., V, 3)."""
        pose = frames[..., self.body, :, :]
        return np.asarray(np.einsum("...vij,vj->...vi", pose[..., :3, :3], self.vertices) + pose[..., :3, 3])


def convex_outline(
    points: FloatArray, max_vertices: int = MAX_ELEMENT_VERTICES
) -> tuple[FloatArray, NDArray[np.int64]]:
    """The convex hull of ``points`` (P, 3) with at most ``max_vertices`` vertices: vertices and
    triangles. Vertices are merged cell by cell on a grid that coarsens until few enough remain."""
    import trimesh  # only where a URDF's mesh is outlined: it is slow to import

    hull = trimesh.convex.convex_hull(np.asarray(points, dtype=float))
    cells = 16
    while len(hull.vertices) > max_vertices and cells >= 2:
        low, high = hull.vertices.min(axis=0), hull.vertices.max(axis=0)
        size = np.maximum(high - low, 1e-9) / cells
        keys = np.floor((hull.vertices - low) / size).astype(np.int64)
        _, group = np.unique(keys, axis=0, return_inverse=True)
        merged = np.zeros((group.max() + 1, 3))
        np.add.at(merged, group.ravel(), hull.vertices)
        merged /= np.bincount(group.ravel())[:, None]
        hull = trimesh.convex.convex_hull(merged)
        cells //= 2
    return np.asarray(hull.vertices, dtype=np.float64), np.asarray(hull.faces, dtype=np.int64)


def join(parts: list[tuple[int, FloatArray, NDArray[np.int64]]], source: str) -> BodyMeshes:
    """One :class:`BodyMeshes` of ``(body, vertices, triangles)`` parts."""
    body, vertices, triangles, offset = [], [], [], 0
    for index, v, t in parts:
        body.append(np.full(len(v), index, dtype=np.int64))
        vertices.append(v)
        triangles.append(t + offset)
        offset += len(v)
    return BodyMeshes(
        np.concatenate(body) if body else np.zeros(0, dtype=np.int64),
        np.concatenate(vertices) if vertices else np.zeros((0, 3)),
        np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64),
        source,
    )
