"""Elementary rotations and homogeneous transforms, batched over leading axes."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def rot_x(angle: ArrayLike) -> FloatArray:
    """Rotation about x. ``angle`` of shape (...) gives shape (..., 3, 3)."""
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(*a.shape, 3, 3)


def rot_y(angle: ArrayLike) -> FloatArray:
    """Rotation about y. ``angle`` of shape (...) gives shape (..., 3, 3)."""
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(*a.shape, 3, 3)


def rot_z(angle: ArrayLike) -> FloatArray:
    """Rotation about z. ``angle`` of shape (...) gives shape (..., 3, 3)."""
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape(*a.shape, 3, 3)


def rpy_to_matrix(rpy: ArrayLike) -> FloatArray:
    """Roll-pitch-yaw (fixed axes x, y, z; URDF convention) to rotation, shape (..., 3) -> (..., 3, 3)."""
    r = np.asarray(rpy, dtype=float)
    return rot_z(r[..., 2]) @ rot_y(r[..., 1]) @ rot_x(r[..., 0])


def matrix_to_rpy(rotation: ArrayLike) -> FloatArray:
    """Inverse of :func:`rpy_to_matrix`, shape (..., 3, 3) -> (..., 3) [rad]."""
    m = np.asarray(rotation, dtype=float)
    pitch = np.arctan2(-m[..., 2, 0], np.hypot(m[..., 0, 0], m[..., 1, 0]))
    roll = np.arctan2(m[..., 2, 1], m[..., 2, 2])
    yaw = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def homogeneous(rotation: ArrayLike, translation: ArrayLike) -> FloatArray:
    """Stack rotation (..., 3, 3) and translation (..., 3) into transforms (..., 4, 4)."""
    r = np.asarray(rotation, dtype=float)
    p = np.asarray(translation, dtype=float)
    shape = np.broadcast_shapes(r.shape[:-2], p.shape[:-1])
    out = np.zeros((*shape, 4, 4))
    out[..., :3, :3] = r
    out[..., :3, 3] = p
    out[..., 3, 3] = 1.0
    return out


def rigid_inverse(transform: ArrayLike) -> FloatArray:
    """Inverse of rigid transforms (..., 4, 4): ``[R^T, -R^T p]``."""
    t = np.asarray(transform, dtype=float)
    r_t = np.swapaxes(t[..., :3, :3], -1, -2)
    return homogeneous(r_t, -np.einsum("...ij,...j->...i", r_t, t[..., :3, 3]))


def wrap_angle(angle: ArrayLike) -> FloatArray:
    """Wrap angles into [-pi, pi)."""
    a = np.asarray(angle, dtype=float)
    # whole turns off by rounding: 4x faster than numpy's floating-point remainder
    wrapped = a - (2 * np.pi) * np.round(a / (2 * np.pi))
    wrapped = np.where(wrapped >= np.pi, wrapped - 2 * np.pi, wrapped)
    return np.where(wrapped < -np.pi, wrapped + 2 * np.pi, wrapped)  # rounding's last bit


def in_base_frames(targets: FloatArray, bases: FloatArray) -> FloatArray:
    """World points (P, 3) or poses (P, 4, 4) in the frames of bases (N, 3 | 4): ``x, y, z`` [m]
    and optionally a yaw [rad] about the vertical; shape (N, P, 3) or (N, P, 4, 4)."""
    yaw = bases[:, 3] if bases.shape[1] == 4 else np.zeros(len(bases))
    rot_t = np.swapaxes(rot_z(yaw), -1, -2)[:, None]  # (N, 1, 3, 3) world -> base
    origin = bases[:, None, :3]
    if targets.ndim == 2:
        return np.asarray(np.einsum("nij,npj->npi", rot_t[:, 0], targets[None] - origin), dtype=np.float64)
    out = np.zeros((len(bases), *targets.shape))
    out[..., :3, :3] = rot_t @ targets[None, :, :3, :3]
    out[..., :3, 3] = np.einsum("nij,npj->npi", rot_t[:, 0], targets[None, :, :3, 3] - origin)
    out[..., 3, 3] = 1.0
    return out
