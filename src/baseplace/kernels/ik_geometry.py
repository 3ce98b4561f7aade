"""Standard-DH parameters read off a chain's joint axes, whatever its frames.

A revolute chain's kinematics depends only on its joint axes as lines in space (at one
configuration) and the last body's pose there; the frames it is written in are a choice. This
module recovers a standard-DH description ``Rz(x_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` (rows as in
:mod:`baseplace.kernels.ik_ur`) from those lines, with the twists ``alpha`` imposed by the caller,
so that a closed form written for one DH table can serve any chain of the same geometry.

DH frame ``i-1`` has its z axis on joint ``i``'s axis (Spong's convention). Between parallel axes
(``alpha_i = 0``) the common normal may slide along them; it is put through the previous frame's
origin (``d_i = 0``) and its x axis made to point within 90 degrees of the previous one.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .chain import Chain, FloatArray
from .kinematics import forward_kinematics
from .spatial import homogeneous


class JointLines(NamedTuple):
    """The joint axes of a chain at its kinematic zero (``q = -joint_offset``), in its base frame.

    Attributes
    ----------
    direction : ndarray, shape (n, 3)
        Unit direction of each axis (positive joint motion turns about it, right-handed).
    point : ndarray, shape (n, 3)
        A point on each axis [m] (the body frame's origin).
    last_body : ndarray, shape (4, 4)
        Pose of the last body frame.
    """

    direction: FloatArray
    point: FloatArray
    last_body: FloatArray


class DHFit(NamedTuple):
    """A standard-DH description of a chain's axes at one configuration.

    Attributes
    ----------
    base : ndarray, shape (4, 4)
        DH frame 0 in the chain's base frame.
    d, a : ndarray, shape (n,)
        Offsets along each z and lengths along each x [m].
    theta : ndarray, shape (n,)
        DH angle of each joint at the configuration the lines were taken at [rad].
    """

    base: FloatArray
    d: FloatArray
    a: FloatArray
    theta: FloatArray


def joint_lines(chain: Chain) -> JointLines:
    """Axes of ``chain``'s joints (each body frame's z axis) at its kinematic zero."""
    kin = forward_kinematics(chain, -chain.joint_offset)
    return JointLines(kin.frames[:, :3, 2].copy(), kin.frames[:, :3, 3].copy(), kin.frames[-1].copy())


def standard_dh(x: ArrayLike, d: FloatArray, a: FloatArray, alpha: FloatArray) -> FloatArray:
    """Pose of DH frame ``n`` in DH frame 0, ``prod_i Rz(x_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``.

    Parameters
    ----------
    x : array-like, shape (..., n)
        DH joint angles [rad].
    d, a, alpha : ndarray, shape (n,)
        DH offsets and lengths [m] and twists [rad].

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    x = np.asarray(x, dtype=float)
    c, s = np.cos(x), np.sin(x)
    ca, sa = np.cos(alpha), np.sin(alpha)
    link = np.zeros((*x.shape, 4, 4))
    link[..., 0, :] = np.stack([c, -s * ca, s * sa, a * c], axis=-1)
    link[..., 1, :] = np.stack([s, c * ca, -c * sa, a * s], axis=-1)
    link[..., 2, 1], link[..., 2, 2], link[..., 2, 3] = sa, ca, d
    link[..., 3, 3] = 1.0
    out = link[..., 0, :, :]
    for i in range(1, x.shape[-1]):
        out = out @ link[..., i, :, :]
    return out


def _signed_angle(u: FloatArray, v: FloatArray, axis: FloatArray) -> float:
    """Angle [rad] turning ``u`` onto ``v`` about ``axis`` (all unit, ``u, v`` across ``axis``)."""
    return float(np.arctan2(np.cross(u, v) @ axis, u @ v))


def fit_standard_dh(
    direction: FloatArray,
    point: FloatArray,
    alpha: tuple[float, ...],
    end_point: FloatArray | None,
    *,
    angle_tol: float,
    length_tol: float,
) -> DHFit | None:
    """Standard-DH parameters of the axes ``(direction, point)`` with the twists ``alpha``.

    Parameters
    ----------
    direction : ndarray, shape (n, 3)
        Unit axis directions in the base frame; DH frame ``i-1``'s z axis is ``direction[i-1]``.
    point : ndarray, shape (n, 3)
        A point on each axis [m].
    alpha : tuple of float, length n
        The twists to fit: ``0`` (the next axis parallel, same direction) or ``+-pi/2`` (the next
        axis perpendicular; the sign picks the x axis, ``x_i = z_{i-1} x z_i / sin(alpha_i)``).
        The last one must be 0: DH frame ``n`` turns with joint ``n`` about its axis.
    end_point : ndarray, shape (3,), or None
        DH frame ``n``'s origin is this point's foot on the last axis, or DH frame ``n-1``'s
        origin when None (``d_n = 0``).
    angle_tol : float
        ``|sin|`` below which axes count as parallel, ``|cos|`` below which as perpendicular.
    length_tol : float
        Parallel axes closer than this [m] count as one axis (and there is no fit). Whether other
        axes meet (``a_i = 0``) is for the caller to check.

    Returns
    -------
    DHFit or None
        None when the axes do not have the twists asked for, or two parallel axes coincide.
        Frame 0 has its origin at the base origin's foot on axis 1 and its x axis along frame 1's
        (so ``theta[0] = 0``); frame ``n``'s x axis is frame ``n-1``'s (``theta[-1] = 0``).
    """
    n = len(alpha)
    if n < 2 or alpha[-1] != 0.0 or direction.shape != (n, 3) or point.shape != (n, 3):
        raise ValueError("fit_standard_dh: two or more axes, one twist each, the last one zero")
    z = direction[0]
    origin = point[0] - (point[0] @ z) * z  # the base origin's foot on axis 1: frame 0's origin
    base_origin = origin
    x_axis: FloatArray | None = None
    x_first: FloatArray | None = None
    d, a, theta = np.zeros(n), np.zeros(n), np.zeros(n)
    for i in range(n - 1):
        w, p = direction[i + 1], point[i + 1]
        cross = np.cross(z, w)
        sin_abs = float(np.linalg.norm(cross))
        if alpha[i] == 0.0:
            if sin_abs > angle_tol or z @ w < 0:
                return None
            r = p - origin
            normal = r - (r @ z) * z  # from this axis to the next, across both
            length = float(np.linalg.norm(normal))
            if length <= length_tol:
                return None
            x_new = normal / length
            if x_axis is not None and x_new @ x_axis < 0:
                x_new = -x_new
            a[i] = float(normal @ x_new)
            foot_next = origin + normal
        else:
            if abs(float(z @ w)) > angle_tol:
                return None
            x_new = cross / sin_abs * np.sign(alpha[i])
            # closest points of the two lines: origin + t z and p + u w
            r = p - origin
            b = float(z @ w)
            e, f = float(r @ z), float(r @ w)
            denominator = 1.0 - b * b
            t = (e - b * f) / denominator
            u = (b * e - f) / denominator
            d[i] = t
            foot_next = p + u * w
            a[i] = float((foot_next - (origin + t * z)) @ x_new)
        if x_axis is None:
            x_first = x_new  # frame 0 takes frame 1's x axis: theta[0] = 0
        else:
            theta[i] = _signed_angle(x_axis, x_new, z)
        x_axis, z, origin = x_new, w, foot_next
    assert x_axis is not None and x_first is not None  # n >= 2: the loop ran
    if end_point is not None:
        d[-1] = float((end_point - origin) @ z)
    z0 = direction[0]
    base = homogeneous(np.stack([x_first, np.cross(z0, x_first), z0], axis=-1), base_origin)
    return DHFit(base=base, d=d, a=a, theta=theta)
