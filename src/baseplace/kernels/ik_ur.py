"""Closed-form inverse kinematics of the Universal Robots geometry (UR3/5/10/16, CB3 and e-Series).

Standard DH rows ``(d, theta, a, alpha)``::

    joint 1: (d1, q1, 0,  +pi/2)      joint 4: (d4, q4, 0, +pi/2)
    joint 2: (0,  q2, a2, 0)          joint 5: (d5, q5, 0, -pi/2)
    joint 3: (0,  q3, a3, 0)          joint 6: (d6, q6, 0, 0)

(``a2``, ``a3`` are negative in UR's tables). Joints 2–4 are parallel, with axis
``n = (sin q1, -cos q1, 0)``; the wrist is not spherical. The derivation (as in K. P. Hawkins,
"Analytic inverse kinematics for the Universal Robots UR-5/UR-10 arms", Georgia Tech, 2013):

* the origin of DH frame 5, ``p5 = p6 - d6 z6``, satisfies ``p5 . n = d4``, which gives ``q1``
  (two branches, the wrist ahead of or behind the joint-1 heading: ``front`` / ``back``);
* ``z6 . n = cos q5`` (``noflip``: ``sin q5 >= 0``, or ``flip``);
* ``n`` in frame 6 is ``(sin q5 cos q6, -sin q5 sin q6, cos q5)``, which gives ``q6`` (when
  ``sin q5 = 0``, ``q6`` is free and chosen to keep the arm reachable, see ``_singular_wrist_6``);
* what remains, ``Rz(q2) Tx(a2) Rz(q3) Tx(a3) Rz(q4) Tz(d4) Rx(pi/2)``, is a planar 2R arm plus the
  sum ``q2 + q3 + q4`` (elbow ``up`` / ``down``).

Angles here are kinematic (``q + joint_offset``). Labels are those of
:data:`~baseplace.kernels.ik_spherical.LABELS_8`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import FloatArray
from .compiled import serial_and_parallel, spread
from .frames import clip_unit, dh_transform, product, rigid_inverse, rz_rx
from .ik_spherical import PARALLEL_POSES, elbow_is_up
from .spatial import wrap_angle

# Slack on the elbow's |cos q3| <= 1. Generous on purpose: near a wrist singularity joint 6 is
# ill-conditioned, so a target at full stretch can land a little outside; the solver polishes such
# candidates numerically and keeps only those that reach the target (see model/ik_closed.py).
_TOL = 1e-5
_SINGULAR = 1e-10  # |sin(q5)| below this: q6 is treated as free; above it the formula is accurate


@numba.njit(cache=True, nogil=True)
def _singular_wrist_6(
    t: FloatArray, t01: FloatArray, p5: FloatArray, x5: float, d5: float, a2: float, a3: float
) -> float:
    """Joint 6 when ``sin q5 = 0``: axes 2, 3, 4 and 6 are parallel and one angle is free.

    The free angle is ``phi = q2 + q3 + q4``; it swings the origin of DH frame 4 on a circle of
    radius ``d5`` about ``p5`` in the arm's plane. It is chosen so that frame 4 lies
    ``sqrt(a2^2 + a3^2)`` from the shoulder (the elbow square) or as near as the circle allows,
    which keeps the planar arm reachable whenever any choice does; ``q6`` then follows.
    """
    # p5 in DH frame 1: the arm's plane is its x-y plane
    local_x = (
        t01[0, 0] * (p5[0] - t01[0, 3]) + t01[1, 0] * (p5[1] - t01[1, 3]) + t01[2, 0] * (p5[2] - t01[2, 3])
    )
    local_y = (
        t01[0, 1] * (p5[0] - t01[0, 3]) + t01[1, 1] * (p5[1] - t01[1, 3]) + t01[2, 1] * (p5[2] - t01[2, 3])
    )
    distance = math.hypot(local_x, local_y)
    bearing = math.atan2(local_y, local_x)
    wanted = min(max(math.hypot(a2, a3), abs(distance - d5)), distance + d5)
    denominator = 2 * distance * d5
    cos_gamma = (distance**2 + d5**2 - wanted**2) / denominator if denominator > 0 else 1.0
    phi = bearing + math.acos(clip_unit(cos_gamma)) + math.pi / 2
    turn, r04, r05 = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    rz_rx(phi, math.pi / 2, turn)
    product(t01[:3, :3], turn, r04)
    # R46 = Rz(q5) Rx(-pi/2) Rz(q6), so Rz(q6) = (R04 Rz(q5) Rx(-pi/2))^T R: q6 from its first column
    rz_rx(x5, -math.pi / 2, turn)
    product(r04, turn, r05)
    c6 = r05[0, 0] * t[0, 0] + r05[1, 0] * t[1, 0] + r05[2, 0] * t[2, 0]
    s6 = r05[0, 1] * t[0, 0] + r05[1, 1] * t[1, 0] + r05[2, 1] * t[2, 0]
    return math.atan2(s6, c6)


@numba.njit(cache=True, nogil=True)
def _ur_ik_one(
    t: FloatArray,
    d1: float,
    a2: float,
    a3: float,
    d4: float,
    d5: float,
    d6: float,
    x: FloatArray,
    ok: NDArray[np.bool_],
) -> None:
    """The eight solutions (8, 6) of one flange pose (4, 4), unwrapped, and which exist (8,)."""
    p5 = np.empty(3)
    for k in range(3):
        p5[k] = t[k, 3] - d6 * t[k, 2]
    radius = math.hypot(p5[0], p5[1])
    heading = math.atan2(p5[1], p5[0])
    ratio = d4 / radius if radius > 0 else 0.0
    shoulder_ok = radius > 0 and abs(ratio) <= 1 + _TOL
    lean = math.asin(clip_unit(ratio))
    t01, t45, t56, t46 = np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4))
    inv01, inv46, middle, planar = np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4))
    for s in range(2):
        x1 = heading + lean if s == 0 else heading + math.pi - lean
        nx_, ny_ = math.sin(x1), -math.cos(x1)  # n = (sin q1, -cos q1, 0)
        c5 = clip_unit(t[0, 2] * nx_ + t[1, 2] * ny_)
        nx = t[0, 0] * nx_ + t[1, 0] * ny_
        ny = t[0, 1] * nx_ + t[1, 1] * ny_
        dh_transform(x1, d1, 0.0, math.pi / 2, t01)
        rigid_inverse(t01, inv01)
        for w in range(2):
            sigma = 1.0 if w == 0 else -1.0
            # |sin q5| from n's components across z6: no cancellation near the singularity
            s5 = sigma * math.hypot(nx, ny)
            x5 = math.atan2(s5, c5)
            if abs(s5) < _SINGULAR:
                x6 = _singular_wrist_6(t, t01, p5, x5, d5, a2, a3)
            else:
                x6 = math.atan2(-sigma * ny, sigma * nx)
            dh_transform(x5, d5, 0.0, -math.pi / 2, t45)
            dh_transform(x6, d6, 0.0, 0.0, t56)
            product(t45, t56, t46)
            rigid_inverse(t46, inv46)
            product(inv01, t, middle)
            product(middle, inv46, planar)  # Rz(q2) Tx(a2) Rz(q3) Tx(a3) Rz(q4) Tz(d4) Rx(pi/2)
            px, py = planar[0, 3], planar[1, 3]
            c3 = (px**2 + py**2 - a2**2 - a3**2) / (2 * a2 * a3)
            elbow_ok = shoulder_ok and abs(c3) <= 1 + _TOL
            x3_abs = math.acos(clip_unit(c3))
            # Rz(q2 + q3 + q4) = planar rotation . Rx(pi/2)^T: its first column is planar's
            total = math.atan2(planar[1, 0], planar[0, 0])
            x2_a = math.atan2(py, px) - math.atan2(a3 * math.sin(x3_abs), a2 + a3 * math.cos(x3_abs))
            x2_b = math.atan2(py, px) - math.atan2(-a3 * math.sin(x3_abs), a2 + a3 * math.cos(x3_abs))
            # px is the reach along x1 and py the height above the shoulder (y1 is the base's z)
            up_first = elbow_is_up(px, py, a2 * math.cos(x2_a), a2 * math.sin(x2_a))
            for e in range(2):
                first = (e == 0) == up_first
                x2, x3 = (x2_a, x3_abs) if first else (x2_b, -x3_abs)
                slot = 4 * s + 2 * e + w
                x[slot, 0], x[slot, 1], x[slot, 2] = x1, x2, x3
                x[slot, 3], x[slot, 4], x[slot, 5] = total - x2 - x3, x5, x6
                ok[slot] = elbow_ok


def _ur_ik_all(
    flanges: FloatArray,
    d1: float,
    a2: float,
    a3: float,
    d4: float,
    d5: float,
    d6: float,
    x: FloatArray,
    ok: NDArray[np.bool_],
) -> None:
    """:func:`_ur_ik_one` of every flange pose (P, 4, 4) into ``x`` (P, 8, 6) and ``ok`` (P, 8)."""
    for i in numba.prange(flanges.shape[0]):
        _ur_ik_one(flanges[i], d1, a2, a3, d4, d5, d6, x[i], ok[i])


_ur_ik_serial, _ur_ik_parallel = serial_and_parallel(_ur_ik_all, cache=True, nogil=True)


def ur_ik(
    flange: ArrayLike, d1: float, a2: float, a3: float, d4: float, d5: float, d6: float
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """All eight joint solutions that put DH frame 6 (the flange) at ``flange``.

    Parameters
    ----------
    flange : array-like, shape (..., 4, 4)
        Flange pose in the base frame.
    d1, a2, a3, d4, d5, d6 : float
        The DH lengths [m] (see the module docstring).

    Returns
    -------
    x : ndarray, shape (..., 8, 6)
        Kinematic joint angles [rad] in [-pi, pi), ordered shoulder (front, back), elbow (up,
        down), wrist (noflip, flip); NaN where the branch has no solution.
    reachable : ndarray of bool, shape (..., 8)
    """
    t = np.asarray(flange, dtype=float)
    batch = t.shape[:-2]
    flat = np.ascontiguousarray(t.reshape(-1, 4, 4))
    x = np.empty((len(flat), 8, 6))
    ok = np.empty((len(flat), 8), dtype=np.bool_)
    kernel = _ur_ik_parallel if spread(len(flat), PARALLEL_POSES) else _ur_ik_serial
    kernel(flat, d1, a2, a3, d4, d5, d6, x, ok)
    x = wrap_angle(x)
    x[~ok] = np.nan
    return x.reshape(*batch, 8, 6), ok.reshape(*batch, 8)
