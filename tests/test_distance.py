"""Capsule distances (baseplace.kernels.distance) against coal, Pinocchio's collision library, and
against dense sampling where coal's answer means something else (depth inside a shape)."""

from __future__ import annotations

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baseplace.kernels.distance import (
    BOX,
    CYLINDER,
    SPHERE,
    capsule_shape_distance,
    point_shape_distance,
    segment_segment_distance,
    segment_shape_distance,
    to_frame,
)

CASES = 1000  # per shape: ~0.1 s each once compiled
AGREE = 1e-6  # m


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    w, x, y, z = (q := rng.normal(size=4)) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_capsule(
    rng: np.random.Generator, spread: float
) -> tuple[np.ndarray, np.ndarray, float, float, np.ndarray, np.ndarray]:
    """Rotation, centre, radius, length, and the segment's world ends of a coal-style capsule."""
    rotation, centre = random_rotation(rng), rng.uniform(-spread, spread, 3)
    radius, length = rng.uniform(0.01, 0.2), rng.uniform(0.0, 1.0)
    half = rotation[:, 2] * length / 2
    return rotation, centre, radius, length, centre - half, centre + half


def coal_distance(
    shape1: object, pose1: tuple[np.ndarray, ...], shape2: object, pose2: tuple[np.ndarray, ...]
) -> float:
    request = coal.DistanceRequest()
    # GJK's default tolerance (1e-6) leaves cylinder distances off by up to ~2e-6 m
    request.gjk_tolerance = 1e-10
    return float(
        coal.distance(
            shape1, coal.Transform3s(*pose1), shape2, coal.Transform3s(*pose2), request, coal.DistanceResult()
        )
    )


def check_against_coal(mine: list[float], reference: list[float]) -> None:
    mine_, ref = np.array(mine), np.array(reference)
    separated, penetrating = ref > AGREE, ref < -AGREE
    # both verdicts must be exercised, or the comparison below proves nothing
    assert separated.sum() > len(ref) // 10
    assert penetrating.sum() > len(ref) // 20
    np.testing.assert_allclose(mine_[separated], ref[separated], rtol=0, atol=AGREE)
    clear = np.abs(ref) > AGREE
    np.testing.assert_array_equal((mine_ < 0)[clear], (ref < 0)[clear])


@pytest.mark.parametrize("kind", [BOX, SPHERE, CYLINDER], ids=["box", "sphere", "cylinder"])
def test_capsule_against_a_shape_matches_coal(kind: int) -> None:
    rng = np.random.default_rng(20240 + kind)
    mine, reference = [], []
    for _ in range(CASES):
        rotation, centre, radius, length, a, b = random_capsule(rng, 1.0)
        pose, size = (random_rotation(rng), rng.uniform(-0.3, 0.3, 3)), rng.uniform(0.05, 1.0, 3)
        if kind == BOX:
            shape = coal.Box(*(2 * size))
        elif kind == SPHERE:
            size[1:] = 0.0
            shape = coal.Sphere(size[0])
        else:
            size[2] = 0.0
            shape = coal.Cylinder(size[0], 2 * size[1])
        mine.append(capsule_shape_distance(kind, size, *pose, a, b, radius)[0])
        reference.append(coal_distance(coal.Capsule(radius, length), (rotation, centre), shape, pose))
    check_against_coal(mine, reference)


def test_capsule_against_a_capsule_matches_coal() -> None:
    rng = np.random.default_rng(20250)
    mine, reference = [], []
    for case in range(CASES):
        rotation1, centre1, radius1, length1, a0, a1 = random_capsule(rng, 0.6)
        rotation2, centre2, radius2, length2, b0, b1 = random_capsule(rng, 0.6)
        if case % 4 == 0:  # parallel axes, the case that defeats the general formula
            rotation2 = rotation1
            half = rotation2[:, 2] * length2 / 2
            b0, b1 = centre2 - half, centre2 + half
        mine.append(segment_segment_distance(a0, a1, b0, b1)[0] - radius1 - radius2)
        reference.append(
            coal_distance(
                coal.Capsule(radius1, length1),
                (rotation1, centre1),
                coal.Capsule(radius2, length2),
                (rotation2, centre2),
            )
        )
    check_against_coal(mine, reference)


def sampled_shape_distance(kind: int, size: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The signed distance of the brief, vectorised, written again without the kernel's helpers."""
    if kind == SPHERE:
        return np.linalg.norm(points, axis=-1) - size[0]
    if kind == BOX:
        q = np.abs(points) - size
    else:
        q = np.stack(
            [np.hypot(points[:, 0], points[:, 1]) - size[0], np.abs(points[:, 2]) - size[1]], axis=-1
        )
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)


@pytest.mark.parametrize("kind", [BOX, SPHERE, CYLINDER], ids=["box", "sphere", "cylinder"])
def test_segment_shape_distance_is_the_least_of_dense_samples(kind: int) -> None:
    # inside a shape coal reports a penetration depth, not this distance: check the search directly
    rng = np.random.default_rng(20260 + kind)
    u = np.linspace(0.0, 1.0, 2001)
    inside = 0
    for _ in range(200):
        size = rng.uniform(0.05, 1.0, 3)
        a, b = rng.uniform(-1.2, 1.2, 3), rng.uniform(-1.2, 1.2, 3)
        distance, at = segment_shape_distance(kind, size, a, b)
        sampled = sampled_shape_distance(kind, size, a + u[:, None] * (b - a)).min()
        # the samples are 1-Lipschitz along the segment: none is more than half a step above the minimum
        assert sampled - np.linalg.norm(b - a) * (u[1] - u[0]) / 2 - 1e-12 <= distance <= sampled + 1e-10
        assert 0.0 <= at <= 1.0
        assert point_shape_distance(kind, size, a + at * (b - a)) == pytest.approx(distance, abs=1e-12)
        inside += distance < 0
    assert inside > 20


@pytest.mark.parametrize("kind", [BOX, SPHERE, CYLINDER], ids=["box", "sphere", "cylinder"])
def test_a_zero_length_segment_is_a_point(kind: int) -> None:
    size, p = np.array([0.3, 0.2, 0.1]), np.array([0.4, -0.1, 0.5])
    assert segment_shape_distance(kind, size, p, p.copy()) == (point_shape_distance(kind, size, p), 0.0)


def test_an_end_minimum_is_exact() -> None:
    # the search alone would stop up to 1e-10 m short of the end
    size = np.array([1.0, 1.0, 1.0])
    distance, u = segment_shape_distance(BOX, size, np.array([2.0, 3.0, 0.0]), np.array([4.0, 3.0, 0.0]))
    assert (distance, u) == (np.hypot(1.0, 2.0), 0.0)


def test_point_shape_distance_by_hand() -> None:
    box = np.array([1.0, 2.0, 3.0])
    # inside: the nearest face is x = 1, half a metre away
    assert point_shape_distance(BOX, box, np.array([0.5, 0.5, 0.5])) == -0.5
    assert point_shape_distance(BOX, box, np.array([-0.2, 1.5, 0.0])) == pytest.approx(-0.5)
    assert point_shape_distance(BOX, box, np.zeros(3)) == -1.0
    for surface in ([1.0, 0.3, -1.0], [0.0, -2.0, 2.9], [-1.0, 2.0, 3.0]):
        assert point_shape_distance(BOX, box, np.array(surface)) == 0.0
    assert point_shape_distance(BOX, box, np.array([2.0, 3.0, 4.0])) == pytest.approx(np.sqrt(3.0))
    assert point_shape_distance(BOX, box, np.array([0.0, 0.0, -5.0])) == 2.0
    cylinder = np.array([1.0, 2.0, 0.0])
    assert point_shape_distance(CYLINDER, cylinder, np.array([0.2, 0.0, 1.5])) == pytest.approx(-0.5)
    assert point_shape_distance(CYLINDER, cylinder, np.array([0.6, 0.8, 0.0])) == 0.0
    assert point_shape_distance(CYLINDER, cylinder, np.array([0.0, 4.0, 5.0])) == pytest.approx(
        np.hypot(3, 3)
    )
    assert point_shape_distance(SPHERE, np.array([1.0, 0.0, 0.0]), np.array([0.3, 0.0, 0.0])) == -0.7
    with pytest.raises(ValueError, match="unknown shape kind"):
        point_shape_distance(7, box, np.zeros(3))
    with pytest.raises(ValueError, match="unknown shape kind"):
        segment_shape_distance(-1, box, np.zeros(3), np.ones(3))


def brute_force_segments(
    a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray
) -> tuple[float, float]:
    """Least distance over a 1001 x 1001 grid of (u, v), and how far the grid can be above the truth."""
    t = np.linspace(0.0, 1.0, 1001)
    p, q = a0 + t[:, None] * (a1 - a0), b0 + t[:, None] * (b1 - b0)
    slack = (np.linalg.norm(a1 - a0) + np.linalg.norm(b1 - b0)) * (t[1] - t[0]) / 2
    return float(np.linalg.norm(p[:, None, :] - q[None, :, :], axis=-1).min()), slack


SEGMENT_PAIRS = {
    "parallel, overlapping": ([0, 0, 0], [1, 0, 0], [0.3, 0.5, 0.2], [1.7, 0.5, 0.2]),
    "parallel, apart": ([0, 0, 0], [1, 0, 0], [1.4, 0.3, 0], [2.4, 0.3, 0]),
    "antiparallel, overlapping": ([0, 0, 0], [1, 1, 1], [1.5, 1.5, 2.0], [0.5, 0.5, 1.0]),
    "collinear, overlapping": ([0, 0, 0], [2, 0, 0], [1, 0, 0], [3, 0, 0]),
    "collinear, one inside the other": ([0, 0, 0], [0, 0, 3], [0, 0, 2], [0, 0, 1]),
    "collinear, apart": ([0, 0, 0], [1, 1, 0], [2, 2, 0], [3, 3, 0]),
    "point and segment": ([0.5, 1, 0], [0.5, 1, 0], [0, 0, 0], [1, 0, 0]),
    "segment and point": ([0, 0, 0], [1, 0, 0], [1.5, 1, 0], [1.5, 1, 0]),
    "point and point": ([0, 0, 0], [0, 0, 0], [1, 2, 2], [1, 2, 2]),
    "crossing": ([-1, 0, 0], [1, 0, 0], [0, -1, 0.5], [0, 1, 0.5]),
    "skew, ends nearest": ([0, 0, 0], [1, 0, 0], [2, 1, 1], [2, 3, -1]),
    "nearly parallel": ([0, 0, 0], [1, 0, 0], [0.2, 0.1, 0], [1.2, 0.1 + 1e-9, 0]),
}


@pytest.mark.parametrize("ends", SEGMENT_PAIRS.values(), ids=SEGMENT_PAIRS.keys())
def test_segment_segment_distance_special_cases(ends: tuple[list[float], ...]) -> None:
    a0, a1, b0, b1 = (np.array(e, dtype=float) for e in ends)
    distance, u, v = segment_segment_distance(a0, a1, b0, b1)
    sampled, slack = brute_force_segments(a0, a1, b0, b1)
    assert sampled - slack - 1e-12 <= distance <= sampled + 1e-12
    assert 0.0 <= u <= 1.0 and 0.0 <= v <= 1.0
    closest = np.linalg.norm(a0 + u * (a1 - a0) - (b0 + v * (b1 - b0)))
    assert closest == pytest.approx(distance, abs=1e-12)
    # the distance does not depend on which segment comes first or which way either runs
    assert segment_segment_distance(b1, b0, a1, a0)[0] == pytest.approx(distance, abs=1e-12)


coordinates = st.floats(-2.0, 2.0, allow_nan=False)
points = st.tuples(coordinates, coordinates, coordinates).map(np.array)


@settings(max_examples=100)
@given(points, points, points, points)
def test_segment_segment_distance_bounds_the_samples(
    a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray
) -> None:
    distance, u, v = segment_segment_distance(a0, a1, b0, b1)
    t = np.linspace(0.0, 1.0, 201)
    p, q = a0 + t[:, None] * (a1 - a0), b0 + t[:, None] * (b1 - b0)
    slack = (np.linalg.norm(a1 - a0) + np.linalg.norm(b1 - b0)) * (t[1] - t[0]) / 2
    sampled = np.linalg.norm(p[:, None, :] - q[None, :, :], axis=-1).min()
    assert sampled - slack - 1e-9 <= distance <= sampled + 1e-9
    closest = np.linalg.norm(a0 + u * (a1 - a0) - (b0 + v * (b1 - b0)))
    assert closest == pytest.approx(distance, abs=1e-9)


def test_to_frame_inverts_the_pose() -> None:
    rng = np.random.default_rng(20270)
    rotation, translation, p = random_rotation(rng), rng.normal(size=3), rng.normal(size=3)
    local = to_frame(rotation, translation, p)
    np.testing.assert_allclose(local, rotation.T @ (p - translation), rtol=0, atol=1e-15)
    np.testing.assert_allclose(rotation @ local + translation, p, rtol=0, atol=1e-14)
