"""Closed-form inverse kinematics of a Puma-type arm with a spherical wrist.

The geometry is the Puma 560's in standard DH (rows ``(d, theta, a, alpha)``)::

    joint 1: (d1, q1, 0,  +pi/2)      joint 4: (d4, q4, 0, +pi/2)
    joint 2: (0,  q2, a2, 0)          joint 5: (0,  q5, 0, -pi/2)
    joint 3: (d3, q3, a3, -pi/2)      joint 6: (0,  q6, 0, 0)

``d3`` is the shoulder offset along the (parallel) axes of joints 2 and 3, and the axes of joints
4–6 meet at the wrist centre, the origin of DH frames 4–6. The angles here are the *kinematic*
ones (``q + joint_offset`` in :class:`~baseplace.kernels.chain.Chain` terms).

In DH frame 1 the wrist centre is ``(X, Y, d3)`` with::

    X = a2 cos(q2) + a3 cos(q2 + q3) - d4 sin(q2 + q3)
    Y = a2 sin(q2) + a3 sin(q2 + q3) + d4 cos(q2 + q3)

and in the base ``(px, py) = Rz(q1) (X, -d3)``, ``pz = d1 + Y``. Eight solutions: the shoulder
``front`` (``X > 0``, the wrist ahead of the joint-1 heading) or ``back``; the elbow ``up`` or
``down`` (above or below the shoulder–wrist line); the wrist ``noflip`` (``sin(q5) >= 0``) or
``flip``.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import FloatArray
from .compiled import serial_and_parallel, spread
from .frames import clip_unit, product, rz_rx, transposed_product
from .spatial import wrap_angle

SHOULDER = ("front", "back")
ELBOW = ("up", "down")
WRIST = ("noflip", "flip")
#: The eight configuration labels, shoulder-major, in the order of the solution axis.
LABELS_8 = tuple(f"{s}-{e}-{w}" for s in SHOULDER for e in ELBOW for w in WRIST)

_TOL = 1e-9  # slack on |cos| <= 1 and similar reach tests, for targets exactly at a boundary
_SINGULAR = 1e-12  # |sin(q5)| below this: wrist singular, q4 set to zero
#: Poses below which a closed-form solver (this one and :mod:`.ik_ur`'s) runs on one thread.
PARALLEL_POSES = 4096


@numba.njit(cache=True, nogil=True)
def elbow_is_up(reach: float, height: float, elbow_x: float, elbow_y: float) -> bool:
    """Whether the elbow at ``(elbow_x, elbow_y)`` lies above the line from the shoulder (origin)
    to the wrist at ``(reach, height)``, all in the arm's vertical plane."""
    cross = reach * elbow_y - height * elbow_x
    return cross * (-1.0 if reach < 0 else 1.0) >= 0


@numba.njit(cache=True, nogil=True)
def _wrist_one(relative: FloatArray, alpha: float, beta: float, out: FloatArray) -> None:
    """:func:`spherical_wrist` of one rotation (3, 3) into ``out`` (2, 3): ``x4, x5, x6`` of the
    ``noflip`` and the ``flip`` branch."""
    sa = 1.0 if math.sin(alpha) > 0 else -1.0
    sb = 1.0 if math.sin(beta) > 0 else -1.0
    a0, a1, a2 = relative[0, 2], relative[1, 2], relative[2, 2]  # (c4 sb s5, s4 sb s5, -sa sb c5)
    c5 = clip_unit(-a2 * sa * sb)
    s5_abs = math.hypot(a0, a1)
    first, second, partial = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    rest = np.empty((3, 3))
    for w in range(2):
        sigma = 1.0 if w == 0 else -1.0
        x5 = math.atan2(s5_abs * sigma, c5)
        x4 = 0.0 if s5_abs < _SINGULAR else math.atan2(sigma * sb * a1, sigma * sb * a0)
        rz_rx(x4, alpha, first)
        rz_rx(x5, beta, second)
        product(first, second, partial)  # Rz(x4) Rx(alpha) Rz(x5) Rx(beta)
        transposed_product(partial, relative, rest)  # Rz(x6)
        out[w, 0], out[w, 1], out[w, 2] = x4, x5, math.atan2(rest[1, 0], rest[0, 0])


@numba.njit(cache=True, nogil=True)
def _wrist_all(relative: FloatArray, alpha: float, beta: float, out: FloatArray) -> None:
    for i in range(relative.shape[0]):
        _wrist_one(relative[i], alpha, beta, out[i])


def spherical_wrist(
    relative: FloatArray, alpha: float, beta: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Decompose ``relative = Rz(x4) Rx(alpha) Rz(x5) Rx(beta) Rz(x6)``, ``alpha, beta = ±pi/2``.

    Parameters
    ----------
    relative : ndarray, shape (..., 3, 3)
    alpha, beta : float
        Twists between the wrist axes [rad], each ``+pi/2`` or ``-pi/2``.

    Returns
    -------
    x4, x5, x6 : ndarray, shape (..., 2)
        Angles [rad] for ``noflip`` (``sin(x5) >= 0``) and ``flip``. At the singularity
        ``sin(x5) = 0`` both branches are equal, with ``x4 = 0``.
    """
    if not (np.isclose(abs(np.sin(alpha)), 1.0) and np.isclose(abs(np.sin(beta)), 1.0)):
        raise ValueError("spherical_wrist: the wrist twists must be +-pi/2")
    rotations = np.asarray(relative, dtype=float)
    flat = np.ascontiguousarray(rotations.reshape(-1, 3, 3))
    out = np.empty((len(flat), 2, 3))
    _wrist_all(flat, float(alpha), float(beta), out)
    out = out.reshape(*rotations.shape[:-2], 2, 3)
    return out[..., 0], out[..., 1], out[..., 2]


@numba.njit(cache=True, nogil=True)
def _puma_ik_one(
    t: FloatArray,
    d1: float,
    a2: float,
    a3: float,
    d3: float,
    d4: float,
    x: FloatArray,
    ok: NDArray[np.bool_],
) -> None:
    """The eight solutions (8, 6) of one pose of DH frame 6 (4, 4), unwrapped, and which exist (8,)."""
    px, py, pz = t[0, 3], t[1, 3], t[2, 3]
    height = pz - d1
    r2 = px**2 + py**2
    shoulder_ok = r2 >= d3**2 - _TOL
    reach_abs = math.sqrt(max(r2 - d3**2, 0.0))
    heading = math.atan2(py, px)
    link3 = math.hypot(a3, d4)
    phi = math.atan2(d4, a3)
    shoulder, r03, r3, relative = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    down, wrist = np.empty((3, 3)), np.empty((2, 3))
    rz_rx(0.0, -math.pi / 2, down)  # Rx(-pi/2)
    for s in range(2):
        reach = reach_abs if s == 0 else -reach_abs  # X
        x1 = heading - math.atan2(-d3, reach)
        # a3 cos(x3) - d4 sin(x3) = link3 cos(x3 + phi) = k
        k = (reach**2 + height**2 - a2**2 - a3**2 - d4**2) / (2 * a2)
        cos_arg = k / link3
        elbow_ok = shoulder_ok and abs(cos_arg) <= 1 + _TOL
        angle = math.acos(clip_unit(cos_arg))
        x3_a, x3_b = -phi + angle, -phi - angle
        x2_a = math.atan2(height, reach) - math.atan2(
            a3 * math.sin(x3_a) + d4 * math.cos(x3_a), a2 + a3 * math.cos(x3_a) - d4 * math.sin(x3_a)
        )
        x2_b = math.atan2(height, reach) - math.atan2(
            a3 * math.sin(x3_b) + d4 * math.cos(x3_b), a2 + a3 * math.cos(x3_b) - d4 * math.sin(x3_b)
        )
        up_first = elbow_is_up(reach, height, a2 * math.cos(x2_a), a2 * math.sin(x2_a))
        rz_rx(x1, math.pi / 2, shoulder)  # Rz(x1) Rx(pi/2)
        for e in range(2):
            first = (e == 0) == up_first
            x2, x3 = (x2_a, x3_a) if first else (x2_b, x3_b)
            rz_rx(x2 + x3, 0.0, r3)  # Rz(x2 + x3)
            product(shoulder, r3, r03)
            # body frame 4 before its motion is DH frame 3 = r03 Rx(-pi/2)
            product(r03, down, r3)
            transposed_product(r3, t[:3, :3], relative)
            _wrist_one(relative, math.pi / 2, -math.pi / 2, wrist)
            for w in range(2):
                slot = 4 * s + 2 * e + w
                x[slot, 0], x[slot, 1], x[slot, 2] = x1, x2, x3
                x[slot, 3], x[slot, 4], x[slot, 5] = wrist[w, 0], wrist[w, 1], wrist[w, 2]
                ok[slot] = elbow_ok


def _puma_ik_all(
    flanges: FloatArray,
    d1: float,
    a2: float,
    a3: float,
    d3: float,
    d4: float,
    x: FloatArray,
    ok: NDArray[np.bool_],
) -> None:
    """:func:`_puma_ik_one` of every pose (P, 4, 4) into ``x`` (P, 8, 6) and ``ok`` (P, 8)."""
    for i in numba.prange(flanges.shape[0]):
        _puma_ik_one(flanges[i], d1, a2, a3, d3, d4, x[i], ok[i])


_puma_ik_serial, _puma_ik_parallel = serial_and_parallel(_puma_ik_all, cache=True, nogil=True)


def puma_ik(
    flange: ArrayLike, d1: float, a2: float, a3: float, d3: float, d4: float
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """All eight joint solutions that put DH frame 6 at ``flange``.

    Parameters
    ----------
    flange : array-like, shape (..., 4, 4)
        Pose of DH frame 6 (the wrist centre, oriented by the last joint) in the base frame.
    d1, a2, a3, d3, d4 : float
        The arm's DH lengths [m] (see the module docstring).

    Returns
    -------
    x : ndarray, shape (..., 8, 6)
        Kinematic joint angles [rad] in [-pi, pi), in :data:`LABELS_8` order; NaN where the
        branch has no solution.
    reachable : ndarray of bool, shape (..., 8)
    """
    t = np.asarray(flange, dtype=float)
    batch = t.shape[:-2]
    flat = np.ascontiguousarray(t.reshape(-1, 4, 4))
    x = np.empty((len(flat), 8, 6))
    ok = np.empty((len(flat), 8), dtype=np.bool_)
    kernel = _puma_ik_parallel if spread(len(flat), PARALLEL_POSES) else _puma_ik_serial
    kernel(flat, d1, a2, a3, d3, d4, x, ok)
    x = wrap_angle(x)
    x[~ok] = np.nan
    return x.reshape(*batch, 8, 6), ok.reshape(*batch, 8)
