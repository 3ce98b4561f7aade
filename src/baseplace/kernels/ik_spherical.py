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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import FloatArray
from .spatial import rot_x, rot_z, wrap_angle

SHOULDER = ("front", "back")
ELBOW = ("up", "down")
WRIST = ("noflip", "flip")
#: The eight configuration labels, shoulder-major, in the order of the solution axis.
LABELS_8 = tuple(f"{s}-{e}-{w}" for s in SHOULDER for e in ELBOW for w in WRIST)

_TOL = 1e-9  # slack on |cos| <= 1 and similar reach tests, for targets exactly at a boundary
_SINGULAR = 1e-12  # |sin(q5)| below this: wrist singular, q4 set to zero


def elbow_is_up(
    reach: FloatArray, height: FloatArray, elbow_x: FloatArray, elbow_y: FloatArray
) -> NDArray[np.bool_]:
    """Whether the elbow at ``(elbow_x, elbow_y)`` lies above the line from the shoulder (origin)
    to the wrist at ``(reach, height)``, all in the arm's vertical plane, shapes (...)."""
    cross = reach * elbow_y - height * elbow_x
    return cross * np.where(reach < 0, -1.0, 1.0) >= 0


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
    sa, sb = np.sin(alpha), np.sin(beta)
    if not (np.isclose(abs(sa), 1.0) and np.isclose(abs(sb), 1.0)):
        raise ValueError("spherical_wrist: the wrist twists must be +-pi/2")
    sa, sb = float(np.sign(sa)), float(np.sign(sb))
    a = relative[..., :, 2]  # third column: (c4 sb s5, s4 sb s5, -sa sb c5)
    c5 = np.clip(-a[..., 2] * sa * sb, -1.0, 1.0)
    s5_abs = np.hypot(a[..., 0], a[..., 1])
    singular = s5_abs < _SINGULAR
    sigma = np.array([1.0, -1.0])
    s5 = s5_abs[..., None] * sigma
    x5 = np.arctan2(s5, c5[..., None])
    x4 = np.where(
        singular[..., None],
        0.0,
        np.arctan2(sigma * sb * a[..., 1, None], sigma * sb * a[..., 0, None]),
    )
    partial = rot_z(x4) @ rot_x(alpha) @ rot_z(x5) @ rot_x(beta)
    rest = np.swapaxes(partial, -1, -2) @ relative[..., None, :, :]
    x6 = np.arctan2(rest[..., 1, 0], rest[..., 0, 0])
    return x4, x5, x6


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
    px, py, pz = t[..., 0, 3], t[..., 1, 3], t[..., 2, 3]
    height = pz - d1
    r2 = px**2 + py**2
    shoulder_ok = r2 >= d3**2 - _TOL
    reach_abs = np.sqrt(np.maximum(r2 - d3**2, 0.0))
    heading = np.arctan2(py, px)
    link3 = np.hypot(a3, d4)
    phi = np.arctan2(d4, a3)

    x = np.full((*batch, 8, 6), np.nan)
    ok = np.zeros((*batch, 8), dtype=bool)
    for s, sign in enumerate((1.0, -1.0)):
        reach = sign * reach_abs  # X
        x1 = heading - np.arctan2(-d3, reach)
        # a3 cos(x3) - d4 sin(x3) = link3 cos(x3 + phi) = k
        k = (reach**2 + height**2 - a2**2 - a3**2 - d4**2) / (2 * a2)
        cos_arg = k / link3
        elbow_ok = shoulder_ok & (np.abs(cos_arg) <= 1 + _TOL)
        angle = np.arccos(np.clip(cos_arg, -1.0, 1.0))
        arm = []
        for x3 in (-phi + angle, -phi - angle):
            vx = a2 + a3 * np.cos(x3) - d4 * np.sin(x3)
            vy = a3 * np.sin(x3) + d4 * np.cos(x3)
            x2 = np.arctan2(height, reach) - np.arctan2(vy, vx)
            arm.append((x2, x3))
        up_first = elbow_is_up(reach, height, a2 * np.cos(arm[0][0]), a2 * np.sin(arm[0][0]))
        ordered = (
            tuple(np.where(up_first, a, b) for a, b in zip(arm[0], arm[1], strict=True)),
            tuple(np.where(up_first, b, a) for a, b in zip(arm[0], arm[1], strict=True)),
        )
        for e, (x2, x3) in enumerate(ordered):
            r03 = rot_z(x1) @ rot_x(np.pi / 2) @ rot_z(x2 + x3)
            # body frame 4 before its motion is DH frame 3 = r03 Rx(-pi/2)
            relative = np.swapaxes(r03 @ rot_x(-np.pi / 2), -1, -2) @ t[..., :3, :3]
            x4, x5, x6 = spherical_wrist(relative, np.pi / 2, -np.pi / 2)
            for w in range(2):
                slot = 4 * s + 2 * e + w
                x[..., slot, :] = np.stack([x1, x2, x3, x4[..., w], x5[..., w], x6[..., w]], axis=-1)
                ok[..., slot] = elbow_ok
    x = wrap_angle(x)
    x[~ok] = np.nan
    return x, ok
