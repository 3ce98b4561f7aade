"""Closed-form IK of a seven-joint arm with its last joint held: a spherical shoulder, joints 5
and 6 meeting.

The geometry of the Franka Panda and the UFactory xArm7: the axes of joints 1, 2 and 3 meet in the
shoulder point ``S``, and those of joints 5 and 6 in the wrist point ``W``. With joint 7 held at an
angle, the arm is a six-joint one with a closed form, solved here by Paden–Kahan subproblems on
the product of exponentials ``F = e1 e2 ... e7 M`` (``e_i`` the turn about joint ``i``'s axis by
its kinematic angle, ``M`` the last body's pose at the kinematic zero), whatever frames the chain
is written in:

1. ``G = F M^-1 e7^-1 = e1 ... e6`` is known. Turns about axes through ``S`` keep distances to it
   and ``e5 e6`` keeps ``W``, so ``|e4 W - S| = |G W - S|``: joint 4 from subproblem 3 (two
   solutions at most, the elbow bent one way or the other).
2. ``e5 e6 (G^-1 S) = e4^-1 S``: joints 5 and 6 from subproblem 2 about ``W`` (two at most).
3. ``e1 e2 e3 = G (e4 e5 e6)^-1`` turns about ``S``; a point on axis 3 gives joints 1 and 2 by
   subproblem 2 (two at most), then a point off it gives joint 3 by subproblem 1.

So eight solutions at most for each held angle. The caller polishes them on its chain and keeps
those that reach the pose (:mod:`baseplace.model.ik_held_wrist`), which also restores the digits
that a nearly singular case, or axes that meet only to a micrometre, lose here.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import FloatArray
from .compiled import serial_and_parallel, spread
from .frames import clip_unit, product, rigid_inverse, wrap

#: The chain's geometry as the compiled functions take it: joint axes and points on them (7, 3),
#: the inverse of the last body's pose at the kinematic zero (4, 4), the shoulder and wrist points
#: and a point off axis 3 square to it through the shoulder (3,), all at the kinematic zero.
Geometry = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]
#: Closed-form solves (poses times joint-7 angles) below which a sweep runs on one thread.
PARALLEL_SOLVES = 2048
#: A square root's argument this far below 0 (relative to the squares it is made of) counts as 0:
#: a target at a boundary, or axes that meet only to a micrometre (the polish on the chain decides).
_SLACK = 1e-4


# 3-vectors are tuples inside the kernel (no heap allocations: this runs a few million times)
@numba.njit(cache=True, nogil=True, inline="always")
def _sub(a, b):  # type: ignore[no-untyped-def]
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@numba.njit(cache=True, nogil=True, inline="always")
def _dot(a, b):  # type: ignore[no-untyped-def]
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(cache=True, nogil=True, inline="always")
def _cross(a, b):  # type: ignore[no-untyped-def]
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@numba.njit(cache=True, nogil=True, inline="always")
def _square_to(axis, v):  # type: ignore[no-untyped-def]
    """The part of ``v`` square to unit ``axis``."""
    along = _dot(axis, v)
    return (v[0] - along * axis[0], v[1] - along * axis[1], v[2] - along * axis[2])


@numba.njit(cache=True, nogil=True)
def _turn(axis: FloatArray, point: FloatArray, angle: float, out: FloatArray) -> None:
    """The rigid turn (4, 4) by ``angle`` about the line through ``point`` along unit ``axis``."""
    c, s = math.cos(angle), math.sin(angle)
    v = 1.0 - c
    x, y, z = axis[0], axis[1], axis[2]
    out[0, 0], out[0, 1], out[0, 2] = c + x * x * v, x * y * v - z * s, x * z * v + y * s
    out[1, 0], out[1, 1], out[1, 2] = y * x * v + z * s, c + y * y * v, y * z * v - x * s
    out[2, 0], out[2, 1], out[2, 2] = z * x * v - y * s, z * y * v + x * s, c + z * z * v
    for i in range(3):
        out[i, 3] = point[i] - (out[i, 0] * point[0] + out[i, 1] * point[1] + out[i, 2] * point[2])
        out[3, i] = 0.0
    out[3, 3] = 1.0


@numba.njit(cache=True, nogil=True, inline="always")
def _apply(t, p):  # type: ignore[no-untyped-def]
    return (
        t[0, 0] * p[0] + t[0, 1] * p[1] + t[0, 2] * p[2] + t[0, 3],
        t[1, 0] * p[0] + t[1, 1] * p[1] + t[1, 2] * p[2] + t[1, 3],
        t[2, 0] * p[0] + t[2, 1] * p[1] + t[2, 2] * p[2] + t[2, 3],
    )


@numba.njit(cache=True, nogil=True)
def subproblem_1(axis, point, p, q) -> float:  # type: ignore[no-untyped-def]
    """Paden–Kahan subproblem 1: the angle that turns ``p`` onto ``q`` about a line.

    Parameters
    ----------
    axis : ndarray or tuple, shape (3,)
        The line's unit direction.
    point, p, q : ndarray or tuple, shape (3,)
        A point on the line, and the two points [m] (at the same distance from the line and the
        same height along it, or the angle is the one that best aligns their projections).

    Returns
    -------
    float
        The angle [rad], in [-pi, pi].
    """
    u = _square_to(axis, _sub(p, point))
    v = _square_to(axis, _sub(q, point))
    return math.atan2(_dot(axis, _cross(u, v)), _dot(u, v))


@numba.njit(cache=True, nogil=True, inline="always")
def _through(axis_1, axis_2, point, p, q, alpha, beta, gamma, n):  # type: ignore[no-untyped-def]
    """Subproblem 2's angles through the point between the two turns
    ``point + alpha axis_1 + beta axis_2 + gamma n``."""
    c = (
        point[0] + alpha * axis_1[0] + beta * axis_2[0] + gamma * n[0],
        point[1] + alpha * axis_1[1] + beta * axis_2[1] + gamma * n[1],
        point[2] + alpha * axis_1[2] + beta * axis_2[2] + gamma * n[2],
    )
    return subproblem_1(axis_1, point, c, q), subproblem_1(axis_2, point, p, c)


@numba.njit(cache=True, nogil=True)
def subproblem_2(axis_1, axis_2, point, p, q):  # type: ignore[no-untyped-def]
    """Paden–Kahan subproblem 2: turns ``a1``, ``a2`` about two lines meeting at ``point`` with
    ``e1(a1) e2(a2) p = q``.

    Parameters
    ----------
    axis_1, axis_2 : ndarray or tuple, shape (3,)
        The unit directions, not parallel (turned about ``axis_2`` first).
    point, p, q : ndarray or tuple, shape (3,)
        Where the lines meet, and the two points [m] (equally far from ``point``).

    Returns
    -------
    tuple
        ``(count, a1, a2, b1, b2)``: how many solutions (0, 1 or 2), then the two pairs [rad]
        (equal when there is one).
    """
    u, v, n = _sub(p, point), _sub(q, point), _cross(axis_1, axis_2)
    cosine = _dot(axis_1, axis_2)
    alpha = (cosine * _dot(axis_2, u) - _dot(axis_1, v)) / (cosine * cosine - 1.0)
    beta = (cosine * _dot(axis_1, v) - _dot(axis_2, u)) / (cosine * cosine - 1.0)
    square = (_dot(u, u) - alpha * alpha - beta * beta - 2.0 * alpha * beta * cosine) / _dot(n, n)
    if square < -_SLACK * _dot(u, u) / _dot(n, n):
        return 0, 0.0, 0.0, 0.0, 0.0
    gamma = math.sqrt(max(square, 0.0))
    first_1, first_2 = _through(axis_1, axis_2, point, p, q, alpha, beta, gamma, n)
    second_1, second_2 = _through(axis_1, axis_2, point, p, q, alpha, beta, -gamma, n)
    return (1 if gamma == 0.0 else 2), first_1, first_2, second_1, second_2


@numba.njit(cache=True, nogil=True)
def subproblem_3(axis, point, p, q, distance):  # type: ignore[no-untyped-def]
    """Paden–Kahan subproblem 3: the angles that turn ``p`` about a line to ``distance`` from
    ``q``.

    Parameters
    ----------
    axis : ndarray or tuple, shape (3,)
        The line's unit direction.
    point, p, q : ndarray or tuple, shape (3,)
        A point on the line, and the two points [m].
    distance : float
        [m]

    Returns
    -------
    tuple
        ``(count, a, b)``: how many solutions (0, 1 or 2), then the two angles [rad].
    """
    u = _square_to(axis, _sub(p, point))
    v = _square_to(axis, _sub(q, point))
    along = _dot(axis, _sub(p, q))
    flat_square = distance * distance - along * along  # the distance square to the axis
    nu, nv = math.sqrt(_dot(u, u)), math.sqrt(_dot(v, v))
    if nu * nv == 0.0:
        return 0, 0.0, 0.0  # p or q on the axis: no angle changes the distance
    cosine = (nu * nu + nv * nv - flat_square) / (2.0 * nu * nv)
    if abs(cosine) > 1.0 + _SLACK:
        return 0, 0.0, 0.0
    half = math.acos(clip_unit(cosine))
    middle = math.atan2(_dot(axis, _cross(u, v)), _dot(u, v))
    return (1 if half == 0.0 else 2), middle + half, middle - half


@numba.njit(cache=True, nogil=True)
def _held_wrist_one(
    flange: FloatArray,
    held: float,
    geometry: Geometry,
    work: FloatArray,
    theta: FloatArray,
    ok: NDArray[np.bool_],
) -> None:
    """The (up to) eight solutions of one flange pose (4, 4) with joint 7 at kinematic angle
    ``held``: kinematic angles into ``theta`` (8, 7), whether the subproblems gave each slot one
    into ``ok`` (8,); ``work`` is (6, 4, 4) scratch."""
    axes, points, inverse_home, shoulder, wrist, off_axis_3 = geometry
    theta[:] = np.nan
    ok[:] = False
    g, step, e4, e5, e6, rest = work[0], work[1], work[2], work[3], work[4], work[5]
    product(flange, inverse_home, step)
    _turn(axes[6], points[6], -held, e5)
    product(step, e5, g)  # e1 ... e6
    rigid_inverse(g, rest)
    seen_shoulder = _apply(rest, shoulder)  # e6^-1 e5^-1 e4^-1 S
    moved_wrist = _sub(_apply(g, wrist), shoulder)
    reach = math.sqrt(_dot(moved_wrist, moved_wrist))
    on_axis_3 = (shoulder[0] + axes[2, 0], shoulder[1] + axes[2, 1], shoulder[2] + axes[2, 2])
    n_elbows, elbow_0, elbow_1 = subproblem_3(axes[3], points[3], wrist, shoulder, reach)
    for a in range(n_elbows):
        elbow = elbow_0 if a == 0 else elbow_1
        _turn(axes[3], points[3], -elbow, e4)
        undone = _apply(e4, shoulder)  # e4^-1 S
        n_wrists, w5_0, w6_0, w5_1, w6_1 = subproblem_2(axes[4], axes[5], wrist, seen_shoulder, undone)
        _turn(axes[3], points[3], elbow, e4)
        for b in range(n_wrists):
            w5, w6 = (w5_0, w6_0) if b == 0 else (w5_1, w6_1)
            _turn(axes[4], wrist, w5, e5)
            _turn(axes[5], wrist, w6, e6)
            product(e4, e5, step)
            product(step, e6, rest)  # e4 e5 e6
            rigid_inverse(rest, step)
            product(g, step, rest)  # e1 e2 e3: a turn about the shoulder point
            image = _apply(rest, on_axis_3)
            n_shoulders, s1_0, s2_0, s1_1, s2_1 = subproblem_2(axes[0], axes[1], shoulder, on_axis_3, image)
            for c in range(n_shoulders):
                s1, s2 = (s1_0, s2_0) if c == 0 else (s1_1, s2_1)
                # e3 = e2^-1 e1^-1 (e1 e2 e3), read off a point away from axis 3
                _turn(axes[1], shoulder, -s2, e5)
                _turn(axes[0], shoulder, -s1, e6)
                product(e5, e6, step)
                product(step, rest, e6)
                s3 = subproblem_1(axes[2], shoulder, off_axis_3, _apply(e6, off_axis_3))
                slot = 4 * a + 2 * b + c
                out = theta[slot]
                out[0], out[1], out[2], out[3] = s1, s2, s3, elbow
                out[4], out[5], out[6] = w5, w6, held
                ok[slot] = True


@numba.njit(cache=True, nogil=True)
def _solve_at(
    flange: FloatArray,
    angle: float,
    offset: FloatArray,
    geometry: Geometry,
    work: FloatArray,
    theta: FloatArray,
    ok: NDArray[np.bool_],
    out: FloatArray,
) -> None:
    """The solutions (8, 7) with joint 7 at ``angle`` in user coordinates (``q = theta -
    offset``, joints 1-6 wrapped into [-pi, pi), joint 7 exactly ``angle``) into ``out``."""
    _held_wrist_one(flange, angle + offset[6], geometry, work, theta, ok)
    for slot in range(8):
        valid = ok[slot] and math.isfinite(theta[slot, 0])  # (a NaN pose: nothing)
        for j in range(6):
            out[slot, j] = wrap(theta[slot, j] - offset[j]) if valid else np.nan
        out[slot, 6] = angle if valid else np.nan


def _sweep_all(
    flanges: FloatArray,
    samples: FloatArray,
    offset: FloatArray,
    geometry: Geometry,
    end_intervals: int,
    end_samples: int,
    out: FloatArray,
) -> None:
    """:func:`sweep_held_wrist` into ``out`` (P, K + E M, 8, 7)."""
    n_samples = samples.shape[1]
    for i in numba.prange(flanges.shape[0]):
        work, theta, ok = np.empty((6, 4, 4)), np.empty((8, 7)), np.empty(8, dtype=np.bool_)
        base = np.empty((n_samples, 8, 7))
        for k in range(n_samples):
            _solve_at(flanges[i], samples[i, k], offset, geometry, work, theta, ok, base[k])
        row, refined = 0, 0
        for k in range(n_samples):
            out[i, row] = base[k]
            row += 1
            if k == n_samples - 1 or refined == end_intervals:
                continue
            changes = False
            for slot in range(8):
                changes |= math.isfinite(base[k, slot, 0]) != math.isfinite(base[k + 1, slot, 0])
            if not changes:
                continue
            refined += 1  # a slot's solutions begin or end in here: solve at more angles
            for m in range(1, end_samples + 1):
                share = m / (end_samples + 1)
                angle = samples[i, k] + share * (samples[i, k + 1] - samples[i, k])
                _solve_at(flanges[i], angle, offset, geometry, work, theta, ok, out[i, row])
                row += 1
        out[i, row:] = np.nan


_sweep_serial, _sweep_parallel = serial_and_parallel(_sweep_all, cache=True, nogil=True)


def sweep_held_wrist(
    flanges: FloatArray,
    samples: FloatArray,
    offset: FloatArray,
    axes: FloatArray,
    points: FloatArray,
    home: FloatArray,
    shoulder: FloatArray,
    wrist: FloatArray,
    end_intervals: int = 0,
    end_samples: int = 0,
) -> FloatArray:
    """Every solution of each flange pose at a row of joint-7 angles, refined where the arm
    stretches.

    Parameters
    ----------
    flanges : ndarray, shape (P, 4, 4)
        Poses of the last body in the base frame.
    samples : ndarray, shape (P, K)
        Joint 7's angles for each pose [rad, user coordinates], ascending.
    offset : ndarray, shape (7,)
        The chain's joint offsets (kinematic angle = joint angle + offset).
    axes, points : ndarray, shape (7, 3)
        Unit direction of each joint axis and a point on it [m] at the kinematic zero.
    home : ndarray, shape (4, 4)
        The last body's pose at the kinematic zero.
    shoulder, wrist : ndarray, shape (3,)
        Where axes 1–3 meet and where axes 5 and 6 meet [m], at the kinematic zero.
    end_intervals, end_samples : int
        In up to ``end_intervals`` intervals between two samples (the first ones) where a slot's
        solutions begin or end, solve at ``end_samples`` more angles, evenly inside.

    Returns
    -------
    q : ndarray, shape (P, K + end_intervals * end_samples, 8, 7)
        Joint angles [rad], joint 7 ascending along axis 1, joints 1–6 in [-pi, pi); NaN where a
        slot has no solution, and in the unused rows at the end. Not checked: the caller polishes
        each on its chain and keeps those that reach the pose.
    """
    flanges = np.ascontiguousarray(flanges, dtype=float)
    samples = np.ascontiguousarray(samples, dtype=float)
    out = np.empty((len(flanges), samples.shape[1] + end_intervals * end_samples, 8, 7))
    # a point off axis 3 at a right angle to it: the joint-3 turn is read from its image
    helper = np.eye(3)[int(np.argmin(np.abs(axes[2])))]
    off_axis_3 = shoulder + np.cross(axes[2], helper) / np.linalg.norm(np.cross(axes[2], helper))
    work = len(flanges) * samples.shape[1]
    kernel = _sweep_parallel if spread(work, PARALLEL_SOLVES) else _sweep_serial
    inverse_home = np.empty((4, 4))
    rigid_inverse(np.ascontiguousarray(home, dtype=float), inverse_home)
    geometry = (axes, points, inverse_home, shoulder, wrist, off_axis_3)
    offset = np.ascontiguousarray(offset, dtype=float)
    kernel(flanges, samples, offset, geometry, end_intervals, end_samples, out)
    return out


@numba.njit(cache=True, nogil=True)
def _put_start(q: FloatArray, low: FloatArray, high: FloatArray, slack: float, out: FloatArray) -> bool:
    """``q`` (n,) moved by a turn into the limits where that fits, clipped into them from up to
    ``slack`` outside, into ``out``; False (nothing usable) when a joint stays farther out."""
    for j in range(q.shape[0]):
        v = q[j]
        if not math.isfinite(v):
            return False
        if v < low[j] - slack:
            v += 2.0 * math.pi
        elif v > high[j] + slack:
            v -= 2.0 * math.pi
        if v < low[j] - slack or v > high[j] + slack:
            return False
        out[j] = min(max(v, low[j]), high[j])
    return True


@numba.njit(cache=True, nogil=True)
def gather_starts(
    sweep: FloatArray,
    joint: int,
    held: float,
    middle: float,
    low: FloatArray,
    high: FloatArray,
    slack: float,
    edge: float,
    out: FloatArray,
) -> NDArray[np.int64]:
    """Starts for one set of a redundant arm from a sweep of its solutions along joint 7.

    Parameters
    ----------
    sweep : ndarray, shape (T, K, 8, n)
        :func:`sweep_held_wrist`'s solutions, joint 7 ascending along axis 1.
    joint : int
        The self-motion joint (zero-based).
    held : float
        Its held angle [rad]; NaN for the set where it is free.
    middle : float
        Joint 7's angle [rad] the free set's starts are taken nearest to.
    low, high : ndarray, shape (n,)
        The set's joint ranges [rad].
    slack : float
        A start up to this far outside a range [rad] is clipped into it (see :func:`_put_start`).
    edge : float
        A slot's last (or first) solution within this of ``held`` [rad] is a start too: the held
        angle is often crossed between it and where the arm stretches.
    out : ndarray, shape (T, S, n)
        Starts, each row filled from the front (at most S).

    Returns
    -------
    counts : ndarray of int, shape (T,)
        The starts each row got. With ``held`` NaN: each slot's solution nearest ``middle``
        among those that fit the limits. Else: where a slot's ``joint`` passes ``held`` between two samples
        (a sign change of the wrapped miss that is not a wrap), interpolated there with
        ``joint`` at ``held``, or a slot's end within ``edge``.
    """
    n_targets, n_samples, n_slots, n = sweep.shape
    counts = np.zeros(n_targets, dtype=np.int64)
    start = np.empty(n)
    for t in range(n_targets):
        filled = 0
        if math.isnan(held):
            for slot in range(n_slots):
                if filled == out.shape[1]:
                    break
                best = np.inf
                for k in range(n_samples):  # the solution nearest the middle that fits
                    distance = abs(sweep[t, k, slot, 6] - middle)
                    if distance < best and _put_start(sweep[t, k, slot], low, high, slack, start):
                        out[t, filled], best = start, distance
                filled += 1 if best < np.inf else 0
            counts[t] = filled
            continue
        for k in range(n_samples):
            for slot in range(n_slots):
                if filled == out.shape[1]:
                    break
                a = sweep[t, k, slot]
                before = wrap(a[joint] - held)
                if not math.isfinite(before):
                    continue
                b = sweep[t, min(k + 1, n_samples - 1), slot]
                after = wrap(b[joint] - held)
                crossing = k < n_samples - 1 and before * after <= 0.0 and abs(before - after) < math.pi
                ends = k == 0 or not math.isfinite(sweep[t, k - 1, slot, joint])
                ends |= k == n_samples - 1 or not math.isfinite(after)
                if crossing:
                    share = 0.0 if before == after else before / (before - after)
                    for j in range(n):
                        start[j] = a[j] + share * wrap(b[j] - a[j])
                elif ends and abs(before) < edge:
                    start[:] = a
                else:
                    continue
                start[joint] = held
                if _put_start(start, low, high, slack, out[t, filled]):
                    filled += 1
        counts[t] = filled
    return counts
