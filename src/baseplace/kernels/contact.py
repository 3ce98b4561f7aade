"""Where the arm's capsules are and how far they are from the cell and from each other, at one
pose: the compiled pieces of :mod:`.clearance`.

The arm's collision geometry is a set of capsules (a segment and a radius) fixed in its bodies;
the obstacles are boxes, spheres, cylinders (:mod:`.distance`) and closed meshes (:mod:`.mesh`).
Every function runs at every sample of every path: element by element, allocating nothing it
can avoid.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .chain import PRISMATIC, FloatArray
from .distance import (
    Vec,
    circumradius,
    point_segment_distance_v,
    point_shape_distance_v,
    segment_segment_distance_v,
    segment_shape_distance,
    segment_shape_distance_v,
    to_frame,
)
from .mesh import Tree, segment_solid_distance

#: Distances within this of a feature's margin are always exact [m]; beyond it a cheap lower
#: bound may stand in for one (and a reported clearance there is "at least").
EXACT_BAND_M = 0.05
#: The cell as the kernels take it: obstacles' shape codes (O,), sizes (O, 3), rotations (O, 3, 3),
#: centres (O, 3), which are active (O,), the floor's height (NaN: none), the self pairs (S, 2),
#: each obstacle's mesh root node (O,; -1: a primitive), and every mesh's vertices (V, 3),
#: triangles (T, 3) and tree (:func:`.mesh.join_trees`), all in their obstacle's frame.
CellArrays = tuple[
    np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray, float, np.ndarray,
    np.ndarray, FloatArray, np.ndarray, Tree,
]  # fmt: skip
#: ``other`` codes of a contact that is not an obstacle (obstacles are 0, 1, ...).
FLOOR = -1
SELF = -2  # self-contact with capsule c is coded SELF - c
NOTHING = -(2**40)  # no geometry within reach: the clearance is +inf


@numba.njit(cache=True, nogil=True)
def body_poses(
    joint_rotation: FloatArray,
    joint_translation: FloatArray,
    joint_type: np.ndarray,
    joint_offset: FloatArray,
    base_rotation: FloatArray,
    base_translation: FloatArray,
    q: FloatArray,
    rotation: FloatArray,
    translation: FloatArray,
) -> None:
    """World poses of body 0 (the base) and bodies 1..n at joint positions ``q`` (n,), into
    ``rotation`` (n + 1, 3, 3) and ``translation`` (n + 1, 3): the chain's placement, then the
    joint's motion about or along its local z. Written out element by element: it runs at every
    sample of every path, where a small matrix product's call costs more than its arithmetic."""
    rotation[0] = base_rotation
    translation[0] = base_translation
    for i in range(q.shape[0]):
        x = q[i] + joint_offset[i]
        c, s = np.cos(x), np.sin(x)
        prismatic = joint_type[i] == PRISMATIC
        for row in range(3):
            p = translation[i, row]
            for k in range(3):
                p += rotation[i, row, k] * joint_translation[i, k]
            placed = (0.0, 0.0, 0.0)
            r0 = rotation[i, row, 0] * joint_rotation[i, 0, 0] + rotation[i, row, 1] * joint_rotation[i, 1, 0]
            r0 += rotation[i, row, 2] * joint_rotation[i, 2, 0]
            r1 = rotation[i, row, 0] * joint_rotation[i, 0, 1] + rotation[i, row, 1] * joint_rotation[i, 1, 1]
            r1 += rotation[i, row, 2] * joint_rotation[i, 2, 1]
            r2 = rotation[i, row, 0] * joint_rotation[i, 0, 2] + rotation[i, row, 1] * joint_rotation[i, 1, 2]
            r2 += rotation[i, row, 2] * joint_rotation[i, 2, 2]
            placed = (r0, r1, r2)
            if prismatic:
                rotation[i + 1, row, 0], rotation[i + 1, row, 1] = placed[0], placed[1]
                p += placed[2] * x
            else:  # turned by x about the local z
                rotation[i + 1, row, 0] = placed[0] * c + placed[1] * s
                rotation[i + 1, row, 1] = placed[1] * c - placed[0] * s
            rotation[i + 1, row, 2] = placed[2]
            translation[i + 1, row] = p


@numba.njit(cache=True, nogil=True)
def capsule_ends(
    rotation: FloatArray,
    translation: FloatArray,
    body: np.ndarray,
    a: FloatArray,
    b: FloatArray,
    ends: FloatArray,
) -> None:
    """Both ends of every capsule in the world (C, 2, 3) from the bodies' poses."""
    for c in range(body.shape[0]):
        i = body[c]
        for row in range(3):
            pa = pb = translation[i, row]
            for k in range(3):
                pa += rotation[i, row, k] * a[c, k]
                pb += rotation[i, row, k] * b[c, k]
            ends[c, 0, row], ends[c, 1, row] = pa, pb


@numba.njit(cache=True, nogil=True)
def in_frame(rotation: FloatArray, translation: FloatArray, o: int, p: Vec) -> Vec:
    """The world point ``p`` in obstacle ``o``'s frame (:func:`~.distance.to_frame`, on tuples)."""
    x, y, z = p[0] - translation[o, 0], p[1] - translation[o, 1], p[2] - translation[o, 2]
    return (
        rotation[o, 0, 0] * x + rotation[o, 1, 0] * y + rotation[o, 2, 0] * z,
        rotation[o, 0, 1] * x + rotation[o, 1, 1] * y + rotation[o, 2, 1] * z,
        rotation[o, 0, 2] * x + rotation[o, 1, 2] * y + rotation[o, 2, 2] * z,
    )


@numba.njit(cache=True, nogil=True)
def _end(ends: FloatArray, c: int, k: int) -> Vec:
    return (ends[c, k, 0], ends[c, k, 1], ends[c, k, 2])


@numba.njit(cache=True, nogil=True)
def capsule_distance(
    c: int,
    ends: FloatArray,
    radius: FloatArray,
    on_floor: np.ndarray,
    cell: CellArrays,
    sure: float,
    exact_below: float,
    inside_too: bool,
    hints: np.ndarray,
) -> tuple[float, int, bool]:
    """How far capsule ``c`` (world ends (C, 2, 3)) is from the active obstacles and the floor
    (if ``on_floor[c]``), what it nears (an obstacle's index, :data:`FLOOR` or :data:`NOTHING`),
    and whether the distance is only a lower bound.

    Each obstacle is first bounded from below twice over, cheaply: by the segment's distance from
    the obstacle's centre less the obstacle's circumradius, and by the obstacle's distance from
    the capsule's centre less the capsule's half length. It is left out when the bound is beyond
    the best so far, and the bound stands in for the distance when it is at least ``sure``.
    Otherwise the distance is exact (for a mesh, exact up to ``exact_below`` and bounded beyond:
    :func:`.mesh.segment_mesh_distance`). A mesh's distance is to its surface; ``inside_too``
    also asks whether the capsule lies inside it (negative): along a path whose samples pass, no
    capsule crosses a surface, so one that starts outside stays out. ``hints`` (C, O) holds each
    capsule's nearest triangle of each mesh at the last call (-1: none).
    """
    kind, size, rotation, translation, active, floor_z, _, root, _, _, _ = cell
    best, code, bounded = np.inf, NOTHING, False
    r = radius[c]
    e0, e1 = _end(ends, c, 0), _end(ends, c, 1)
    if on_floor[c] and np.isfinite(floor_z):
        best, code = min(e0[2], e1[2]) - floor_z - r, FLOOR
    centre = (0.5 * (e0[0] + e1[0]), 0.5 * (e0[1] + e1[1]), 0.5 * (e0[2] + e1[2]))
    reach = 0.5 * math.sqrt((e1[0] - e0[0]) ** 2 + (e1[1] - e0[1]) ** 2 + (e1[2] - e0[2]) ** 2) + r
    for o in range(kind.shape[0]):
        if not active[o]:
            continue
        shape = (size[o, 0], size[o, 1], size[o, 2])
        middle = (translation[o, 0], translation[o, 1], translation[o, 2])
        bound = point_segment_distance_v(middle, e0, e1) - circumradius(kind[o], shape) - r
        if bound >= best:
            continue
        local_centre = in_frame(rotation, translation, o, centre)
        bound = max(bound, point_shape_distance_v(kind[o], shape, local_centre) - reach)
        if bound >= best:
            continue
        if bound >= sure:
            best, code, bounded = bound, o, True
            continue
        a, b = in_frame(rotation, translation, o, e0), in_frame(rotation, translation, o, e1)
        if root[o] >= 0:  # nothing nearer than the best so far, or than sure, is worth finding
            far, below = min(best, sure) + r, exact_below + r
            d = _mesh_distance(a, b, cell, o, inside_too, far, below, hints[c])
            if d - r < best:
                best, code, bounded = d - r, o, d >= below  # at far: nothing nearer
            continue
        d = segment_shape_distance_v(kind[o], shape, a, b)[0]
        if d - r < best:
            best, code, bounded = d - r, o, False
    return best, code, bounded


@numba.njit(cache=True, nogil=True)
def _mesh_distance(
    a: Vec, b: Vec, cell: CellArrays, o: int, inside_too: bool, far: float, below: float, hints: np.ndarray
) -> float:
    """:func:`.mesh.segment_solid_distance` of the segment ``a``-``b`` (in the frame of mesh
    obstacle ``o``)."""
    _, _, _, _, _, _, _, root, vertices, triangles, tree = cell
    mesh = (vertices, triangles, tree, root[o])
    return segment_solid_distance(a, b, *mesh, inside_too, far, below, hints, o)


@numba.njit(cache=True, nogil=True)
def pair_distance(ends: FloatArray, radius: FloatArray, c1: int, c2: int) -> float:
    """Distance between capsules ``c1`` and ``c2`` (negative where they overlap)."""
    d = segment_segment_distance_v(
        _end(ends, c1, 0), _end(ends, c1, 1), _end(ends, c2, 0), _end(ends, c2, 1)
    )[0]
    return float(d - radius[c1] - radius[c2])


@numba.njit(cache=True, nogil=True)
def pair_distances(
    q: FloatArray,
    chain: tuple[FloatArray, FloatArray, np.ndarray, FloatArray],
    capsules: tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray],
    pairs: np.ndarray,
) -> FloatArray:
    """Distance between the capsules of every pair (P, 2) at every configuration (S, n), (S, P)
    [m]; negative when they overlap."""
    n = q.shape[1]
    body, a, b, radius, _ = capsules
    rotation, translation = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3))
    ends = np.empty((body.shape[0], 2, 3))
    out = np.empty((q.shape[0], pairs.shape[0]))
    for s in range(q.shape[0]):
        body_poses(
            chain[0], chain[1], chain[2], chain[3], np.eye(3), np.zeros(3), q[s], rotation, translation
        )
        capsule_ends(rotation, translation, body, a, b, ends)
        for p in range(pairs.shape[0]):
            c1, c2 = pairs[p, 0], pairs[p, 1]
            out[s, p] = pair_distance(ends, radius, c1, c2)
    return out


@numba.njit(cache=True, nogil=True)
def pedestal_contacts(
    bases: FloatArray, footprint_radius_m: float, cell: CellArrays, margin_m: FloatArray
) -> np.ndarray:
    """For each base (N, 3 | 4), the first solid (O,) that its pedestal comes closer to than the
    solid's margin (O,), or -1.

    The pedestal is the capsule of the footprint's radius around the vertical from the floor up to
    the base (the base point alone when there is no floor); the solids are those of ``cell``.
    """
    kind, size, rotation, translation, _, floor_z, _, root, vertices, triangles, tree = cell
    out = np.full(bases.shape[0], -1, dtype=np.int64)
    for i in range(bases.shape[0]):
        top = bases[i, :3].copy()
        foot = top.copy()
        if np.isfinite(floor_z):
            foot[2] = min(floor_z, top[2])
        for o in range(kind.shape[0]):
            a = to_frame(rotation[o], translation[o], foot)
            b = to_frame(rotation[o], translation[o], top)
            if root[o] >= 0:
                # a limit above zero: at 0 a pedestal inside the mesh would be cut off, unseen
                far = margin_m[o] + footprint_radius_m + 1e-9
                no_hints = np.full(kind.shape[0], -1, dtype=np.int64)
                mesh = (vertices, triangles, tree, root[o])
                d = segment_solid_distance(a, b, *mesh, True, far, far, no_hints, o)
                if d <= 0.0:  # on or across the surface: partly inside
                    d = -1e-12
            else:
                d = segment_shape_distance(kind[o], size[o], a, b)[0]
            if d - footprint_radius_m < margin_m[o]:
                out[i] = o
                break
    return out


@numba.njit(cache=True, nogil=True)
def feature_distances(
    ends: FloatArray,
    radius: FloatArray,
    on_floor: np.ndarray,
    cell: CellArrays,
    distance: FloatArray,
    nearest: np.ndarray,
) -> None:
    """Every feature's exact distance at one pose, into ``distance`` (C + S,): for each capsule
    (world ends (C, 2, 3)) the nearest of the active obstacles and the floor (:func:`capsule_distance`
    with no bound standing in), then each self pair (S, 2) of ``cell``; ``nearest`` (C,) gets what
    each capsule nears."""
    pairs = cell[6]
    n_capsules = ends.shape[0]
    no_hints = np.full((n_capsules, cell[0].shape[0]), -1, dtype=np.int64)
    for c in range(n_capsules):
        distance[c], nearest[c], _ = capsule_distance(
            c, ends, radius, on_floor, cell, np.inf, np.inf, False, no_hints
        )
    for s in range(pairs.shape[0]):
        distance[n_capsules + s] = pair_distance(ends, radius, pairs[s, 0], pairs[s, 1])
