"""Distances between robot link capsules and primitive obstacles, for collision checking.

A link is a capsule: a segment ``a``-``b`` swept by a sphere of radius ``r``. Its distance to a
solid is the segment's least signed distance to that solid minus ``r``, and two capsules are
apart by their segments' distance minus both radii; callers do the subtraction (or use
:func:`capsule_shape_distance`).

Shapes are described in their own frame, centred at the origin: a box axis-aligned, a cylinder
with its axis along z. ``size`` holds a box's half extents ``(hx, hy, hz)``, a sphere's
``(radius, 0, 0)`` and a cylinder's ``(radius, half_length, 0)``.

Distances are signed: the exact Euclidean distance outside a shape, minus the depth to the
nearest surface inside it. Inside, this is not the penetration depth (the least translation
that separates), only a verdict with a measure of how deep a point is; outside it is exact.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .chain import FloatArray
from .shapes import BOX, CYLINDER, SPHERE

_GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)  # interior points sit at this fraction of the bracket
_TOLERANCE = 1e-8  # m: the search stops once the bracket is this short along the segment
_MAX_ITERATIONS = 80  # 0.618^80 ~ 2e-17: reached only by segments longer than ~5e6 m
_POINT = 1e-24  # m^2: a segment shorter than 1e-12 m is a point; its direction is noise
#: A point or a size as three floats. The loops that run at every sample take these, not arrays:
#: each slice of an array costs two atomic reference counts, which made a capsule's distance to
#: ten primitives 2.7x slower than the arithmetic.
Vec = tuple[float, float, float]


@numba.njit(cache=True, nogil=True)
def _box(hx: float, hy: float, hz: float, x: float, y: float, z: float) -> float:
    qx, qy, qz = abs(x) - hx, abs(y) - hy, abs(z) - hz
    outside = math.sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
    return outside + min(max(qx, qy, qz), 0.0)


@numba.njit(cache=True, nogil=True)
def _cylinder(radius: float, half_length: float, x: float, y: float, z: float) -> float:
    # the box formula in the (radial, axial) half-plane
    qr, qz = math.sqrt(x * x + y * y) - radius, abs(z) - half_length
    return math.sqrt(max(qr, 0.0) ** 2 + max(qz, 0.0) ** 2) + min(max(qr, qz), 0.0)


@numba.njit(cache=True, nogil=True)
def _check_kind(kind: int) -> None:
    # once per call, not per evaluation: a raise inside the searched function halves its speed
    if kind != BOX and kind != SPHERE and kind != CYLINDER:
        raise ValueError("unknown shape kind")


@numba.njit(cache=True, nogil=True)
def vec(p: FloatArray | Vec) -> Vec:
    """An array's first three entries as a :data:`Vec`."""
    return (p[0], p[1], p[2])


@numba.njit(cache=True, nogil=True)
def point_shape_distance_v(kind: int, size: Vec, p: Vec) -> float:
    """:func:`point_shape_distance` on :data:`Vec` tuples, for a valid ``kind`` (not checked)."""
    if kind == BOX:
        return _box(size[0], size[1], size[2], p[0], p[1], p[2])
    if kind == SPHERE:
        return math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - size[0]
    return _cylinder(size[0], size[1], p[0], p[1], p[2])


@numba.njit(cache=True, nogil=True)
def point_shape_distance(kind: int, size: FloatArray, p: FloatArray) -> float:
    """Signed distance from a point to a solid shape.

    Parameters
    ----------
    kind : int
        :data:`BOX`, :data:`SPHERE` or :data:`CYLINDER`.
    size : ndarray, shape (3,)
        The shape's dimensions (see the module docstring).
    p : ndarray, shape (3,)
        The point, in the shape's frame.

    Returns
    -------
    float
        The Euclidean distance to the shape if ``p`` is outside, minus the distance to the nearest
        surface if inside. Convex and 1-Lipschitz in ``p``.
    """
    _check_kind(kind)
    return point_shape_distance_v(kind, vec(size), vec(p))


@numba.njit(cache=True, nogil=True)
def circumradius(kind: int, size: Vec) -> float:
    """The radius of the least sphere about a shape's centre that holds it [m]."""
    if kind == SPHERE:
        return size[0]
    if kind == CYLINDER:
        return math.sqrt(size[0] * size[0] + size[1] * size[1])
    return math.sqrt(size[0] * size[0] + size[1] * size[1] + size[2] * size[2])


@numba.njit(cache=True, nogil=True)
def point_segment_distance_v(p: Vec, a: Vec, b: Vec) -> float:
    """Distance from ``p`` to the segment ``a``-``b`` (which may be a point)."""
    dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    rx, ry, rz = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    length2 = dx * dx + dy * dy + dz * dz
    u = 0.0 if length2 <= 0.0 else min(max((rx * dx + ry * dy + rz * dz) / length2, 0.0), 1.0)
    x, y, z = rx - u * dx, ry - u * dy, rz - u * dz
    return math.sqrt(x * x + y * y + z * z)


@numba.njit(cache=True, nogil=True)
def _along(kind: int, size: Vec, a: Vec, d: Vec, u: float) -> float:
    return point_shape_distance_v(kind, size, (a[0] + u * d[0], a[1] + u * d[1], a[2] + u * d[2]))


@numba.njit(cache=True, nogil=True)
def segment_shape_distance(kind: int, size: FloatArray, a: FloatArray, b: FloatArray) -> tuple[float, float]:
    """Least signed distance from a segment to a solid shape, and where along the segment it is.

    Parameters
    ----------
    kind : int
        :data:`BOX`, :data:`SPHERE` or :data:`CYLINDER`.
    size : ndarray, shape (3,)
        The shape's dimensions (see the module docstring).
    a, b : ndarray, shape (3,)
        The segment's ends, in the shape's frame; they may coincide.

    Returns
    -------
    distance : float
        ``min`` over ``u`` in [0, 1] of :func:`point_shape_distance` at ``a + u (b - a)``.
    u : float
        A ``u`` attaining it: the closest point for a sphere; for a box or cylinder, ``distance`` is
        within 1e-10 m of the minimum, but where the function is flat to rounding (a smooth minimum
        or a plateau) ``u`` is only one of many points that attain it.
    """
    _check_kind(kind)
    return segment_shape_distance_v(kind, vec(size), vec(a), vec(b))


@numba.njit(cache=True, nogil=True)
def segment_shape_distance_v(kind: int, size: Vec, a: Vec, b: Vec) -> tuple[float, float]:
    """:func:`segment_shape_distance` on :data:`Vec` tuples, for a valid ``kind`` (not checked)."""
    # the search evaluates ~50 points and allocates nothing
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    p0 = a
    length2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    if length2 <= _POINT:
        return _along(kind, size, p0, d, 0.0), 0.0
    if kind == SPHERE:
        # the sphere's distance is the distance to its centre less the radius: project the centre
        u = -(p0[0] * d[0] + p0[1] * d[1] + p0[2] * d[2]) / length2
        u = min(max(u, 0.0), 1.0)
        return _along(kind, size, p0, d, u), u
    # a convex function of u: golden-section search keeps a minimiser inside [lo, hi]
    length = math.sqrt(length2)
    lo, hi = 0.0, 1.0
    c, e = hi - _GOLDEN, _GOLDEN
    fc, fe = _along(kind, size, p0, d, c), _along(kind, size, p0, d, e)
    for _ in range(_MAX_ITERATIONS):
        if (hi - lo) * length < _TOLERANCE:
            break
        if fc <= fe:
            hi, e, fe = e, c, fc
            c = hi - _GOLDEN * (hi - lo)
            fc = _along(kind, size, p0, d, c)
        else:
            lo, c, fc = c, e, fe
            e = lo + _GOLDEN * (hi - lo)
            fe = _along(kind, size, p0, d, e)
    best, u = (fc, c) if fc <= fe else (fe, e)
    # the search never evaluates the ends: a minimum there would be off by up to the tolerance
    f0, f1 = _along(kind, size, p0, d, 0.0), _along(kind, size, p0, d, 1.0)
    if f0 <= best:
        best, u = f0, 0.0
    if f1 < best:
        best, u = f1, 1.0
    return best, u


@numba.njit(cache=True, nogil=True)
def segment_segment_distance(
    a0: FloatArray, a1: FloatArray, b0: FloatArray, b1: FloatArray
) -> tuple[float, float, float]:
    """Euclidean distance between segments ``a0``-``a1`` and ``b0``-``b1``, all (3,): see
    :func:`segment_segment_distance_v`."""
    return segment_segment_distance_v(vec(a0), vec(a1), vec(b0), vec(b1))


@numba.njit(cache=True, nogil=True)
def segment_segment_distance_v(a0: Vec, a1: Vec, b0: Vec, b1: Vec) -> tuple[float, float, float]:
    """Euclidean distance between segments ``a0``-``a1`` and ``b0``-``b1``.

    Ericson, *Real-Time Collision Detection* (2005), section 5.1.9: parallel and zero-length
    segments included.

    Returns
    -------
    distance : float
    u, v : float
        Parameters in [0, 1] of the closest points ``a0 + u (a1 - a0)`` and ``b0 + v (b1 - b0)``.
    """
    d1x, d1y, d1z = a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]
    d2x, d2y, d2z = b1[0] - b0[0], b1[1] - b0[1], b1[2] - b0[2]
    rx, ry, rz = a0[0] - b0[0], a0[1] - b0[1], a0[2] - b0[2]
    aa = d1x * d1x + d1y * d1y + d1z * d1z
    ee = d2x * d2x + d2y * d2y + d2z * d2z
    ff = d2x * rx + d2y * ry + d2z * rz
    u = v = 0.0
    if aa <= _POINT and ee <= _POINT:
        pass
    elif aa <= _POINT:
        v = min(max(ff / ee, 0.0), 1.0)
    else:
        cc = d1x * rx + d1y * ry + d1z * rz
        if ee <= _POINT:
            u = min(max(-cc / aa, 0.0), 1.0)
        else:
            bb = d1x * d2x + d1y * d2y + d1z * d2z
            # Ericson's aa ee - bb^2 and bb ff - cc ee, by Lagrange's identity as |n|^2 and -n.(r x d2)
            # with n = d1 x d2: the differences cancel to noise for nearly parallel segments, the
            # cross products keep full relative precision
            nx, ny, nz = d1y * d2z - d1z * d2y, d1z * d2x - d1x * d2z, d1x * d2y - d1y * d2x
            mx, my, mz = ry * d2z - rz * d2y, rz * d2x - rx * d2z, rx * d2y - ry * d2x
            denom = nx * nx + ny * ny + nz * nz
            if denom > 0.0:  # parallel: every u has a nearest v, so start from u = 0
                u = min(max(-(nx * mx + ny * my + nz * mz) / denom, 0.0), 1.0)
            v = (bb * u + ff) / ee
            # v off the segment: clamp it and find the point on segment a nearest its end
            if v < 0.0:
                v = 0.0
                u = min(max(-cc / aa, 0.0), 1.0)
            elif v > 1.0:
                v = 1.0
                u = min(max((bb - cc) / aa, 0.0), 1.0)
    x = rx + u * d1x - v * d2x
    y = ry + u * d1y - v * d2y
    z = rz + u * d1z - v * d2z
    return math.sqrt(x * x + y * y + z * z), u, v


@numba.njit(cache=True, nogil=True)
def to_frame(rotation: FloatArray, translation: FloatArray, p: FloatArray) -> FloatArray:
    """The world point ``p`` in a frame whose world pose is ``(rotation, translation)``:
    ``rotation.T @ (p - translation)``."""
    x, y, z = p[0] - translation[0], p[1] - translation[1], p[2] - translation[2]
    out = np.empty(3)
    for i in range(3):
        out[i] = rotation[0, i] * x + rotation[1, i] * y + rotation[2, i] * z
    return out


@numba.njit(cache=True, nogil=True)
def capsule_shape_distance(
    kind: int,
    size: FloatArray,
    rotation: FloatArray,
    translation: FloatArray,
    a: FloatArray,
    b: FloatArray,
    radius: float,
) -> tuple[float, float]:
    """Signed distance from the capsule ``a``-``b`` (world frame, radius ``radius``) to a shape whose
    world pose is ``(rotation, translation)``, and the segment parameter ``u`` attaining it."""
    distance, u = segment_shape_distance(
        kind, size, to_frame(rotation, translation, a), to_frame(rotation, translation, b)
    )
    return distance - radius, u
