"""Numeric inverse kinematics in compiled code: Levenberg–Marquardt inside the joint limits.

Each (target, start) pair is refined on its own by damped least squares on the tool's error (the
point's offset [m] and, for a pose, the rotation vector that takes the tool onto the target
[rad]), with the damping adapted as Levenberg–Marquardt does (a step that does not lower the error
is refused and the damping raised). After every step each limited joint is put back inside its
range (a projected method): a solution is inside the limits by construction, so feasibility is
judged before anything is kept or deduplicated, and no reachable in-limit solution is lost to one
outside the range.

A target farther from the first joint's axis point than the chain's total length is out of reach
and is not iterated on: on a grid of bases most of the unreachable ones end there at once.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import PRISMATIC, Chain, FloatArray
from .compiled import serial_and_parallel, spread

#: Error norm [m and rad] under which a start has converged.
TOLERANCE = 1e-10
#: Largest change of any joint in one step [rad or m]: farther steps overshoot.
MAX_STEP = 0.5
#: Times a step is solved again with the joints it would push through a bound left out.
ACTIVE_SET_PASSES = 3
#: Every this many iterations a start must have cut its error to :data:`STALL_RATIO` of what it
#: was (or be within :data:`STALL_ERROR`), or it is given up: a start that has fallen into a local
#: minimum against the limits creeps on for its whole iteration budget otherwise (on the Panda,
#: from random starts with up to 100 iterations, halving cut the time per start threefold and
#: kept about 5 in 6 of the starts that converged: more starts for the same time).
STALL_ITERATIONS = 10
STALL_ERROR = 1e-4
#: A quarter rather than a half: on the six arms of ``benchmarks/bench_ik.py`` (1,000 poses each),
#: 12-20% fewer iterations and 1.06-1.13x faster solves, and of 22,596 configurations found 24
#: lost (17 on the xArm7, 4 on the Panda). A start that converges from the seed table gets from
#: about 0.1 to 1e-10 in 6-7 iterations; one that only halves its error every 7 would need 200.
STALL_RATIO = 0.25

#: A chain as :func:`tool_and_jacobian` takes it (:func:`chain_arrays`).
ChainArrays = tuple[FloatArray, FloatArray, FloatArray, NDArray[np.bool_], FloatArray, FloatArray]


@numba.njit(cache=True, nogil=True, fastmath={"contract"})
def tool_and_jacobian(
    q: FloatArray,
    offset: FloatArray,
    place_r: FloatArray,
    place_p: FloatArray,
    prismatic: NDArray[np.bool_],
    tool_r: FloatArray,
    tool_p: FloatArray,
    rot: FloatArray,
    pos: FloatArray,
    jac: FloatArray,
    axes: FloatArray,
) -> None:
    """Tool pose (``rot`` (3, 3), ``pos`` (3,)) and geometric Jacobian ``jac`` (6, n) at ``q``,
    all in the base frame; ``jac`` rows 0–2 linear, 3–5 angular. ``axes`` (n, 6) is workspace
    (each joint's axis and origin).

    The running body frame is nine scalars, not an array: this is the solver's inner loop, and
    scalars stay in registers (2.2x faster than a 3 x 3 array on the z1 and the Panda).
    """
    n = q.shape[0]
    r00 = r11 = r22 = 1.0
    r01 = r02 = r10 = r12 = r20 = r21 = 0.0
    px = py = pz = 0.0
    for i in range(n):
        a0, a1, a2 = place_p[i, 0], place_p[i, 1], place_p[i, 2]
        px += r00 * a0 + r01 * a1 + r02 * a2
        py += r10 * a0 + r11 * a1 + r12 * a2
        pz += r20 * a0 + r21 * a1 + r22 * a2
        x = q[i] + offset[i]
        c, s = (1.0, 0.0) if prismatic[i] else (math.cos(x), math.sin(x))
        # m = r . P (the joint's placement), then turned about the new z by x
        p = place_r[i]
        m00 = r00 * p[0, 0] + r01 * p[1, 0] + r02 * p[2, 0]
        m01 = r00 * p[0, 1] + r01 * p[1, 1] + r02 * p[2, 1]
        m10 = r10 * p[0, 0] + r11 * p[1, 0] + r12 * p[2, 0]
        m11 = r10 * p[0, 1] + r11 * p[1, 1] + r12 * p[2, 1]
        m20 = r20 * p[0, 0] + r21 * p[1, 0] + r22 * p[2, 0]
        m21 = r20 * p[0, 1] + r21 * p[1, 1] + r22 * p[2, 1]
        r02 = r00 * p[0, 2] + r01 * p[1, 2] + r02 * p[2, 2]
        r12 = r10 * p[0, 2] + r11 * p[1, 2] + r12 * p[2, 2]
        r22 = r20 * p[0, 2] + r21 * p[1, 2] + r22 * p[2, 2]
        r00, r01 = m00 * c + m01 * s, m01 * c - m00 * s
        r10, r11 = m10 * c + m11 * s, m11 * c - m10 * s
        r20, r21 = m20 * c + m21 * s, m21 * c - m20 * s
        axes[i, 0], axes[i, 1], axes[i, 2] = r02, r12, r22
        axes[i, 3], axes[i, 4], axes[i, 5] = px, py, pz
        if prismatic[i]:
            px += r02 * x
            py += r12 * x
            pz += r22 * x
    for b in range(3):
        t0, t1, t2 = tool_r[0, b], tool_r[1, b], tool_r[2, b]
        rot[0, b] = r00 * t0 + r01 * t1 + r02 * t2
        rot[1, b] = r10 * t0 + r11 * t1 + r12 * t2
        rot[2, b] = r20 * t0 + r21 * t1 + r22 * t2
    t0, t1, t2 = tool_p[0], tool_p[1], tool_p[2]
    pos[0] = px + r00 * t0 + r01 * t1 + r02 * t2
    pos[1] = py + r10 * t0 + r11 * t1 + r12 * t2
    pos[2] = pz + r20 * t0 + r21 * t1 + r22 * t2
    for i in range(n):
        zx, zy, zz = axes[i, 0], axes[i, 1], axes[i, 2]
        if prismatic[i]:
            jac[0, i], jac[1, i], jac[2, i] = zx, zy, zz
            jac[3, i] = jac[4, i] = jac[5, i] = 0.0
        else:
            lx, ly, lz = pos[0] - axes[i, 3], pos[1] - axes[i, 4], pos[2] - axes[i, 5]
            jac[0, i] = zy * lz - zz * ly
            jac[1, i] = zz * lx - zx * lz
            jac[2, i] = zx * ly - zy * lx
            jac[3, i], jac[4, i], jac[5, i] = zx, zy, zz


@numba.njit(cache=True, nogil=True)
def rotation_vector(m: FloatArray, out: FloatArray) -> None:
    """The rotation vector (axis times angle [rad]) of a rotation matrix ``m`` (3, 3)."""
    cos = min(1.0, max(-1.0, 0.5 * (m[0, 0] + m[1, 1] + m[2, 2] - 1.0)))
    angle = math.acos(cos)
    vx, vy, vz = m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]
    if angle < 1e-7:
        out[0], out[1], out[2] = 0.5 * vx, 0.5 * vy, 0.5 * vz
        return
    if angle < math.pi - 1e-6:
        k = angle / (2.0 * math.sin(angle))
        out[0], out[1], out[2] = k * vx, k * vy, k * vz
        return
    # near a half turn the antisymmetric part vanishes: the axis is in the symmetric part
    i = 0
    if m[1, 1] > m[i, i]:
        i = 1
    if m[2, 2] > m[i, i]:
        i = 2
    out[i] = math.sqrt(max(0.0, (m[i, i] - cos) / (1.0 - cos)))
    for j in range(3):
        if j != i:
            out[j] = (m[i, j] + m[j, i]) / (2.0 * (1.0 - cos) * out[i])
    sign = 1.0 if out[0] * vx + out[1] * vy + out[2] * vz >= 0.0 else -1.0
    norm = math.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2)
    for j in range(3):
        out[j] = sign * angle * out[j] / norm


@numba.njit(cache=True, nogil=True)
def tool_error(
    target_r: FloatArray,
    target_p: FloatArray,
    rows: int,
    rot: FloatArray,
    pos: FloatArray,
    err: FloatArray,
    m: FloatArray,
) -> float:
    """The error ``err`` (rows,) of a tool pose against a target and its norm: 3 rows for a point,
    6 for a pose (``m`` (3, 3) is workspace)."""
    for a in range(3):
        err[a] = target_p[a] - pos[a]
    if rows == 6:
        for a in range(3):  # m = target . tool^T
            for b in range(3):
                m[a, b] = target_r[a, 0] * rot[b, 0] + target_r[a, 1] * rot[b, 1] + target_r[a, 2] * rot[b, 2]
        rotation_vector(m, err[3:6])
    total = 0.0
    for a in range(rows):
        total += err[a] * err[a]
    return math.sqrt(total)


@numba.njit(cache=True, nogil=True)
def normal_matrix(jac: FloatArray, rows: int, damping: float, free: NDArray[np.bool_], a: FloatArray) -> None:
    """The lower triangle of ``J J^T + damping I`` into ``a[0]`` (``a`` (2, 6, 6)), with the first
    ``rows`` rows of ``jac`` and only the columns of the ``free`` joints."""
    n = jac.shape[1]
    for i in range(rows):
        for j in range(i + 1):
            s = 0.0
            for k in range(n):
                if free[k]:
                    s += jac[i, k] * jac[j, k]
            a[0, i, j] = s
        a[0, i, i] += damping


@numba.njit(cache=True, nogil=True)
def damped_step(
    jac: FloatArray,
    err: FloatArray,
    rows: int,
    step: FloatArray,
    free: NDArray[np.bool_],
    a: FloatArray,
    y: FloatArray,
) -> None:
    """``step = J^T (J J^T + damping I)^-1 err`` from the normal matrix in ``a[0]``
    (:func:`normal_matrix`), by a Cholesky factorisation into ``a[1]`` (at most 6 x 6), for any
    number of joints; the joints that are not ``free`` get no step (``y`` (6,) is workspace)."""
    n = jac.shape[1]
    # Cholesky, lower triangle, with the diagonal's reciprocals on the diagonal: the solves then
    # multiply, and one division per column is left on the critical path
    for j in range(rows):
        s = a[0, j, j]
        for k in range(j):
            s -= a[1, j, k] * a[1, j, k]
        inverse = 1.0 / math.sqrt(max(s, 1e-300))
        a[1, j, j] = inverse
        for i in range(j + 1, rows):
            s = a[0, i, j]
            for k in range(j):
                s -= a[1, i, k] * a[1, j, k]
            a[1, i, j] = s * inverse
    for i in range(rows):
        s = err[i]
        for k in range(i):
            s -= a[1, i, k] * y[k]
        y[i] = s * a[1, i, i]
    for i in range(rows - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, rows):
            s -= a[1, k, i] * y[k]
        y[i] = s * a[1, i, i]
    for k in range(n):
        s = 0.0
        if free[k]:
            for i in range(rows):
                s += jac[i, k] * y[i]
        step[k] = s


@numba.njit(cache=True, nogil=True)
def bounded_step(
    q: FloatArray,
    low: FloatArray,
    high: FloatArray,
    jac: FloatArray,
    err: FloatArray,
    rows: int,
    damping: float,
    step: FloatArray,
    free: NDArray[np.bool_],
    a: FloatArray,
    y: FloatArray,
) -> None:
    """The damped step of the joints that can move: a held joint (``low == high``) and a joint at
    a bound that the step would push beyond it are left out of the system, and the step solved
    again without them. Clipping such a joint after the step instead would throw away the part
    of the motion the solve gave it, and the rest would no longer reduce the error: on a Panda
    with joint 3 held, random starts then converged 3.5% of the time in 40 iterations, against
    27% this way. A joint left out takes its column's share out of the normal matrix, which is
    not built again."""
    n = q.shape[0]
    for k in range(n):
        free[k] = low[k] < high[k]
    normal_matrix(jac, rows, damping, free, a)
    for _ in range(ACTIVE_SET_PASSES):
        damped_step(jac, err, rows, step, free, a, y)
        blocked = False
        for k in range(n):
            if free[k] and ((q[k] <= low[k] and step[k] < 0.0) or (q[k] >= high[k] and step[k] > 0.0)):
                free[k] = False
                blocked = True
                for i in range(rows):
                    for j in range(i + 1):
                        a[0, i, j] -= jac[i, k] * jac[j, k]
        if not blocked:
            return


@numba.njit(cache=True, nogil=True)
def workspace(n: int) -> tuple[np.ndarray, ...]:
    """The scratch arrays of :func:`refine` for an n-joint chain, made once per target and reused
    by each of its starts and steps: tool rotation and position, Jacobian and error, each twice
    (current and trial), the step, the trial joints, the joint axes, and the workspaces of
    :func:`tool_error` and :func:`bounded_step` (the last one, the free joints)."""
    return (
        np.empty((3, 3)),
        np.empty(3),
        np.empty((6, n)),
        np.empty(6),
        np.empty((3, 3)),
        np.empty(3),
        np.empty((6, n)),
        np.empty(6),
        np.empty(n),
        np.empty(n),
        np.empty((n, 6)),
        np.empty((3, 3)),
        np.empty((2, 6, 6)),
        np.empty(6),
        np.empty(n, dtype=np.bool_),
    )


@numba.njit(cache=True, nogil=True)
def refine(
    q: FloatArray,
    target_r: FloatArray,
    target_p: FloatArray,
    rows: int,
    low: FloatArray,
    high: FloatArray,
    arrays: ChainArrays,
    max_iterations: int,
    stall_iterations: int,
    work: tuple[np.ndarray, ...],
) -> bool:
    """Levenberg–Marquardt from ``q`` (n,), refined in place inside ``[low, high]``; True when
    the error ends below :data:`TOLERANCE`. Given up when the error has not fallen to
    :data:`STALL_RATIO` of itself in ``stall_iterations`` (see :data:`STALL_ITERATIONS`).
    ``work`` is :func:`workspace`."""
    offset, place_r, place_p, prismatic, tool_r, tool_p = arrays
    rot, pos, jac, err, new_rot, new_pos, new_jac, new_err, step, trial, axes, m, a, y, free = work
    n = q.shape[0]
    for k in range(n):  # a start outside the limits is moved inside first
        q[k] = min(max(q[k], low[k]), high[k])
    tool_and_jacobian(q, offset, place_r, place_p, prismatic, tool_r, tool_p, rot, pos, jac, axes)
    error = tool_error(target_r, target_p, rows, rot, pos, err, m)
    damping = 1e-6
    checkpoint = error
    for iteration in range(max_iterations):
        if error < TOLERANCE:
            return True
        if iteration > 0 and iteration % stall_iterations == 0:
            if error > STALL_RATIO * checkpoint and error > STALL_ERROR:
                break
            checkpoint = error
        bounded_step(q, low, high, jac, err, rows, damping, step, free, a, y)
        largest = 0.0
        for k in range(n):
            largest = max(largest, abs(step[k]))
        scale = min(1.0, MAX_STEP / largest) if largest > 0.0 else 1.0
        for k in range(n):
            trial[k] = min(max(q[k] + scale * step[k], low[k]), high[k])
        tool_and_jacobian(
            trial, offset, place_r, place_p, prismatic, tool_r, tool_p, new_rot, new_pos, new_jac, axes
        )
        trial_error = tool_error(target_r, target_p, rows, new_rot, new_pos, new_err, m)
        if trial_error < error:
            q[:] = trial
            rot, new_rot = new_rot, rot
            pos, new_pos = new_pos, pos
            jac, new_jac = new_jac, jac
            err, new_err = new_err, err
            error = trial_error
            damping = max(damping / 4.0, 1e-12)
        else:
            damping *= 16.0
            if damping > 1e6:  # stuck against a limit or at a singularity: give up this start
                break
    return error < TOLERANCE


def _refine_all(
    targets_r: FloatArray,
    targets_p: FloatArray,
    rows: int,
    starts: FloatArray,
    low: FloatArray,
    high: FloatArray,
    reach: float,
    origin: FloatArray,
    arrays: ChainArrays,
    max_iterations: int,
    stall_iterations: NDArray[np.int64],
    q: FloatArray,
    converged: NDArray[np.bool_],
) -> None:
    """Every start (T, S, n) of every target (T) refined, start s given up when stalled for
    ``stall_iterations[s]``; a NaN start is skipped."""
    for t in numba.prange(targets_p.shape[0]):
        distance = 0.0
        for a in range(3):
            distance += (targets_p[t, a] - origin[a]) ** 2
        out_of_reach = math.sqrt(distance) > reach
        work = workspace(starts.shape[2])
        for s in range(starts.shape[1]):
            finite = True
            for k in range(starts.shape[2]):
                q[t, s, k] = starts[t, s, k]
                finite = finite and math.isfinite(starts[t, s, k])
            converged[t, s] = False
            if out_of_reach or not finite:
                continue
            converged[t, s] = refine(
                q[t, s],
                targets_r[t],
                targets_p[t],
                rows,
                low,
                high,
                arrays,
                max_iterations,
                stall_iterations[s],
                work,
            )


_refine_serial, _refine_parallel = serial_and_parallel(_refine_all, cache=True, nogil=True)
#: Targets x starts below which the solver runs on one thread.
PARALLEL_STARTS = 256


def chain_arrays(chain: Chain) -> ChainArrays:
    """The chain as :func:`tool_and_jacobian` takes it: joint offsets, placements' rotations and
    translations, which joints are prismatic, the tool's rotation and translation."""
    return (
        np.ascontiguousarray(chain.joint_offset, dtype=float),
        np.ascontiguousarray(chain.joint_rotation, dtype=float),
        np.ascontiguousarray(chain.joint_translation, dtype=float),
        np.ascontiguousarray(chain.joint_type == PRISMATIC),
        np.ascontiguousarray(chain.tool_rotation, dtype=float),
        np.ascontiguousarray(chain.tool_translation, dtype=float),
    )


def chain_reach(chain: Chain, limits: FloatArray) -> tuple[float, FloatArray]:
    """A bound on how far the tool gets from the first joint's origin [m], and that origin (3,):
    the sum of every placement's and the tool's length, plus each prismatic joint's longest
    travel."""
    lengths = np.linalg.norm(chain.joint_translation[1:], axis=-1).sum() + np.linalg.norm(
        chain.tool_translation
    )
    longest = np.abs(limits).max(axis=-1) + np.abs(chain.joint_offset)
    travel = np.where(chain.joint_type == PRISMATIC, longest, 0.0).sum()
    return float(lengths + travel) * (1.0 + 1e-9) + 1e-9, np.array(chain.joint_translation[0], dtype=float)


def solve_from_starts(
    chain: Chain,
    targets: FloatArray,
    starts: FloatArray,
    limits: FloatArray,
    max_iterations: int = 100,
    stall_iterations: int | NDArray[np.int64] = STALL_ITERATIONS,
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Refine every start of every target inside the joint limits.

    Parameters
    ----------
    chain : Chain
    targets : ndarray, shape (T, 3) or (T, 4, 4)
        Tool points [m] or poses in the base frame.
    starts : ndarray, shape (T, S, n)
        Initial joint positions [rad or m]; a start with a NaN is skipped (not converged).
    limits : ndarray, shape (n, 2)
        ``[low, high]`` per joint; infinite for an unlimited joint.
    max_iterations : int
    stall_iterations : int or ndarray of int, shape (S,)
        Per start: the iterations in which it must halve its error (see :data:`STALL_ITERATIONS`).

    Returns
    -------
    q : ndarray, shape (T, S, n)
        Refined joint positions, inside ``limits``.
    converged : ndarray of bool, shape (T, S)
        Whether the tool reaches the target to :data:`TOLERANCE`.
    """
    pose = targets.ndim == 3
    n_targets = targets.shape[0]
    targets_r = np.ascontiguousarray(
        targets[:, :3, :3] if pose else np.broadcast_to(np.eye(3), (n_targets, 3, 3))
    )
    targets_p = np.ascontiguousarray(targets[:, :3, 3] if pose else targets)
    reach, origin = chain_reach(chain, limits)
    arrays = chain_arrays(chain)
    q = np.empty(starts.shape)
    converged = np.empty(starts.shape[:2], dtype=np.bool_)
    stall = np.broadcast_to(np.asarray(stall_iterations, dtype=np.int64), starts.shape[1])
    kernel = (
        _refine_parallel if spread(starts.shape[0] * starts.shape[1], PARALLEL_STARTS) else _refine_serial
    )
    kernel(
        targets_r,
        targets_p,
        6 if pose else 3,
        np.ascontiguousarray(starts, dtype=float),
        np.ascontiguousarray(limits[:, 0], dtype=float),
        np.ascontiguousarray(limits[:, 1], dtype=float),
        reach,
        origin,
        arrays,
        max_iterations,
        np.ascontiguousarray(stall),
        q,
        converged,
    )
    return q, converged
