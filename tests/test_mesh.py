"""Mesh obstacles (:mod:`baseplace.kernels.mesh`) against independent references.

* ``segment_mesh_distance`` against coal's distance between a zero-radius capsule and the same
  mesh as a BVH, and against a brute-force minimum over every triangle (which the tree's pruning
  must reproduce bit for bit), on closed meshes made by trimesh: convex and not, up to 10k faces.
* ``point_triangle_distance`` and ``segment_triangle_distance`` against a reference written here
  (projection onto the plane, else the nearest edge; a segment's distance by minimising that
  convex function along it), dense sampling of the triangle, coal on single triangles, and
  constructed cases whose distance is known in closed form (every Voronoi region, parallel,
  piercing and grazing segments, degenerate triangles).
* ``point_in_mesh`` and ``segment_solid_distance`` against trimesh's ``contains``.
* ``join_trees``: each joined mesh answers as it does alone.
* End to end: a mesh box and the primitive box it copies give the same verdicts for the paper arm.
"""

from __future__ import annotations

import inspect
import time
from dataclasses import dataclass
from functools import cache, cached_property

import coal
import numba
import numpy as np
import pytest
import trimesh

from baseplace.evaluate import evaluate
from baseplace.kernels.mesh import (
    Tree,
    build_tree,
    join_trees,
    point_in_mesh,
    point_triangle_distance,
    segment_mesh_distance,
    segment_solid_distance,
    segment_triangle_distance,
)
from baseplace.kernels.reasons import Reason
from baseplace.model.cell import Cell, Solid
from baseplace.model.registry import load_robot
from baseplace.model.task import Move, Task

#: coal distances above this are separated (compared to SAME_M); at or below it, touching
CONTACT_M = 1e-9
SAME_M = 1e-6
#: the kernels against the exact reference written here, on coordinates of order 1 m
EXACT_M = 1e-12
#: what the timing test measured, for the report (not asserted)
TIMINGS_US: dict[str, float] = {}


# --- meshes ----------------------------------------------------------------------------------------


def _blob() -> trimesh.Trimesh:
    """A random non-convex closed mesh: an icosphere whose vertices move along their own rays (a
    radial graph, so the surface stays closed and free of self-intersections)."""
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    rng = np.random.default_rng(7)
    radius = rng.uniform(0.25, 0.55, len(sphere.vertices))
    return trimesh.Trimesh(sphere.vertices * radius[:, None], sphere.faces, process=False)


MAKERS = {
    "icosphere": lambda: trimesh.creation.icosphere(subdivisions=3, radius=0.5),
    "box": lambda: trimesh.creation.box([0.6, 0.4, 0.8]),
    "cylinder": lambda: trimesh.creation.cylinder(0.3, 0.8, sections=64),
    "torus": lambda: trimesh.creation.torus(0.4, 0.15, major_sections=32, minor_sections=16),
    "blob": _blob,
    "torus_10k": lambda: trimesh.creation.torus(0.4, 0.15, major_sections=100, minor_sections=50),
}
FACES = {"icosphere": 1280, "box": 12, "cylinder": 256, "torus": 1024, "blob": 1280, "torus_10k": 10_000}


@dataclass(eq=False)
class Mesh:
    name: str
    shape: trimesh.Trimesh  # in the frame the queries use

    @property
    def vertices(self) -> np.ndarray:
        return np.ascontiguousarray(self.shape.vertices, dtype=float)

    @property
    def faces(self) -> np.ndarray:
        return np.ascontiguousarray(self.shape.faces, dtype=np.int64)

    @cached_property
    def built(self) -> tuple[Tree, np.ndarray]:
        return build_tree(self.vertices, self.faces)

    @property
    def tree(self) -> Tree:
        return self.built[0]

    @property
    def ordered(self) -> np.ndarray:
        return self.built[1]

    @cached_property
    def coal(self) -> coal.BVHModelOBBRSS:
        return coal_mesh(self.vertices, self.faces)


@cache
def mesh(name: str, placed: bool = False) -> Mesh:
    """A closed mesh, in its maker's frame or (``placed``) turned and moved by a fixed pose."""
    shape = MAKERS[name]()
    assert shape.is_watertight and shape.is_winding_consistent and len(shape.faces) == FACES[name]
    if placed:
        rng = np.random.default_rng(len(name))
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = random_rotation(rng), rng.uniform(-0.5, 0.5, 3)
        shape = shape.copy()
        shape.apply_transform(pose)
    return Mesh(name, shape)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def surface_points(rng: np.random.Generator, shape: trimesh.Trimesh, n: int) -> tuple[np.ndarray, ...]:
    """n points uniform on the surface, their faces' outward normals and a unit tangent each."""
    area = shape.area_faces
    face = rng.choice(len(area), n, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(n)), rng.random(n)
    weights = np.column_stack([1 - r1, r1 * (1 - r2), r1 * r2])
    points = np.einsum("ni,nij->nj", weights, shape.vertices[shape.faces[face]])
    normal = shape.face_normals[face]
    tangent = unit(np.cross(normal, rng.normal(size=(n, 3))))
    return points, normal, tangent


# --- coal ------------------------------------------------------------------------------------------


def coal_mesh(vertices: np.ndarray, faces: np.ndarray) -> coal.BVHModelOBBRSS:
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(faces), len(vertices))
    model.addVertices(np.ascontiguousarray(vertices, dtype=float))
    model.addTriangles(np.ascontiguousarray(faces, dtype=np.int64))
    model.endModel()
    return model


def coal_segment_distance(p0: np.ndarray, p1: np.ndarray, model: coal.CollisionGeometry) -> float:
    """coal's distance from the segment p0-p1 (a capsule of radius 0 along its local z, or a
    point) to ``model`` at the identity; negative in penetration."""
    length = float(np.linalg.norm(p1 - p0))
    rotation = np.eye(3)
    if length < 1e-12:
        shape: coal.CollisionGeometry = coal.Sphere(0.0)
    else:
        z = (p1 - p0) / length
        x = unit(np.cross(np.eye(3)[int(np.argmin(np.abs(z)))], z))
        rotation, shape = np.column_stack([x, np.cross(z, x), z]), coal.Capsule(0.0, length)
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-10
    pose = coal.Transform3s(rotation, 0.5 * (p0 + p1))
    return float(coal.distance(shape, pose, model, coal.Transform3s(), request, coal.DistanceResult()))


def assert_like_coal(found: np.ndarray, reference: np.ndarray, what: str) -> None:
    """Equal to SAME_M where coal says apart; at most SAME_M where coal says touching."""
    apart = reference > CONTACT_M
    error = np.abs(found - reference)
    worst = int(np.argmax(np.where(apart, error, 0.0)))
    assert np.all(error[apart] <= SAME_M), (what, worst, found[worst], reference[worst])
    touching = ~apart
    assert np.all(found[touching] <= SAME_M), (what, found[touching].max())


# --- numba loops: the tree and brute force over many queries -----------------------------------------


@numba.njit  # no cache: a cached caller keeps an old copy of the kernels it calls
def tree_distances(p0, p1, vertices, triangles, tree, root):
    out = np.empty(p0.shape[0])
    for i in range(p0.shape[0]):
        out[i] = segment_mesh_distance(p0[i], p1[i], vertices, triangles, tree, root, np.inf)
    return out


@numba.njit  # no cache: a cached caller keeps an old copy of the kernels it calls
def brute_distances(p0, p1, vertices, triangles):
    out = np.full(p0.shape[0], np.inf)
    for i in range(p0.shape[0]):
        for t in range(triangles.shape[0]):
            a, b, c = vertices[triangles[t, 0]], vertices[triangles[t, 1]], vertices[triangles[t, 2]]
            out[i] = min(out[i], segment_triangle_distance(p0[i], p1[i], a, b, c))
    return out


@numba.njit  # no cache: a cached caller keeps an old copy of the kernels it calls
def insides(points, vertices, triangles, tree, root):
    out = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = point_in_mesh(points[i], vertices, triangles, tree, root)
    return out


def solid_distances(p0, p1, vertices, triangles, tree, root, inside_too):
    """segment_solid_distance row by row, exact. What it takes after ``inside_too`` changed while
    these tests were written (the best so far, where it may stop being exact, a per-capsule hint),
    so each further argument is chosen by its annotation: a float at infinity (exact), an array
    of hints at -1 (none), an int at 0."""
    extra = []
    for p in list(inspect.signature(segment_solid_distance.py_func).parameters.values())[7:]:
        if p.default is not inspect.Parameter.empty:
            continue
        kind = str(p.annotation)
        extra.append(np.full(1, -1, dtype=np.int64) if "ndarray" in kind else 0 if kind == "int" else np.inf)
    return np.array(
        [
            segment_solid_distance(a, b, vertices, triangles, tree, root, inside_too, *extra)
            for a, b in zip(p0, p1, strict=True)
        ]
    )


@numba.njit  # no cache: a cached caller keeps an old copy of the kernels it calls
def triangle_distances(p0, p1, a, b, c):
    """Row by row: the point p0's distance to its triangle, and the segment p0-p1's."""
    out = np.empty((p0.shape[0], 2))
    for i in range(p0.shape[0]):
        out[i, 0] = point_triangle_distance(p0[i], a[i], b[i], c[i])
        out[i, 1] = segment_triangle_distance(p0[i], p1[i], a[i], b[i], c[i])
    return out


# --- the exact reference for one triangle, in numpy ---------------------------------------------------


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.sum(u * v, axis=-1)


def ref_point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    dd = _dot(d, d)
    t = np.clip(_dot(p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * d), axis=-1)


def ref_point_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance from points to triangles (broadcast): the height above the plane where the foot
    falls inside, else the nearest edge."""
    edges = np.minimum(
        np.minimum(ref_point_segment(p, a, b), ref_point_segment(p, b, c)), ref_point_segment(p, c, a)
    )
    n = np.cross(b - a, c - a)
    nn = np.linalg.norm(n, axis=-1)
    normal = n / np.where(nn > 0, nn, 1.0)[..., None]
    height = _dot(p - a, normal)
    foot = p - height[..., None] * normal
    inside = (nn > 1e-14) & (_dot(np.cross(b - a, foot - a), n) >= 0)
    inside &= (_dot(np.cross(c - b, foot - b), n) >= 0) & (_dot(np.cross(a - c, foot - c), n) >= 0)
    return np.where(inside, np.abs(height), edges)


def ref_segment_triangle(
    p0: np.ndarray, p1: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray
) -> np.ndarray:
    """Row by row: the least point-triangle distance along each segment. The distance to a convex
    set is convex along a line, so a coarse scan brackets the minimum and golden sections close
    in on it."""
    d = p1 - p0

    def f(u: np.ndarray) -> np.ndarray:  # u (N, K)
        return ref_point_triangle(p0[:, None] + u[..., None] * d[:, None], a[:, None], b[:, None], c[:, None])

    grid = np.linspace(0.0, 1.0, 129)
    scan = f(np.broadcast_to(grid, (len(p0), len(grid))))
    k = np.argmin(scan, axis=1)
    low, high = grid[np.maximum(k - 1, 0)], grid[np.minimum(k + 1, len(grid) - 1)]
    ratio = 0.5 * (np.sqrt(5.0) - 1.0)
    for _ in range(90):
        x1, x2 = high - ratio * (high - low), low + ratio * (high - low)
        left = f(np.column_stack([x1, x2]))
        keep_left = left[:, 0] < left[:, 1]
        high, low = np.where(keep_left, x2, high), np.where(keep_left, low, x1)
    return np.minimum(scan.min(axis=1), f(0.5 * (low + high)[:, None])[:, 0])


def voronoi_region(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Which feature of each triangle is nearest each point: 0 the face, 1 an edge, 2 a vertex."""
    n = np.cross(b - a, c - a)
    foot = p - (_dot(p - a, n) / _dot(n, n))[:, None] * n
    inside = (_dot(np.cross(b - a, foot - a), n) >= 0) & (_dot(np.cross(c - b, foot - b), n) >= 0)
    inside &= _dot(np.cross(a - c, foot - c), n) >= 0
    best, interior = np.full(len(p), np.inf), np.zeros(len(p), dtype=bool)
    for e0, e1 in ((a, b), (b, c), (c, a)):
        d = e1 - e0
        t = _dot(p - e0, d) / _dot(d, d)
        dist = ref_point_segment(p, e0, e1)
        better = dist < best
        best, interior = np.where(better, dist, best), np.where(better, (t > 1e-9) & (t < 1 - 1e-9), interior)
    return np.where(inside, 0, np.where(interior, 1, 2))


# --- 1. segment_mesh_distance ----------------------------------------------------------------------


def mesh_segments(
    rng: np.random.Generator, m: Mesh, per_kind: int = 30
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Segments of every kind about a mesh's surface: (p0 (N, 3), p1 (N, 3)) by kind."""
    size = float(np.linalg.norm(m.shape.extents))
    centre = m.shape.bounds.mean(axis=0)
    out = {}
    s, n, t = surface_points(rng, m.shape, per_kind)
    h1, h2 = rng.uniform(1e-3, 0.1, (2, per_kind, 1))
    slant = n + rng.uniform(-1, 1, (per_kind, 1)) * t
    out["crossing"] = s + h1 * slant, s - h2 * slant  # through the surface point s
    s, n, t = surface_points(rng, m.shape, per_kind)
    out["touching"] = s, s + rng.uniform(1e-3, 0.1, (per_kind, 1)) * unit(n + 0.5 * t)
    s, n, t = surface_points(rng, m.shape, per_kind)
    near = s + 10 ** rng.uniform(-5, -2, (per_kind, 1)) * n
    out["near"] = near, near + rng.uniform(0, 0.05, (per_kind, 1)) * t
    s, n, t = surface_points(rng, m.shape, per_kind)
    under = s - 10 ** rng.uniform(-5, -2, (per_kind, 1)) * n
    out["under"] = under, under + rng.uniform(0, 0.05, (per_kind, 1)) * t
    far = centre + unit(rng.normal(size=(per_kind, 3))) * rng.uniform(1.0, 3.0, (per_kind, 1)) * size
    out["far"] = far, far + rng.normal(size=(per_kind, 3)) * 0.3
    low, high = m.shape.bounds
    a, b = rng.uniform(1.3 * low - 0.3 * high, 1.3 * high - 0.3 * low, (2, per_kind, 3))
    out["through"] = a, b  # long, across the bounding box
    s, n, _ = surface_points(rng, m.shape, per_kind)
    points = s + rng.uniform(-0.02, 0.02, (per_kind, 1)) * n
    out["point near"] = points, points.copy()
    out["point far"] = far.copy(), far.copy()
    return out


@pytest.mark.parametrize("name", list(MAKERS))
def test_segment_mesh_distance_matches_coal_and_brute_force(name):
    m = mesh(name, placed=name in ("box", "torus"))
    rng = np.random.default_rng(sum(map(ord, name)))
    kinds = mesh_segments(rng, m)
    p0 = np.ascontiguousarray(np.concatenate([v[0] for v in kinds.values()]))
    p1 = np.ascontiguousarray(np.concatenate([v[1] for v in kinds.values()]))
    kind = np.repeat(list(kinds), [len(v[0]) for v in kinds.values()])
    found = tree_distances(p0, p1, m.vertices, m.ordered, m.tree, 0)
    reference = np.array([coal_segment_distance(a, b, m.coal) for a, b in zip(p0, p1, strict=True)])
    assert_like_coal(found, reference, name)
    # the tree only leaves out boxes no nearer than the best: the same minimum, bit for bit (on
    # every third segment of the largest mesh, to save time)
    k = slice(None, None, 3 if len(m.faces) > 5000 else 1)
    np.testing.assert_array_equal(found[k], brute_distances(p0[k], p1[k], m.vertices, m.faces))
    # every kind of case occurred
    contact = reference <= CONTACT_M
    assert contact[kind == "crossing"].all() and (found[kind == "crossing"] <= 1e-12).all()
    assert (found[kind == "touching"] <= 1e-12).all()
    assert contact.sum() >= 60
    assert ((reference > CONTACT_M) & (reference < 1e-2)).sum() >= 30  # near, from outside or in
    assert ((reference > 1e-5) & (reference < 1e-3)).sum() >= 5
    assert (reference > 0.5).sum() >= 25
    assert (p0 == p1).all(axis=1).sum() == 60
    assert ((kind == "point near") & ~contact).sum() >= 20


def test_segment_mesh_distance_returns_the_bound_when_nothing_is_nearer():
    m = mesh("icosphere")
    rng = np.random.default_rng(3)
    p0 = rng.uniform(-1, 1, (200, 3))
    p1 = p0 + rng.normal(size=(200, 3)) * 0.2
    exact = tree_distances(p0, p1, m.vertices, m.ordered, m.tree, 0)
    assert (exact > 0.05).sum() > 150
    for i in range(len(p0)):
        for best in (0.5 * exact[i], exact[i], 2 * exact[i] + 1e-3):
            got = segment_mesh_distance(p0[i], p1[i], m.vertices, m.ordered, m.tree, 0, best)
            assert got == min(best, exact[i])


def test_segment_triangle_distance_matches_coal_on_single_triangles():
    rng = np.random.default_rng(11)
    n = 400
    a, b, c = rng.normal(size=(3, n, 3))
    centre = (a + b + c) / 3
    normal = unit(np.cross(b - a, c - a))
    scale = 10 ** rng.uniform(-4, 0, (n, 1))
    p0 = centre + rng.normal(size=(n, 3)) * 0.7 + scale * normal
    p1 = p0 + rng.normal(size=(n, 3)) * rng.uniform(0, 1.5, (n, 1))
    # a third from just above a point of the face to just below it
    inner = np.einsum("ni,inj->nj", rng.dirichlet([2, 2, 2], n), np.stack([a, b, c]))
    choice = rng.random((n, 1))
    p0 = np.where(choice < 0.3, inner + scale * normal, p0)
    across = inner - scale * rng.uniform(0.5, 2.0, (n, 1)) * normal + rng.normal(size=(n, 3)) * 0.1 * scale
    p1 = np.where(choice < 0.3, across, np.where(choice < 0.4, p0, p1))
    # and some from there along the face, rising or falling a little
    along = np.cross(normal, rng.normal(size=(n, 3))) * 0.3 + rng.uniform(-0.5, 1, (n, 1)) * scale * normal
    near = (choice >= 0.4) & (choice < 0.55)
    p0, p1 = np.where(near, inner + scale * normal, p0), np.where(near, inner + scale * normal + along, p1)
    found = triangle_distances(p0, p1, a, b, c)[:, 1]
    reference = np.array(
        [
            coal_segment_distance(
                p0[i], p1[i], coal_mesh(np.stack([a[i], b[i], c[i]]), np.array([[0, 1, 2]]))
            )
            for i in range(n)
        ]
    )
    assert_like_coal(found, reference, "single triangles")
    np.testing.assert_allclose(found, ref_segment_triangle(p0, p1, a, b, c), rtol=0, atol=EXACT_M)
    assert (reference <= CONTACT_M).sum() >= 40 and (reference > 0.1).sum() >= 100
    assert ((reference > CONTACT_M) & (reference < 1e-2)).sum() >= 20


def test_timing_on_the_10k_triangle_mesh():
    """µs per query through a numba loop (printed, not asserted); the answers still checked."""
    m = mesh("torus_10k")
    rng = np.random.default_rng(5)
    n = 200
    s, normal, tangent = surface_points(rng, m.shape, n)
    near0 = s + 10 ** rng.uniform(-4, -2, (n, 1)) * normal
    near1 = near0 + rng.uniform(0, 0.1, (n, 1)) * tangent
    far0 = unit(rng.normal(size=(n, 3))) * rng.uniform(2.0, 3.0, (n, 1))
    far1 = far0 + rng.normal(size=(n, 3)) * 0.3
    for what, p0, p1 in (("near", near0, near1), ("far", far0, far1)):
        p0, p1 = np.ascontiguousarray(p0), np.ascontiguousarray(p1)
        tree_distances(p0[:1], p1[:1], m.vertices, m.ordered, m.tree, 0)  # compiled and warm
        start = time.perf_counter()
        got = tree_distances(p0, p1, m.vertices, m.ordered, m.tree, 0)
        TIMINGS_US[what] = 1e6 * (time.perf_counter() - start) / n
        print(f"segment_mesh_distance, 10k triangles, {what}: {TIMINGS_US[what]:.0f} µs per query")
        k = slice(0, 20)
        np.testing.assert_array_equal(got[k], brute_distances(p0[k], p1[k], m.vertices, m.faces))
        if what == "near":
            assert (got < 0.2).all() and (got > 0).sum() > 0.75 * n
        else:
            assert (got > 0.5).all()


# --- 2. one triangle ---------------------------------------------------------------------------------


def test_point_and_segment_triangle_distances_match_the_reference_on_random_cases():
    rng = np.random.default_rng(2)
    n = 3000
    a, b, c = rng.normal(size=(3, n, 3))
    normal = unit(np.cross(b - a, c - a))
    spread = rng.choice([0.05, 0.5, 2.0], (n, 1))
    p0 = (a + b + c) / 3 + rng.normal(size=(n, 3)) * spread + normal * rng.normal(size=(n, 1)) * spread
    p1 = p0 + rng.normal(size=(n, 3)) * rng.choice([0.0, 0.1, 1.0, 3.0], (n, 1))
    found = triangle_distances(p0, p1, a, b, c)
    np.testing.assert_allclose(found[:, 0], ref_point_triangle(p0, a, b, c), rtol=0, atol=EXACT_M)
    segment_ref = ref_segment_triangle(p0, p1, a, b, c)
    np.testing.assert_allclose(found[:, 1], segment_ref, rtol=0, atol=EXACT_M)
    assert (found[:, 1] <= found[:, 0]).all()
    region = voronoi_region(p0, a, b, c)
    assert np.bincount(region, minlength=3).min() >= 300, np.bincount(region)
    assert (segment_ref < 1e-12).sum() >= 300  # piercing
    assert (found[segment_ref < 1e-12, 1] == 0.0).mean() > 0.95  # found by the crossing, exactly


def test_the_reference_itself_against_dense_sampling_of_the_triangle():
    """The numpy reference, and the kernel, never above the nearest of ~5,000 sampled points of the
    triangle, and below it by at most the sampling's spacing."""
    rng = np.random.default_rng(4)
    k = 100
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    u, v = i[keep] / k, j[keep] / k
    for _ in range(20):
        a, b, c = rng.normal(size=(3, 3))
        samples = a + u[:, None] * (b - a) + v[:, None] * (c - a)
        p = rng.normal(size=(100, 3)) * rng.choice([0.1, 1.0], (100, 1)) + (a + b + c) / 3
        sampled = np.linalg.norm(p[:, None] - samples[None], axis=-1).min(axis=1)
        spacing = max(np.linalg.norm(b - a), np.linalg.norm(c - a), np.linalg.norm(c - b)) / k
        for d in (
            ref_point_triangle(p, a, b, c),
            triangle_distances(p, p, *(np.repeat(x[None], 100, axis=0) for x in (a, b, c)))[:, 0],
        ):
            assert (d <= sampled + 1e-12).all() and (sampled - d <= spacing).all()


def _frame(rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """A random triangle and, in its plane, each edge's outward normal and each vertex's outward
    direction; the unit normal."""
    a, b, c = rng.normal(size=(3, 3))
    n = unit(np.cross(b - a, c - a))
    out = []
    for e0, e1, other in ((a, b, c), (b, c, a), (c, a, b)):
        m = unit(np.cross(e1 - e0, n))
        out.append(m if np.dot(m, other - e0) < 0 else -m)
    corner = [
        unit(-(unit(b - a) + unit(c - a))),
        unit(-(unit(a - b) + unit(c - b))),
        unit(-(unit(a - c) + unit(b - c))),
    ]
    return a, b, c, n, np.array(out), np.array(corner)


def test_a_point_above_each_voronoi_region_and_special_segments_give_known_distances():
    rng = np.random.default_rng(9)
    cases: list[tuple[np.ndarray, np.ndarray, float, np.ndarray]] = []  # p0, p1, distance, triangle
    for _ in range(40):
        a, b, c, n, edge_out, corner_out = _frame(rng)
        tri = np.stack([a, b, c])
        h, s = rng.uniform(0.01, 1.0) * rng.choice([-1, 1]), rng.uniform(0.01, 1.0)
        w = rng.dirichlet([2, 2, 2])
        inner, inner2 = w @ tri, rng.dirichlet([2, 2, 2]) @ tri
        # a point above the face, each vertex and each edge (inside its region)
        cases.append((inner + h * n, inner + h * n, abs(h), tri))
        for k, (e0, e1) in enumerate(((a, b), (b, c), (c, a))):
            vertex = tri[k]
            cases.append((vertex + s * corner_out[k] + h * n,) * 2 + (np.hypot(s, h), tri))
            on_edge = e0 + rng.uniform(0.05, 0.95) * (e1 - e0)
            cases.append((on_edge + s * edge_out[k] + h * n,) * 2 + (np.hypot(s, h), tri))
            # parallel to the plane and beyond this edge, along it
            along = e0 + rng.uniform(0.05, 0.45) * (e1 - e0), e0 + rng.uniform(0.55, 0.95) * (e1 - e0)
            cases.append(
                (along[0] + s * edge_out[k] + h * n, along[1] + s * edge_out[k] + h * n, np.hypot(s, h), tri)
            )
            # in the plane, beyond the edge
            cases.append((along[0] + s * edge_out[k], along[1] + s * edge_out[k], s, tri))
            # crossing the plane beside the edge, outside the triangle
            cases.append((on_edge + s * edge_out[k] + h * n, on_edge + s * edge_out[k] - h * n, s, tri))
            # through a point of the edge, and through the vertex, across the plane
            slant = h * (n + rng.uniform(-1, 1) * edge_out[k])
            cases.append((on_edge + slant, on_edge - 2 * slant, 0.0, tri))
            cases.append((vertex + slant, vertex - 0.5 * slant, 0.0, tri))
        # parallel above the face, and parallel from above the face out past an edge
        cases.append((inner + h * n, inner2 + h * n, abs(h), tri))
        cases.append(
            (inner + h * n, inner + 5.0 * (inner - w @ np.roll(tri, 1, axis=0)) + h * n, abs(h), tri)
        )
        # in the plane across the whole triangle
        cases.append((inner - 5 * (inner2 - inner), inner + 5 * (inner2 - inner), 0.0, tri))
        # piercing the face, ending on it, and short of it along the same line
        cases.append((inner + h * n, inner - h * n, 0.0, tri))
        cases.append((inner, inner + h * n, 0.0, tri))
        cases.append((inner + h * n, inner + 2 * h * n, abs(h), tri))
    p0, p1, expected, tris = (np.array(x) for x in zip(*cases, strict=True))
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    found = triangle_distances(p0, p1, a, b, c)
    point = (p0 == p1).all(axis=1)
    assert point.sum() == 40 * 7
    np.testing.assert_allclose(found[point, 0], expected[point], rtol=0, atol=EXACT_M)
    np.testing.assert_allclose(found[:, 1], expected, rtol=0, atol=EXACT_M)
    np.testing.assert_allclose(ref_segment_triangle(p0, p1, a, b, c), expected, rtol=0, atol=EXACT_M)
    assert np.bincount(voronoi_region(p0[point], a[point], b[point], c[point])).tolist() == [40, 120, 120]
    assert (expected == 0).sum() == 40 * 9


def test_degenerate_triangles_give_the_distance_to_their_segment_or_point():
    """A triangle of zero area (three points on a line, a repeated vertex, or all three at one
    point) is the segment or point its vertices span; STL files hold such slivers."""
    rng = np.random.default_rng(13)
    n = 300
    a, d = rng.normal(size=(2, n, 3))
    shape = np.arange(n) % 3
    b = np.where((shape == 0)[:, None], a + d, a)  # 0: on a line, 1: b repeats a, 2: one point
    c = np.where((shape == 2)[:, None], a, a + rng.uniform(-2, 3, (n, 1)) * d)
    p0 = rng.normal(size=(n, 3))
    p1 = p0 + rng.normal(size=(n, 3))
    spanned = np.stack([a, b, c], axis=1)
    first = np.take_along_axis(spanned, np.argmin(spanned @ d[:, :, None], axis=1)[:, :, None], 1)[:, 0]
    last = np.take_along_axis(spanned, np.argmax(spanned @ d[:, :, None], axis=1)[:, :, None], 1)[:, 0]
    found = triangle_distances(p0, p1, a, b, c)
    np.testing.assert_allclose(found[:, 0], ref_point_segment(p0, first, last), rtol=0, atol=EXACT_M)
    np.testing.assert_allclose(
        found[:, 1], ref_segment_triangle(p0, p1, first, last, last), rtol=0, atol=EXACT_M
    )


# --- 3. inside or out ----------------------------------------------------------------------------------

INSIDE_MESHES = ["icosphere", "box", "cylinder", "torus", "blob"]


@pytest.mark.parametrize("placed", [False, True], ids=["own frame", "turned"])
@pytest.mark.parametrize("name", INSIDE_MESHES)
def test_point_in_mesh_agrees_with_trimesh(name, placed):
    m = mesh(name, placed)
    rng = np.random.default_rng(100 + len(name) + placed)
    low, high = m.shape.bounds
    points = rng.uniform(1.2 * low - 0.2 * high, 1.2 * high - 0.2 * low, (2000, 3))
    found = insides(points, m.vertices, m.ordered, m.tree, 0)
    reference = m.shape.contains(points)
    surface = tree_distances(points, points, m.vertices, m.ordered, m.tree, 0)
    clear = surface > 1e-6
    assert clear.sum() >= 1990
    wrong = np.flatnonzero(clear & (found != reference))
    assert len(wrong) == 0, (len(wrong), points[wrong[:5]].tolist())
    assert (reference & clear).sum() >= 100 and (~reference & clear).sum() >= 1000


def test_point_in_mesh_is_right_on_the_diagonal_planes_of_a_cube():
    shape = trimesh.creation.box([0.6, 0.6, 0.6])
    m = Mesh("cube", shape)
    half = 0.5 * shape.extents
    rng = np.random.default_rng(21)
    points = rng.uniform(-1.3, 1.3, (600, 3)) * half
    points[:200, 1] = points[:200, 0]  # x = y
    points[200:400, 2] = points[200:400, 0]  # x = z
    points[400:, 2] = points[400:, 1]  # y = z
    inside = (np.abs(points) < half).all(axis=1)
    keep = (np.abs(np.abs(points) - half) > 1e-3).all(axis=1)
    assert inside[keep].sum() >= 100 and (~inside[keep]).sum() >= 100
    found = insides(np.ascontiguousarray(points[keep]), m.vertices, m.ordered, m.tree, 0)
    assert (found == inside[keep]).all(), f"{(found != inside[keep]).sum()} of {keep.sum()} points wrong"


def test_segment_solid_distance_is_negative_inside_and_the_surface_distance_everywhere():
    m = mesh("blob")
    rng = np.random.default_rng(17)
    low, high = m.shape.bounds
    p0 = rng.uniform(low, high, (1000, 3))
    p1 = p0 + rng.normal(size=(1000, 3)) * rng.choice([0.0, 0.02, 0.3], (1000, 1))
    surface = tree_distances(p0, p1, m.vertices, m.ordered, m.tree, 0)
    signed = solid_distances(p0, p1, m.vertices, m.ordered, m.tree, 0, True)
    unsigned = solid_distances(p0, p1, m.vertices, m.ordered, m.tree, 0, False)
    np.testing.assert_array_equal(unsigned, surface)
    # on the surface with its start inside: a contact, reported as -1e-12 rather than 0
    np.testing.assert_allclose(np.abs(signed), surface, rtol=0, atol=1e-12)
    inside0, inside1 = m.shape.contains(p0), m.shape.contains(p1)
    clear = surface > 1e-6
    np.testing.assert_array_equal(signed[clear] < 0, inside0[clear])
    assert (inside0 == inside1)[clear].all()  # a segment that meets no surface is all in or all out
    assert (signed < -1e-3).sum() >= 100 and (signed > 1e-3).sum() >= 300 and (surface == 0).sum() >= 100


# --- 4. several meshes in one tree ----------------------------------------------------------------------


def test_joined_trees_answer_for_each_mesh_as_it_does_alone():
    tetra = trimesh.Trimesh(
        [[0, 0, 0], [0.4, 0, 0], [0, 0.4, 0], [0, 0, 0.4]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    )
    parts = [
        mesh("icosphere").shape,
        tetra,
        mesh("box", True).shape,
        mesh("torus").shape,
        trimesh.creation.box([0.2, 0.2, 0.2]),
    ]
    parts = [p.copy().apply_translation(offset) for p, offset in zip(parts, np.eye(5, 3) * 0.3, strict=True)]
    arrays = [(np.asarray(p.vertices, dtype=float), np.asarray(p.faces, dtype=np.int64)) for p in parts]
    roots, vertices, triangles, tree = join_trees(arrays)
    assert len(roots) == len(parts) and roots[0] == 0 and (np.diff(roots) > 0).all()
    assert len(vertices) == sum(len(v) for v, _ in arrays) and len(triangles) == sum(
        len(f) for _, f in arrays
    )
    rng = np.random.default_rng(23)
    for k, (v, f) in enumerate(arrays):
        low, high = v.min(axis=0), v.max(axis=0)
        p0 = rng.uniform(1.3 * low - 0.3 * high, 1.3 * high - 0.3 * low, (300, 3))
        p1 = np.where(rng.random((300, 1)) < 0.2, p0, p0 + rng.normal(size=(300, 3)) * 0.1)
        alone, ordered = build_tree(v, f)
        joined = tree_distances(p0, p1, vertices, triangles, tree, roots[k])
        np.testing.assert_array_equal(joined, tree_distances(p0, p1, v, ordered, alone, 0))
        np.testing.assert_array_equal(joined[:50], brute_distances(p0[:50], p1[:50], v, f))
        np.testing.assert_array_equal(
            insides(p0, vertices, triangles, tree, roots[k]), insides(p0, v, ordered, alone, 0)
        )
        np.testing.assert_array_equal(insides(p0, vertices, triangles, tree, roots[k]), parts[k].contains(p0))
        assert (joined < 0.05).sum() >= 10 and (joined == 0).sum() >= 2
    # the tetrahedron, with no more triangles than a leaf holds, is a tree of one leaf
    assert tree[4][roots[1]] == 4 and roots[2] == roots[1] + 1


# --- 5. end to end --------------------------------------------------------------------------------------

PAPER = load_robot("paper-arm")
MOVE = Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0)
GRID = np.array([(x, y, 0.0) for x in np.linspace(-0.8, 0.8, 9) for y in np.linspace(-0.8, 0.8, 9)])
EXTENTS, CENTRE = np.array([0.6, 0.5, 0.7]), np.array([0.9, 0.2, 0.7])
TURN = np.array(trimesh.transformations.euler_matrix(0.3, -0.2, 0.5)[:3, :3])


def the_box_twice(name: str = "block") -> tuple[Solid, Solid]:
    """The same box as a primitive and as a 12-triangle mesh whose frame's origin is off its centre
    (so that Solid.mesh must find where the centre goes)."""
    offset = np.array([0.1, -0.2, 0.05])
    shape = trimesh.creation.box(EXTENTS)
    assert len(shape.faces) == 12
    mesh_box = Solid.mesh(name, shape.vertices + offset, shape.faces, CENTRE - TURN @ offset, TURN)
    return Solid.box(name, EXTENTS, CENTRE, TURN), mesh_box


@pytest.mark.parametrize("clearance", [0.0, 0.03])
def test_a_mesh_box_and_the_primitive_box_give_the_same_verdicts_on_a_grid(clearance):
    results = [
        evaluate(
            PAPER,
            Task((MOVE,), cell=Cell(obstacles=(solid,), clearance_m=clearance, self_collision=False)),
            GRID,
        )
        for solid in the_box_twice()
    ]
    primitive, meshed = results
    for field in ("feasible", "reason", "configuration", "cost"):
        np.testing.assert_array_equal(getattr(meshed, field), getattr(primitive, field), err_msg=field)
    counts = np.bincount(primitive.reason, minlength=9)
    assert counts[Reason.FEASIBLE] >= 5 and counts[Reason.COLLISION] >= 20, counts
    # where feasible and exact for both, the clearance is a distance outside the box, and names the
    # same link at the same moment; where either is only a lower bound (further than a band above
    # the margin), the mesh's is no more than the primitive's and no nearer than that band
    feasible = primitive.feasible
    exact = feasible & ~primitive.clearance_at_least & ~meshed.clearance_at_least
    assert exact.sum() >= 3
    np.testing.assert_allclose(
        meshed.clearance_m[exact], primitive.clearance_m[exact], rtol=0, atol=SAME_M, err_msg="clearance"
    )
    for field in ("contact_link", "contact_with", "contact_move", "contact_time_s"):
        found, expected = getattr(meshed, field), getattr(primitive, field)
        np.testing.assert_array_equal(found[exact], expected[exact], err_msg=field)
    # a collision is found at the same sample; which link is named there follows each shape's
    # measure of depth (several may be inside at once)
    for field in ("contact_with", "contact_move", "contact_time_s"):
        found, expected = getattr(meshed, field), getattr(primitive, field)
        np.testing.assert_array_equal(found[~feasible], expected[~feasible], err_msg=field)
    bound = feasible & ~exact
    assert (meshed.clearance_m[bound] <= primitive.clearance_m[bound] + 1e-9).all()
    assert (meshed.clearance_m[bound] >= clearance + 0.05 - 1e-9).all()
    # in collision the clearance is no longer a distance: the primitive's is minus the deepest point,
    # the mesh's minus the distance to its surface (0 for a capsule across it, less its radius)
    hit = primitive.reason == Reason.COLLISION
    assert (meshed.clearance_m[hit] >= primitive.clearance_m[hit] - 1e-9).all()
    same = np.abs(meshed.clearance_m - primitive.clearance_m) <= SAME_M
    assert (hit & same).sum() >= 3 and (hit & ~same).sum() >= 3


@pytest.mark.parametrize(
    "radius",
    [
        0.02,
        0.0,  # nothing nearer than a limit of 0 is looked for: the inside test must still run
    ],
)
def test_the_pedestal_in_a_mesh_box_is_caught_as_in_the_primitive(radius):
    rng = np.random.default_rng(29)
    local = rng.uniform(-1.4, 1.4, (60, 3)) * 0.5 * EXTENTS
    inside = (np.abs(local) < 0.5 * EXTENTS).all(axis=1)
    points = CENTRE + local @ TURN.T  # bases in and around the box; with no floor, the pedestal is the point
    above = np.column_stack([rng.uniform(0.3, 1.5, 30), rng.uniform(-0.4, 0.8, 30), np.full(30, 1.6)])
    for bases, floor, keep_out in ((points, None, False), (points, None, True), (above, 0.0, True)):
        results = []
        for solid in the_box_twice():
            cell = Cell(
                obstacles=() if keep_out else (solid,),
                keep_out=(solid,) if keep_out else (),
                floor_z=floor,
                footprint_radius_m=radius,
                self_collision=False,
            )
            results.append(evaluate(PAPER, Task((MOVE,), cell=cell), bases))
        primitive, meshed = results
        for field in ("feasible", "reason", "contact_with"):
            np.testing.assert_array_equal(getattr(meshed, field), getattr(primitive, field), err_msg=field)
        footprint = primitive.reason == Reason.FOOTPRINT
        assert footprint.sum() >= 8 and (~footprint).sum() >= 8
        if floor is None:
            assert footprint[inside].all()
