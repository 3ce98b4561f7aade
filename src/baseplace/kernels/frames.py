"""Small rotations and rigid transforms for compiled per-pose kernels (the closed-form IK).

Scalar, allocation-free counterparts of :mod:`.spatial`'s batched numpy functions: a kernel that
solves one pose at a time composes a few 3x3 and 4x4 matrices per solution, where numpy's batched
products would each cost more in calls than in arithmetic. Entries are summed in the order numpy's
products sum them: the compiled UR solver gives the numpy one's results bit for bit, the Puma's
(whose wrist multiplies in another order) to 4e-12 rad away from the wrist singularity.
"""

from __future__ import annotations

import math

import numba

from .chain import FloatArray


@numba.njit(cache=True, nogil=True)
def clip_unit(x: float) -> float:
    """``x`` clipped to [-1, 1] (the argument of an arccos or arcsin)."""
    return min(max(x, -1.0), 1.0)


@numba.njit(cache=True, nogil=True)
def wrap(angle: float) -> float:
    """``(angle + pi) % (2 pi) - pi``: numba's remainder of floats is Python's and numpy's (floored)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@numba.njit(cache=True, nogil=True)
def dh_transform(theta: float, d: float, a: float, alpha: float, out: FloatArray) -> None:
    """Standard DH transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` into ``out`` (4, 4)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = ct, -st * ca, st * sa, a * ct
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = st, ct * ca, -ct * sa, a * st
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = 0.0, sa, ca, d
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@numba.njit(cache=True, nogil=True)
def product(a: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """``out = a @ b`` of square matrices (``out`` distinct from both)."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            s = 0.0
            for k in range(n):
                s += a[i, k] * b[k, j]
            out[i, j] = s


@numba.njit(cache=True, nogil=True)
def transposed_product(a: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """``out = a^T @ b`` of square matrices (``out`` distinct from both)."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            s = 0.0
            for k in range(n):
                s += a[k, i] * b[k, j]
            out[i, j] = s


@numba.njit(cache=True, nogil=True)
def rigid_inverse(t: FloatArray, out: FloatArray) -> None:
    """``out = [R^T, -R^T p]`` of a rigid transform ``t`` (4, 4)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = t[j, i]
        out[i, 3] = -(t[0, i] * t[0, 3] + t[1, i] * t[1, 3] + t[2, i] * t[2, 3])
        out[3, i] = 0.0
    out[3, 3] = 1.0


@numba.njit(cache=True, nogil=True)
def rz_rx(angle_z: float, angle_x: float, out: FloatArray) -> None:
    """``out = Rz(angle_z) Rx(angle_x)`` (3, 3)."""
    cz, sz, cx, sx = math.cos(angle_z), math.sin(angle_z), math.cos(angle_x), math.sin(angle_x)
    out[0, 0], out[0, 1], out[0, 2] = cz, -sz * cx, sz * sx
    out[1, 0], out[1, 1], out[1, 2] = sz, cz * cx, -cz * sx
    out[2, 0], out[2, 1], out[2, 2] = 0.0, sx, cx
