"""A segment's distance to a 10,000-triangle mesh: the cell check's compiled tree beside coal.

The same queries go to both, near the surface (up to 1 cm off it) and far from it (2 to 3 m from
the centre of a torus 1.1 m across): for the tree, exact (as :func:`.mesh.segment_mesh_distance`
gives it with ``best=inf``) and as the cell check asks (exact only below 5 cm, a lower bound
beyond); for coal 3 (Pinocchio's collision library), its distance from a capsule of radius 0 and
its collision test with a 1 cm margin, each called from Python. Prints the median µs per query of
``--repeats`` runs and the largest difference between the two distances where the segment is
clear of the surface (where it enters, the tree says 0 and coal a depth); asserts nothing. Needs
the test dependencies (``make test`` installs coal with Pinocchio).

    .venv/bin/python benchmarks/bench_mesh.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import coal
import numba
import numpy as np
import trimesh

from baseplace.kernels.mesh import build_tree, segment_mesh_distance

QUERIES = 400
CHECK_EXACT_BELOW_M = 0.05


@numba.njit
def _tree_distances(p0, p1, vertices, triangles, tree, exact_below):
    out = np.empty(p0.shape[0])
    for i in range(p0.shape[0]):
        out[i] = segment_mesh_distance(p0[i], p1[i], vertices, triangles, tree, 0, np.inf, exact_below)
    return out


def queries(shape: trimesh.Trimesh, rng: np.random.Generator) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Segments (n, 3) and (n, 3) near the surface and far from it."""
    points, face = trimesh.sample.sample_surface(shape, QUERIES, seed=int(rng.integers(2**31)))
    normal = shape.face_normals[face]
    tangent = np.cross(normal, rng.normal(size=(QUERIES, 3)))
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    near0 = points + 10 ** rng.uniform(-4, -2, (QUERIES, 1)) * normal
    near1 = near0 + rng.uniform(0.01, 0.1, (QUERIES, 1)) * tangent
    direction = rng.normal(size=(QUERIES, 3))
    far0 = direction / np.linalg.norm(direction, axis=1, keepdims=True) * rng.uniform(2.0, 3.0, (QUERIES, 1))
    far1 = far0 + rng.normal(size=(QUERIES, 3)) * 0.3
    return {"near": (near0, near1), "far": (far0, far1)}


def coal_capsules(p0: np.ndarray, p1: np.ndarray) -> list[tuple[coal.Capsule, coal.Transform3s]]:
    """Each segment as coal's capsule of radius 0 (along its local z) and its pose."""
    out = []
    for a, b in zip(p0, p1, strict=True):
        length = float(np.linalg.norm(b - a))
        z = (b - a) / length
        x = np.cross(np.eye(3)[int(np.argmin(np.abs(z)))], z)
        x /= np.linalg.norm(x)
        rotation = np.column_stack([x, np.cross(z, x), z])
        out.append((coal.Capsule(0.0, length), coal.Transform3s(rotation, 0.5 * (a + b))))
    return out


def median_us(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e6 * statistics.median(times) / QUERIES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    shape = trimesh.creation.torus(0.4, 0.15, major_sections=100, minor_sections=50)
    vertices = np.ascontiguousarray(shape.vertices, dtype=float)
    faces = np.ascontiguousarray(shape.faces, dtype=np.int64)
    tree, ordered = build_tree(vertices, faces)
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(faces), len(vertices))
    model.addVertices(vertices)
    model.addTriangles(faces)
    model.endModel()
    identity = coal.Transform3s()
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    request.gjk_tolerance = 1e-10  # as the tests' reference: the default is 0.8 mm off near the surface
    margin = coal.CollisionRequest()
    margin.security_margin = 0.01
    touching = coal.CollisionResult()

    def coal_distances(capsules: list[tuple[coal.Capsule, coal.Transform3s]]) -> np.ndarray:
        out = np.empty(len(capsules))
        for i, (capsule, pose) in enumerate(capsules):
            result.clear()
            out[i] = coal.distance(capsule, pose, model, identity, request, result)
        return out

    def coal_collisions(capsules: list[tuple[coal.Capsule, coal.Transform3s]]) -> None:
        for capsule, pose in capsules:
            touching.clear()
            coal.collide(capsule, pose, model, identity, margin, touching)

    print(f"segment to a torus of {len(faces):,} triangles, {QUERIES} queries, medians of {args.repeats}")
    head = ("queries", "tree exact", "tree check", "coal dist", "coal collide", "max |diff| m")
    print(f"{head[0]:8}" + "".join(f"{h:>14}" for h in head[1:]))
    for name, (p0, p1) in queries(shape, np.random.default_rng(5)).items():
        starts, ends = np.ascontiguousarray(p0), np.ascontiguousarray(p1)
        capsules = coal_capsules(starts, ends)

        def tree_exact(a: np.ndarray = starts, b: np.ndarray = ends) -> np.ndarray:
            return _tree_distances(a, b, vertices, ordered, tree, np.inf)

        def tree_check(a: np.ndarray = starts, b: np.ndarray = ends) -> np.ndarray:
            return _tree_distances(a, b, vertices, ordered, tree, CHECK_EXACT_BELOW_M)

        tree_exact(starts[:1], ends[:1])  # compiled
        times = [median_us(fn, args.repeats) for fn in (tree_exact, tree_check)]
        times += [
            median_us(lambda c=capsules, f=f: f(c), args.repeats) for f in (coal_distances, coal_collisions)
        ]
        ours, theirs = tree_exact(), coal_distances(capsules)
        apart = theirs > 1e-9  # coal's distance is negative (a depth) where a segment enters the torus
        diff = float(np.max(np.abs(ours - theirs)[apart]))
        print(f"{name:8}" + "".join(f"{t:11.1f} µs" for t in times) + f"{diff:14.1e}")


if __name__ == "__main__":
    main()
