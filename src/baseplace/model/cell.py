"""The robot's cell: obstacles, the floor, keep-out zones and the pedestal's footprint.

Shapes are solids placed in the world frame: a box by its half extents about its centre, a
cylinder by its radius and half length about its centre with its axis along its local z, a
sphere by its radius. A base is infeasible when its pedestal (a vertical column of the footprint's
radius from the floor up to the base) enters a keep-out zone or an obstacle, or when a link comes
closer than ``clearance_m`` to an obstacle, the floor or another link during the cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kernels import bounds
from ..kernels.shapes import BOX, CYLINDER, SPHERE

#: Shape names, as the task file writes them, and their kernel codes (a mesh is a box to every
#: kernel that only needs a bound: its bounding box, which holds it).
SHAPE_CODES = {"box": BOX, "sphere": SPHERE, "cylinder": CYLINDER, "mesh": BOX}
#: The most triangles a mesh obstacle may have.
MAX_MESH_TRIANGLES = 2_000_000


@dataclass(frozen=True, eq=False, init=False)
class Solid:
    """A named solid in the world frame.

    Attributes
    ----------
    name : str
    kind : {"box", "sphere", "cylinder", "mesh"}
    size : ndarray, shape (3,)
        Box: half extents [m]; sphere: ``(radius, 0, 0)``; cylinder: ``(radius, half_length, 0)``;
        mesh: half extents of its bounding box.
    rotation : ndarray, shape (3, 3)
        Orientation of the shape's frame in the world.
    position : ndarray, shape (3,)
        Centre [m] (a mesh's: its bounding box's).
    vertices : ndarray, shape (V, 3)
        A mesh's vertices in the shape's frame [m] (empty for the other kinds).
    triangles : ndarray of int, shape (T, 3)
        A mesh's triangles, indices into ``vertices``, wound consistently (a closed surface).
    """

    name: str
    kind: str
    size: NDArray[np.float64]
    rotation: NDArray[np.float64]
    position: NDArray[np.float64]
    vertices: NDArray[np.float64]
    triangles: NDArray[np.int64]

    def __init__(
        self,
        name: str,
        kind: str,
        size: ArrayLike,
        position: ArrayLike,
        rotation: ArrayLike | None = None,
        vertices: ArrayLike | None = None,
        triangles: ArrayLike | None = None,
    ) -> None:
        if kind not in SHAPE_CODES:
            raise ValueError(f"{name}: unknown shape {kind!r}; choose from {', '.join(SHAPE_CODES)}")
        size_arr = np.zeros(3)
        given = np.atleast_1d(np.asarray(size, dtype=float))
        size_arr[: given.size] = given[:3]
        used = {"box": 3, "sphere": 1, "cylinder": 2, "mesh": 3}[kind]
        if given.size != used:
            raise ValueError(f"{name}: a {kind} takes {used} size value(s), got {given.size}")
        for value in size_arr[:used]:
            if not value > 0:
                raise ValueError(f"{name}: sizes must be positive, got {value:g}")
        bounds.lengths_m(size_arr, f"{name}: size")
        position_arr = bounds.lengths_m(np.asarray(position, dtype=float).reshape(3), f"{name}: position")
        rotation_arr = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float).reshape(3, 3)
        if not np.allclose(rotation_arr @ rotation_arr.T, np.eye(3), atol=1e-9):
            raise ValueError(f"{name}: rotation must be orthonormal")
        vertices_arr = (
            np.zeros((0, 3)) if vertices is None else np.array(vertices, dtype=float).reshape(-1, 3)
        )
        triangles_arr = (
            np.zeros((0, 3), dtype=np.int64)
            if triangles is None
            else np.array(triangles, dtype=np.int64).reshape(-1, 3)
        )
        if kind == "mesh":
            if not len(triangles_arr) or len(triangles_arr) > MAX_MESH_TRIANGLES:
                raise ValueError(
                    f"{name}: a mesh needs 1 to {MAX_MESH_TRIANGLES:,} triangles, got {len(triangles_arr):,}"
                )
            if triangles_arr.min() < 0 or triangles_arr.max() >= len(vertices_arr):
                raise ValueError(f"{name}: a triangle names a vertex the mesh does not have")
            bounds.lengths_m(vertices_arr, f"{name}: vertices")
        for arr in (size_arr, position_arr, rotation_arr, vertices_arr, triangles_arr):
            arr.setflags(write=False)
        object.__setattr__(self, "name", str(name))
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "size", size_arr)
        object.__setattr__(self, "rotation", rotation_arr)
        object.__setattr__(self, "position", position_arr)
        object.__setattr__(self, "vertices", vertices_arr)
        object.__setattr__(self, "triangles", triangles_arr)

    @classmethod
    def mesh(
        cls,
        name: str,
        vertices: ArrayLike,
        triangles: ArrayLike,
        position: ArrayLike,
        rotation: ArrayLike | None = None,
    ) -> Solid:
        """A closed triangle mesh: ``vertices`` (V, 3) [m] in its own frame, placed at
        ``position`` (where its frame's origin goes) and ``rotation``."""
        v = np.asarray(vertices, dtype=float).reshape(-1, 3)
        if not len(v) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: a mesh needs finite vertices")
        low, high = v.min(axis=0), v.max(axis=0)
        centre, half = 0.5 * (low + high), np.maximum(0.5 * (high - low), 1e-9)
        turn = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
        at = np.asarray(position, dtype=float) + turn @ centre
        return cls(name, "mesh", half, at, turn, v - centre, triangles)

    @classmethod
    def box(
        cls, name: str, extents_m: ArrayLike, position: ArrayLike, rotation: ArrayLike | None = None
    ) -> Solid:
        """A box of full side lengths ``extents_m`` (3,) centred at ``position``."""
        return cls(name, "box", 0.5 * np.asarray(extents_m, dtype=float), position, rotation)

    @classmethod
    def cylinder(
        cls,
        name: str,
        radius_m: float,
        length_m: float,
        position: ArrayLike,
        rotation: ArrayLike | None = None,
    ) -> Solid:
        """A cylinder of full length ``length_m`` along its local z, centred at ``position``."""
        return cls(name, "cylinder", (radius_m, 0.5 * length_m), position, rotation)

    @classmethod
    def sphere(cls, name: str, radius_m: float, position: ArrayLike) -> Solid:
        return cls(name, "sphere", (radius_m,), position)

    def surface(self, segments: int = 24) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """The solid's surface as triangles in the world, for drawing: vertices (V, 3) [m] and
        triangles (T, 3), indices into them; round shapes with ``segments`` around."""
        if self.kind == "mesh":
            local, triangles = self.vertices, self.triangles
        elif self.kind == "box":
            local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * self.size
            quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
            triangles = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
        elif self.kind == "cylinder":
            local, triangles = _round_surface(np.array([1.0, 1.0]), np.array([-1.0, 1.0]), segments)
            local = local * [self.size[0], self.size[0], self.size[1]]
        else:
            lat = np.linspace(0.0, np.pi, segments // 2 + 1)
            local, triangles = _round_surface(np.sin(lat), -np.cos(lat), segments)
            local = local * self.size[0]
        return np.asarray(local @ self.rotation.T + self.position, dtype=np.float64), np.asarray(
            triangles, dtype=np.int64
        )


def _round_surface(
    radius: NDArray[np.float64], height: NDArray[np.float64], segments: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A surface of revolution about z through rings of ``radius`` at ``height`` (bottom to top),
    closed at both ends by a centre vertex."""
    turn = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    rings = np.stack(
        [
            radius[:, None] * np.cos(turn)[None],
            radius[:, None] * np.sin(turn)[None],
            np.broadcast_to(height[:, None], (len(height), segments)),
        ],
        axis=-1,
    ).reshape(-1, 3)
    bottom, top = len(rings), len(rings) + 1
    vertices = np.vstack([rings, [[0.0, 0.0, height[0]], [0.0, 0.0, height[-1]]]])
    triangles = []
    for r in range(len(height) - 1):
        for k in range(segments):
            a, b = r * segments + k, r * segments + (k + 1) % segments
            triangles += [(a, b, b + segments), (a, b + segments, a + segments)]
    last = (len(height) - 1) * segments
    for k in range(segments):
        triangles += [(bottom, (k + 1) % segments, k), (top, last + k, last + (k + 1) % segments)]
    return vertices, np.array(triangles, dtype=np.int64)


@dataclass(frozen=True)
class Cell:
    """What surrounds the robot.

    Attributes
    ----------
    obstacles : tuple of Solid
        No link may come closer than ``clearance_m`` to these, nor may the pedestal touch them.
    keep_out : tuple of Solid
        Zones the pedestal may not stand in (links may pass over them).
    floor_z : float or None
        Height of the floor plane [m]; no floor when None. Links other than the base link stay
        ``clearance_m`` above it.
    clearance_m : float
        Links closer than this to anything count as touching [m].
    footprint_radius_m : float
        Radius of the pedestal's footprint [m] (0: the base point alone).
    self_collision : bool
        Whether links are checked against each other.
    self_collision_ignore, self_collision_check : tuple of (str, str)
        Link pairs never checked, and pairs always checked, whatever the automatic choice.
    """

    obstacles: tuple[Solid, ...] = ()
    keep_out: tuple[Solid, ...] = ()
    floor_z: float | None = None
    clearance_m: float = 0.0
    footprint_radius_m: float = 0.0
    self_collision: bool = True
    self_collision_ignore: tuple[tuple[str, str], ...] = field(default_factory=tuple)
    self_collision_check: tuple[tuple[str, str], ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "keep_out", tuple(self.keep_out))
        if self.floor_z is not None:
            object.__setattr__(self, "floor_z", bounds.length_m(self.floor_z, "cell floor"))
        object.__setattr__(
            self, "clearance_m", bounds.within(self.clearance_m, "cell clearance", 0, 1.0, "m")
        )
        radius = bounds.within(self.footprint_radius_m, "cell base_footprint radius", 0, 100.0, "m")
        object.__setattr__(self, "footprint_radius_m", radius)
        names = [s.name for s in (*self.obstacles, *self.keep_out)]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ValueError(f"cell: the name {repeated[0]!r} is given twice")
        for what in ("self_collision_ignore", "self_collision_check"):
            pairs = tuple((str(a), str(b)) for a, b in getattr(self, what))
            object.__setattr__(self, what, pairs)

    @property
    def meshes(self) -> tuple[Solid, ...]:
        """The mesh obstacles, in the order of :attr:`obstacles`."""
        return tuple(s for s in self.obstacles if s.kind == "mesh")

    def arrays(
        self, solids: tuple[Solid, ...]
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Kernel arrays of solids: codes (O,), sizes (O, 3), rotations (O, 3, 3), centres (O, 3)."""
        kind = np.array([SHAPE_CODES[s.kind] for s in solids], dtype=np.int64)
        size = np.array([s.size for s in solids], dtype=float).reshape(-1, 3)
        rotation = np.array([s.rotation for s in solids], dtype=float).reshape(-1, 3, 3)
        position = np.array([s.position for s in solids], dtype=float).reshape(-1, 3)
        return kind, size, rotation, position
