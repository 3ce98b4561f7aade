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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import FloatArray
from .ik_spherical import elbow_is_up
from .spatial import homogeneous, rigid_inverse, rot_x, rot_z, wrap_angle

# Slack on the elbow's |cos q3| <= 1. Generous on purpose: near a wrist singularity joint 6 is
# ill-conditioned, so a target at full stretch can land a little outside; the solver polishes such
# candidates numerically and keeps only those that reach the target (see model/ik_closed.py).
_TOL = 1e-5
_SINGULAR = 1e-10  # |sin(q5)| below this: q6 is treated as free; above it the formula is accurate


def _dh(theta: FloatArray, d: float, a: float, alpha: float) -> FloatArray:
    """Standard DH transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, shape (..., 4, 4)."""
    rz = rot_z(theta)
    offset = np.stack([a * np.cos(theta), a * np.sin(theta), np.full_like(theta, d)], axis=-1)
    return homogeneous(rz @ rot_x(alpha), offset)


def _singular_wrist_6(
    t: FloatArray, t01: FloatArray, p5: FloatArray, x5: FloatArray, d5: float, a2: float, a3: float
) -> FloatArray:
    """Joint 6 when ``sin q5 = 0``: axes 2, 3, 4 and 6 are parallel and one angle is free.

    The free angle is ``phi = q2 + q3 + q4``; it swings the origin of DH frame 4 on a circle of
    radius ``d5`` about ``p5`` in the arm's plane. It is chosen so that frame 4 lies
    ``sqrt(a2^2 + a3^2)`` from the shoulder (the elbow square) or as near as the circle allows,
    which keeps the planar arm reachable whenever any choice does; ``q6`` then follows.
    """
    local = np.einsum("...ji,...j->...i", t01[..., :3, :3], p5 - t01[..., :3, 3])
    distance = np.hypot(local[..., 0], local[..., 1])
    bearing = np.arctan2(local[..., 1], local[..., 0])
    wanted = np.clip(np.hypot(a2, a3), np.abs(distance - d5), distance + d5)
    denominator = 2 * distance * d5
    cos_gamma = np.where(
        denominator > 0,
        (distance**2 + d5**2 - wanted**2) / np.where(denominator > 0, denominator, 1.0),
        1.0,
    )
    phi = bearing + np.arccos(np.clip(cos_gamma, -1.0, 1.0)) + np.pi / 2
    r04 = t01[..., :3, :3] @ rot_z(phi) @ rot_x(np.pi / 2)
    # R46 = Rz(q5) Rx(-pi/2) Rz(q6)
    m = rot_x(np.pi / 2) @ np.swapaxes(rot_z(x5), -1, -2) @ np.swapaxes(r04, -1, -2)
    m = m @ t[..., :3, :3]
    return np.arctan2(m[..., 1, 0], m[..., 0, 0])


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
    x6_axis, y6_axis, z6_axis = t[..., :3, 0], t[..., :3, 1], t[..., :3, 2]
    p5 = t[..., :3, 3] - d6 * z6_axis
    radius = np.hypot(p5[..., 0], p5[..., 1])
    heading = np.arctan2(p5[..., 1], p5[..., 0])
    ratio = d4 / np.where(radius > 0, radius, np.inf)
    shoulder_ok = (radius > 0) & (np.abs(ratio) <= 1 + _TOL)
    lean = np.arcsin(np.clip(ratio, -1.0, 1.0))

    x = np.full((*batch, 8, 6), np.nan)
    ok = np.zeros((*batch, 8), dtype=bool)
    for s, x1 in enumerate((heading + lean, heading + np.pi - lean)):
        n = np.stack([np.sin(x1), -np.cos(x1), np.zeros_like(x1)], axis=-1)
        c5 = np.clip(np.sum(z6_axis * n, axis=-1), -1.0, 1.0)
        nx = np.sum(x6_axis * n, axis=-1)
        ny = np.sum(y6_axis * n, axis=-1)
        t01 = _dh(x1, d1, 0.0, np.pi / 2)
        for w, sigma in enumerate((1.0, -1.0)):
            # |sin q5| from n's components across z6: no cancellation near the singularity
            s5 = sigma * np.hypot(nx, ny)
            x5 = np.arctan2(s5, c5)
            singular = np.abs(s5) < _SINGULAR
            x6 = np.where(
                singular,
                _singular_wrist_6(t, t01, p5, x5, d5, a2, a3),
                np.arctan2(-sigma * ny, sigma * nx),
            )
            t46 = _dh(x5, d5, 0.0, -np.pi / 2) @ _dh(x6, d6, 0.0, 0.0)
            planar = rigid_inverse(t01) @ t @ rigid_inverse(t46)  # Rz(q2) Tx(a2) Rz(q3) Tx(a3) Rz(q4) ...
            px, py = planar[..., 0, 3], planar[..., 1, 3]
            c3 = (px**2 + py**2 - a2**2 - a3**2) / (2 * a2 * a3)
            elbow_ok = shoulder_ok & (np.abs(c3) <= 1 + _TOL)
            x3_abs = np.arccos(np.clip(c3, -1.0, 1.0))
            # Rz(q2 + q3 + q4) = planar rotation . Rx(pi/2)^T
            turn = planar[..., :3, :3] @ rot_x(-np.pi / 2)
            total = np.arctan2(turn[..., 1, 0], turn[..., 0, 0])
            arm = []
            for x3 in (x3_abs, -x3_abs):
                x2 = np.arctan2(py, px) - np.arctan2(a3 * np.sin(x3), a2 + a3 * np.cos(x3))
                arm.append((x2, x3))
            # px is the reach along x1 and py the height above the shoulder (y1 is the base's z)
            up_first = elbow_is_up(px, py, a2 * np.cos(arm[0][0]), a2 * np.sin(arm[0][0]))
            ordered = (
                tuple(np.where(up_first, a, b) for a, b in zip(arm[0], arm[1], strict=True)),
                tuple(np.where(up_first, b, a) for a, b in zip(arm[0], arm[1], strict=True)),
            )
            for e, (x2, x3) in enumerate(ordered):
                slot = 4 * s + 2 * e + w
                x4 = total - x2 - x3
                x[..., slot, :] = np.stack([x1, x2, x3, x4, x5, x6], axis=-1)
                ok[..., slot] = elbow_ok
    x = wrap_angle(x)
    x[~ok] = np.nan
    return x, ok
