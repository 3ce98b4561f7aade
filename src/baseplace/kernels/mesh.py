"""Distances from segments to triangle meshes, through a bounding-volume hierarchy.

A mesh obstacle is a closed triangle surface (a solid). Its triangles are sorted into a binary
tree of axis-aligned boxes (:func:`build_tree`, in numpy, once per mesh); a query walks the tree
depth first and leaves out every box that cannot hold a triangle nearer than the best found so
far. The distance from a segment to a triangle is exact: zero where the segment pierces it, else
the least of its ends' distances to the triangle and its distances to the triangle's three edges.
Whether a point lies inside the solid is the parity of a ray's crossings.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import FloatArray
from .distance import Vec, point_segment_distance_v, segment_segment_distance_v, vec

#: Triangles per leaf of the tree.
LEAF_TRIANGLES = 4
#: How loose a distance to a mesh may be above the range where it must be exact, as a share of
#: the excess (see :func:`segment_mesh_distance`).
LOOSENESS = 0.25
_EPS = 1e-12

Tree = tuple[FloatArray, FloatArray, NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]


def build_tree(vertices: FloatArray, triangles: NDArray[np.int64]) -> tuple[Tree, NDArray[np.int64]]:
    """The box tree of a mesh: ``(low (N, 3), high (N, 3), child (N,), start (N,), count (N,))``
    per node, node 0 the root; an inner node's children are ``child`` and ``child + 1``, a leaf
    (``count > 0``) holds the triangles ``order[start : start + count]``. Returns the tree and
    the triangles in that order (T, 3)."""
    corners = vertices[triangles]  # (T, 3, 3)
    t_low, t_high, centre = corners.min(axis=1), corners.max(axis=1), corners.mean(axis=1)
    order = np.arange(len(triangles))
    most = 2 * len(triangles) + 1  # a binary tree with at most one leaf per triangle
    low, high = np.zeros((most, 3)), np.zeros((most, 3))
    child, start, count = (np.zeros(most, dtype=np.int64) for _ in range(3))
    used = 1
    pending = [(0, len(triangles), 0)]  # (first, past, node): a range of `order` and its node
    while pending:
        first, past, node = pending.pop()
        members = order[first:past]
        low[node], high[node] = t_low[members].min(axis=0), t_high[members].max(axis=0)
        if past - first <= LEAF_TRIANGLES:
            start[node], count[node] = first, past - first
            continue
        axis = int(np.argmax(high[node] - low[node]))
        order[first:past] = members[np.argsort(centre[members, axis], kind="stable")]
        middle = (first + past) // 2
        child[node], used = used, used + 2
        pending += [(first, middle, int(child[node])), (middle, past, int(child[node]) + 1)]
    tree = (
        low[:used].copy(),
        high[:used].copy(),
        child[:used].copy(),
        start[:used].copy(),
        count[:used].copy(),
    )
    return tree, np.ascontiguousarray(triangles[order], dtype=np.int64)


@numba.njit(cache=True, nogil=True)
def _sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@numba.njit(cache=True, nogil=True)
def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(cache=True, nogil=True)
def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@numba.njit(cache=True, nogil=True)
def _gap(p: Vec, a: Vec, u: Vec, t: float) -> float:
    """Distance from ``p`` to ``a + t u``."""
    d = (p[0] - a[0] - t * u[0], p[1] - a[1] - t * u[1], p[2] - a[2] - t * u[2])
    return math.sqrt(_dot(d, d))


@numba.njit(cache=True, nogil=True)
def _point_triangle(p: Vec, a: Vec, b: Vec, c: Vec) -> float:
    """Distance from a point to a triangle (Ericson, *Real-Time Collision Detection*, 5.1.5:
    the Voronoi region of the nearest vertex, edge or face), on tuples: it runs per triangle. A
    triangle of no area (a repeated corner, or three in a line) is its edges."""
    ab, ac, ap = _sub(b, a), _sub(c, a), _sub(p, a)
    n = _cross(ab, ac)
    if _dot(n, n) <= 1e-24 * _dot(ab, ab) * _dot(ac, ac) or _dot(n, n) == 0.0:
        return min(
            point_segment_distance_v(p, a, b),
            point_segment_distance_v(p, b, c),
            point_segment_distance_v(p, c, a),
        )
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return math.sqrt(_dot(ap, ap))
    bp = _sub(p, b)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return math.sqrt(_dot(bp, bp))
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0 and d1 - d3 > 0.0:
        return _gap(p, a, ab, d1 / (d1 - d3))
    cp = _sub(p, c)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    if d6 >= 0.0 and d5 <= d6:
        return math.sqrt(_dot(cp, cp))
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0 and d2 - d6 > 0.0:
        return _gap(p, a, ac, d2 / (d2 - d6))
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0 and (d4 - d3) + (d5 - d6) > 0.0:
        return _gap(p, b, _sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)))
    denom = 1.0 / (va + vb + vc)
    v, w = vb * denom, vc * denom
    q = (a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w)
    d = _sub(p, q)
    return math.sqrt(_dot(d, d))


@numba.njit(cache=True, nogil=True)
def point_triangle_distance(p: FloatArray, a: FloatArray, b: FloatArray, c: FloatArray) -> float:
    """Distance from a point to a triangle, all (3,)."""
    return _point_triangle(vec(p), vec(a), vec(b), vec(c))


@numba.njit(cache=True, nogil=True)
def _meets(origin: Vec, direction: Vec, a: Vec, b: Vec, c: Vec) -> float:
    """Parameter ``t`` where the line ``origin + t direction`` meets the triangle (Möller and
    Trumbore), or NaN when it misses."""
    e1, e2 = _sub(b, a), _sub(c, a)
    h = _cross(direction, e2)
    det = _dot(e1, h)
    if abs(det) < _EPS * _dot(e1, e1) * _dot(e2, e2) + 1e-300:
        return np.nan
    s = _sub(origin, a)
    u = _dot(s, h) / det
    if u < 0.0 or u > 1.0:
        return np.nan
    q = _cross(s, e1)
    v = _dot(direction, q) / det
    if v < 0.0 or u + v > 1.0:
        return np.nan
    return _dot(e2, q) / det


@numba.njit(cache=True, nogil=True)
def segment_triangle_distance(
    p0: FloatArray, p1: FloatArray, a: FloatArray, b: FloatArray, c: FloatArray
) -> float:
    """Exact distance between a segment and a triangle, all (3,): see
    :func:`segment_triangle_distance_v`."""
    return segment_triangle_distance_v(vec(p0), vec(p1), vec(a), vec(b), vec(c))


@numba.njit(cache=True, nogil=True)
def segment_triangle_distance_v(s0: Vec, s1: Vec, a: Vec, b: Vec, c: Vec) -> float:
    """Exact distance between a segment and a triangle: 0 where it pierces the triangle, else the
    least of its ends' distances to the triangle and its distances to the three edges."""
    t = _meets(s0, _sub(s1, s0), a, b, c)
    if t >= 0.0 and t <= 1.0:
        return 0.0
    best = min(_point_triangle(s0, a, b, c), _point_triangle(s1, a, b, c))
    best = min(best, segment_segment_distance_v(s0, s1, a, b)[0])
    best = min(best, segment_segment_distance_v(s0, s1, b, c)[0])
    return min(best, segment_segment_distance_v(s0, s1, c, a)[0])


@numba.njit(cache=True, nogil=True)
def _corners(vertices: FloatArray, triangles: np.ndarray, t: int) -> tuple[Vec, Vec, Vec]:
    """Triangle ``t``'s corners."""
    i, j, k = triangles[t, 0], triangles[t, 1], triangles[t, 2]
    return (
        (vertices[i, 0], vertices[i, 1], vertices[i, 2]),
        (vertices[j, 0], vertices[j, 1], vertices[j, 2]),
        (vertices[k, 0], vertices[k, 1], vertices[k, 2]),
    )


@numba.njit(cache=True, nogil=True)
def _box_bound(p0: Vec, p1: Vec, low: FloatArray, high: FloatArray, node: int) -> float:
    """A lower bound on the distance from a segment to a node's box: the larger of the gap
    between the box and the segment's own bounding box, and the distance from the box's centre
    to the segment less the box's half diagonal (the tighter one for a long slanted segment)."""
    gap = 0.0
    for k in range(3):
        s_low, s_high = min(p0[k], p1[k]), max(p0[k], p1[k])
        gap = max(gap, low[node, k] - s_high, s_low - high[node, k])
    centre = (
        0.5 * (low[node, 0] + high[node, 0]),
        0.5 * (low[node, 1] + high[node, 1]),
        0.5 * (low[node, 2] + high[node, 2]),
    )
    hx, hy, hz = (
        0.5 * (high[node, 0] - low[node, 0]),
        0.5 * (high[node, 1] - low[node, 1]),
        0.5 * (high[node, 2] - low[node, 2]),
    )
    return max(gap, point_segment_distance_v(centre, p0, p1) - math.sqrt(hx * hx + hy * hy + hz * hz))


@numba.njit(cache=True, nogil=True)
def segment_mesh_distance(
    p0: FloatArray,
    p1: FloatArray,
    vertices: FloatArray,
    triangles: np.ndarray,
    tree: Tree,
    root: int,
    best: float,
    exact_below: float = math.inf,
) -> float:
    """Distance from a segment to a mesh's surface, or ``best`` if nothing is nearer (pass
    ``np.inf`` for the exact distance); the mesh's vertices (V, 3), triangles (T, 3) in the tree's
    order and tree as :func:`build_tree` gives them (``root`` its first node), all in one frame
    with the segment.

    With ``exact_below`` finite, a distance above it is only bounded from below: boxes within
    :data:`LOOSENESS` of the way from ``exact_below`` to the best so far are not opened, and the
    result is a lower bound that far below the best found. At or below ``exact_below`` it is
    exact (a contact is never softened)."""
    return nearest_triangle(p0, p1, vertices, triangles, tree, root, best, exact_below, -1)[0]


@numba.njit(cache=True, nogil=True)
def nearest_triangle(
    p0: FloatArray | Vec,
    p1: FloatArray | Vec,
    vertices: FloatArray,
    triangles: np.ndarray,
    tree: Tree,
    root: int,
    best: float,
    exact_below: float,
    hint: int,
) -> tuple[float, int]:
    """:func:`segment_mesh_distance` and the triangle attaining it (-1 if none is nearer than
    ``best``), starting from the triangle ``hint`` (-1: none): the nearest one at the previous
    sample of a path usually still is, and a good first distance prunes most of the tree.
    ``p0`` and ``p1`` are arrays (3,) or :data:`~.distance.Vec` tuples."""
    low, high, child, start, count = tree
    s0, s1 = vec(p0), vec(p1)
    found = -1
    if hint >= 0:
        d = segment_triangle_distance_v(s0, s1, *_corners(vertices, triangles, hint))
        if d < best:
            best, found = d, hint
    stack = np.empty(64, dtype=np.int64)
    stack[0], top = root, 0
    while top >= 0:
        node = stack[top]
        top -= 1
        if _box_bound(s0, s1, low, high, node) >= best - LOOSENESS * max(best - exact_below, 0.0):
            continue
        if count[node] > 0:
            for t in range(start[node], start[node] + count[node]):
                d = segment_triangle_distance_v(s0, s1, *_corners(vertices, triangles, t))
                if d < best:
                    best, found = d, t
            continue
        # the nearer child on top, so that it is searched first and prunes the other
        first, second = child[node], child[node] + 1
        if _box_bound(s0, s1, low, high, first) > _box_bound(s0, s1, low, high, second):
            first, second = second, first
        stack[top + 1], stack[top + 2] = second, first
        top += 2
    return best - LOOSENESS * max(best - exact_below, 0.0), found


#: Directions of the rays that decide inside from outside: generic (no mesh edge of an axis-aligned
#: or diagonal face lies along them), and three of them voting, so that a ray through an edge or
#: a vertex, counted twice or not at all, is outvoted.
_RAYS = (
    (0.3180271300710478, 0.5437560288311141, 0.7767943269015915),
    (-0.6859943405700354, 0.3429971702850177, 0.6415476743423289),
    (0.2867696798867245, -0.8317463591286154, 0.4752549627839451),
)


@numba.njit(cache=True, nogil=True)
def _crossings(
    origin: Vec, direction: Vec, vertices: FloatArray, triangles: np.ndarray, tree: Tree, root: int
) -> int:
    """How many triangles a ray from ``origin`` crosses."""
    low, high, child, start, count = tree
    crossings = 0
    stack = np.empty(64, dtype=np.int64)
    stack[0], top = root, 0
    while top >= 0:
        node = stack[top]
        top -= 1
        # the ray leaves out a box it cannot enter (slab test)
        t_in, t_out = 0.0, np.inf
        for k in range(3):
            t0, t1 = (low[node, k] - origin[k]) / direction[k], (high[node, k] - origin[k]) / direction[k]
            t_in, t_out = max(t_in, min(t0, t1)), min(t_out, max(t0, t1))
        if t_in > t_out:
            continue
        if count[node] > 0:
            for t in range(start[node], start[node] + count[node]):
                if _meets(origin, direction, *_corners(vertices, triangles, t)) > 0.0:
                    crossings += 1
            continue
        stack[top + 1], stack[top + 2] = child[node], child[node] + 1
        top += 2
    return crossings


@numba.njit(cache=True, nogil=True)
def point_in_mesh(
    p: FloatArray | Vec, vertices: FloatArray, triangles: np.ndarray, tree: Tree, root: int
) -> bool:
    """Whether a point (an array (3,) or a :data:`~.distance.Vec`) lies inside a closed mesh: an
    odd number of crossings of a ray from it, by the vote of three rays in generic directions
    (:data:`_RAYS`)."""
    origin = vec(p)
    votes = 0
    for direction in _RAYS:
        votes += _crossings(origin, direction, vertices, triangles, tree, root) % 2
    return votes >= 2


@numba.njit(cache=True, nogil=True)
def segment_solid_distance(
    p0: FloatArray | Vec,
    p1: FloatArray | Vec,
    vertices: FloatArray,
    triangles: np.ndarray,
    tree: Tree,
    root: int,
    inside_too: bool,
    best: float,
    exact_below: float,
    hints: np.ndarray,
    at: int,
) -> float:
    """:func:`segment_mesh_distance` (``best`` if nothing is nearer), negative (minus that
    distance) when ``inside_too`` and the segment lies inside the solid: a segment that crosses no
    surface is all inside or all out. ``hints[at]`` is the nearest triangle of the last call for
    this capsule and mesh (-1: none), and is kept up to date (:func:`nearest_triangle`). The
    segment's ends are arrays (3,) or :data:`~.distance.Vec` tuples."""
    d, found = nearest_triangle(p0, p1, vertices, triangles, tree, root, best, exact_below, hints[at])
    if found >= 0:
        hints[at] = found
    # d is 0 for a segment on the surface, or when nothing is nearer than a limit of 0
    if d >= 0.0 and inside_too and point_in_mesh(p0, vertices, triangles, tree, root):
        return -d if d > 0.0 else -1e-12
    return d


def join_trees(
    meshes: list[tuple[FloatArray, NDArray[np.int64]]],
) -> tuple[NDArray[np.int64], FloatArray, NDArray[np.int64], Tree]:
    """Several meshes ``(vertices, triangles)`` as one set of arrays: each one's root node (M,),
    all vertices, all triangles (indices into them) and one tree whose nodes and leaves point
    into its own part."""
    roots, vertices, triangles = [], [np.zeros((0, 3))], [np.zeros((0, 3), dtype=np.int64)]
    parts: list[list[np.ndarray]] = [[np.zeros((0, 3))], [np.zeros((0, 3))], [], [], []]
    n_vertices = n_triangles = n_nodes = 0
    for mesh_vertices, mesh_triangles in meshes:
        (low, high, child, start, count), ordered = build_tree(mesh_vertices, mesh_triangles)
        roots.append(n_nodes)
        vertices.append(mesh_vertices)
        triangles.append(ordered + n_vertices)
        for k, (part, shift) in enumerate(
            ((low, None), (high, None), (child, n_nodes), (start, n_triangles), (count, None))
        ):
            if shift is None:
                parts[k].append(part)
            else:  # an inner node's child and a leaf's start, into the joined arrays
                leaf = count > 0
                parts[k].append(
                    np.where(leaf, part, part + shift) if k == 2 else np.where(leaf, part + shift, 0)
                )
        n_vertices += len(mesh_vertices)
        n_triangles += len(mesh_triangles)
        n_nodes += len(low)
    tree = (
        np.ascontiguousarray(np.concatenate(parts[0]), dtype=float),
        np.ascontiguousarray(np.concatenate(parts[1]), dtype=float),
        np.concatenate([*parts[2], np.zeros(0, dtype=np.int64)]).astype(np.int64),
        np.concatenate([*parts[3], np.zeros(0, dtype=np.int64)]).astype(np.int64),
        np.concatenate([*parts[4], np.zeros(0, dtype=np.int64)]).astype(np.int64),
    )
    return (
        np.array(roots, dtype=np.int64),
        np.ascontiguousarray(np.concatenate(vertices), dtype=float),
        np.ascontiguousarray(np.concatenate(triangles), dtype=np.int64),
        tree,
    )
