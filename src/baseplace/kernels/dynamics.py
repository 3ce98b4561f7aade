"""Recursive Newton–Euler inverse dynamics, batched over leading axes.

The recursion is written once, per sample, with scalar arithmetic, and compiled by numba over the
batch: a 6-joint chain costs a few hundred floating-point operations per sample, which numpy's
per-call overhead on (batch, 3) arrays would multiply several times over.

Conventions (defined here only): body frames as in :class:`~baseplace.kernels.chain.Chain`; the
base's linear acceleration is set to ``-gravity`` so that gravity enters as an inertial force; joint
``i``'s torque is the z component of the moment (revolute) or force (prismatic) that body ``i-1``
exerts on body ``i``, expressed in body frame ``i``.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import PRISMATIC, Chain, FloatArray
from .compiled import serial_and_parallel, spread

_BLOCK = 256  # samples per parallel task: workspace is allocated once per block

#: Workspace of :func:`rnea_block` (:func:`rnea_workspace`), per body: its rotation in its parent
#: (row-major), its origin there, and the force and moment on it.
RneaWorkspace = tuple[FloatArray, FloatArray, FloatArray, FloatArray]


@numba.njit(cache=True, nogil=True)
def rnea_workspace(n_bodies: int) -> RneaWorkspace:
    """Workspace for :func:`rnea_block` on ``n_bodies`` loaded bodies, reused across calls."""
    return np.empty((n_bodies, 9)), np.empty((n_bodies, 3)), np.empty((n_bodies, 3)), np.empty((n_bodies, 3))


@numba.njit(cache=True, nogil=True)
def rnea_block(
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    start: int,
    stop: int,
    offset: FloatArray,
    place_r: FloatArray,
    place_p: FloatArray,
    prismatic: NDArray[np.bool_],
    mass: FloatArray,
    com: FloatArray,
    inertia: FloatArray,
    accel0: FloatArray,
    tau: FloatArray,
    workspace: RneaWorkspace,
) -> None:
    # bodies past the last massive one feel no force: their torques are zero and are not computed
    n = mass.shape[0]
    # per-joint workspace (rnea_workspace), reused for every sample of the block
    rot, pos, force, moment = workspace
    for k in range(start, stop):
        wx = wy = wz = 0.0  # angular velocity of the parent body, in its frame
        ax_ = ay = az = 0.0  # angular acceleration of the parent
        lx, ly, lz = accel0[0], accel0[1], accel0[2]  # linear acceleration of the parent's origin
        for i in range(n):
            x = q[k, i] + offset[i]
            if prismatic[i]:
                c, s = 1.0, 0.0
            else:
                c, s = math.cos(x), math.sin(x)
            # R = P . Rz(q): columns 0, 1 mix with (c, s); column 2 is P's
            r00 = place_r[i, 0] * c + place_r[i, 1] * s
            r01 = -place_r[i, 0] * s + place_r[i, 1] * c
            r02 = place_r[i, 2]
            r10 = place_r[i, 3] * c + place_r[i, 4] * s
            r11 = -place_r[i, 3] * s + place_r[i, 4] * c
            r12 = place_r[i, 5]
            r20 = place_r[i, 6] * c + place_r[i, 7] * s
            r21 = -place_r[i, 6] * s + place_r[i, 7] * c
            r22 = place_r[i, 8]
            px, py, pz = place_p[i, 0], place_p[i, 1], place_p[i, 2]
            if prismatic[i]:
                px += r02 * x
                py += r12 * x
                pz += r22 * x
            rot[i, 0], rot[i, 1], rot[i, 2] = r00, r01, r02
            rot[i, 3], rot[i, 4], rot[i, 5] = r10, r11, r12
            rot[i, 6], rot[i, 7], rot[i, 8] = r20, r21, r22
            pos[i, 0], pos[i, 1], pos[i, 2] = px, py, pz
            # parent's origin acceleration carried to this origin, still in the parent frame
            tx = ay * pz - az * py
            ty = az * px - ax_ * pz
            tz = ax_ * py - ay * px
            ux = wy * pz - wz * py
            uy = wz * px - wx * pz
            uz = wx * py - wy * px
            bx = lx + tx + (wy * uz - wz * uy)
            by = ly + ty + (wz * ux - wx * uz)
            bz = lz + tz + (wx * uy - wy * ux)
            # rotate into this body: R^T v
            lx = r00 * bx + r10 * by + r20 * bz
            ly = r01 * bx + r11 * by + r21 * bz
            lz = r02 * bx + r12 * by + r22 * bz
            vx = r00 * wx + r10 * wy + r20 * wz
            vy = r01 * wx + r11 * wy + r21 * wz
            vz = r02 * wx + r12 * wy + r22 * wz
            ex = r00 * ax_ + r10 * ay + r20 * az
            ey = r01 * ax_ + r11 * ay + r21 * az
            ez = r02 * ax_ + r12 * ay + r22 * az
            rate, accel = qd[k, i], qdd[k, i]
            if prismatic[i]:
                wx, wy, wz = vx, vy, vz
                ax_, ay, az = ex, ey, ez
                # Coriolis 2 w x (rate z) and the joint's own acceleration
                lx += 2.0 * wy * rate
                ly -= 2.0 * wx * rate
                lz += accel
            else:
                wx, wy, wz = vx, vy, vz + rate
                ax_ = ex + vy * rate
                ay = ey - vx * rate
                az = ez + accel
            # centre-of-mass acceleration, then the body's inertial force and moment
            cx, cy, cz = com[i, 0], com[i, 1], com[i, 2]
            ux = wy * cz - wz * cy
            uy = wz * cx - wx * cz
            uz = wx * cy - wy * cx
            m = mass[i]
            fx = m * (lx + (ay * cz - az * cy) + (wy * uz - wz * uy))
            fy = m * (ly + (az * cx - ax_ * cz) + (wz * ux - wx * uz))
            fz = m * (lz + (ax_ * cy - ay * cx) + (wx * uy - wy * ux))
            hx = inertia[i, 0] * wx + inertia[i, 1] * wy + inertia[i, 2] * wz
            hy = inertia[i, 3] * wx + inertia[i, 4] * wy + inertia[i, 5] * wz
            hz = inertia[i, 6] * wx + inertia[i, 7] * wy + inertia[i, 8] * wz
            force[i, 0], force[i, 1], force[i, 2] = fx, fy, fz
            moment[i, 0] = inertia[i, 0] * ax_ + inertia[i, 1] * ay + inertia[i, 2] * az + (wy * hz - wz * hy)
            moment[i, 1] = inertia[i, 3] * ax_ + inertia[i, 4] * ay + inertia[i, 5] * az + (wz * hx - wx * hz)
            moment[i, 2] = inertia[i, 6] * ax_ + inertia[i, 7] * ay + inertia[i, 8] * az + (wx * hy - wy * hx)
        # backward pass: what the child pushes back, in this body's frame
        gx = gy = gz = 0.0  # child's force on this body's side, rotated into this frame
        nx = ny = nz = 0.0
        for i in range(n - 1, -1, -1):
            fx, fy, fz = force[i, 0], force[i, 1], force[i, 2]
            cx, cy, cz = com[i, 0], com[i, 1], com[i, 2]
            mx = moment[i, 0] + nx + (cy * fz - cz * fy)
            my = moment[i, 1] + ny + (cz * fx - cx * fz)
            mz = moment[i, 2] + nz + (cx * fy - cy * fx)
            if i < n - 1:
                px, py, pz = pos[i + 1, 0], pos[i + 1, 1], pos[i + 1, 2]
                mx += py * gz - pz * gy
                my += pz * gx - px * gz
                mz += px * gy - py * gx
            fx += gx
            fy += gy
            fz += gz
            tau[k, i] = fz if prismatic[i] else mz
            # rotate this joint's force and moment into the parent's frame: R v
            gx = rot[i, 0] * fx + rot[i, 1] * fy + rot[i, 2] * fz
            gy = rot[i, 3] * fx + rot[i, 4] * fy + rot[i, 5] * fz
            gz = rot[i, 6] * fx + rot[i, 7] * fy + rot[i, 8] * fz
            nx = rot[i, 0] * mx + rot[i, 1] * my + rot[i, 2] * mz
            ny = rot[i, 3] * mx + rot[i, 4] * my + rot[i, 5] * mz
            nz = rot[i, 6] * mx + rot[i, 7] * my + rot[i, 8] * mz


def _rnea_batch(
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    offset: FloatArray,
    place_r: FloatArray,
    place_p: FloatArray,
    prismatic: NDArray[np.bool_],
    mass: FloatArray,
    com: FloatArray,
    inertia: FloatArray,
    accel0: FloatArray,
) -> FloatArray:
    samples = q.shape[0]
    tau = np.empty_like(q)
    tau[:, mass.shape[0] :] = 0.0
    blocks = (samples + _BLOCK - 1) // _BLOCK
    for b in numba.prange(blocks):
        start = b * _BLOCK
        stop = min(start + _BLOCK, samples)
        workspace = rnea_workspace(mass.shape[0])
        rnea_block(
            q,
            qd,
            qdd,
            start,
            stop,
            offset,
            place_r,
            place_p,
            prismatic,
            mass,
            com,
            inertia,
            accel0,
            tau,
            workspace,
        )
    return tau


_rnea_serial, _rnea_parallel = serial_and_parallel(_rnea_batch, cache=True, nogil=True)
#: Samples below which the RNEA runs on one thread: waking the others costs more than it saves
#: (a PACS step of 5 bases, a single base).
PARALLEL_SAMPLES = 4096


def _dynamic_joints(chain: Chain) -> int:
    """Number of leading joints that carry load: one past the last body with mass or inertia."""
    loaded = (chain.mass > 0) | np.any(chain.inertia != 0, axis=(-1, -2))
    return int(np.nonzero(loaded)[0][-1]) + 1 if np.any(loaded) else 0


def inverse_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
    """Joint torques (forces) that produce ``qdd`` at ``(q, qd)`` under gravity.

    Parameters
    ----------
    chain : Chain
    q, qd, qdd : array-like, shape (..., n)
        Joint positions [rad or m], rates [rad/s or m/s] and accelerations [rad/s^2 or m/s^2];
        they broadcast against each other.

    Returns
    -------
    tau : ndarray, shape (..., n)
        Joint torques [N m] (forces [N] for prismatic joints).
    """
    q_arr, qd_arr, qdd_arr = np.broadcast_arrays(
        np.asarray(q, dtype=float), np.asarray(qd, dtype=float), np.asarray(qdd, dtype=float)
    )
    n = chain.n_joints
    if q_arr.shape[-1:] != (n,):
        raise ValueError(f"q, qd, qdd: expected shape (..., {n}), got {q_arr.shape}")
    shape = q_arr.shape
    # views, not copies, when the inputs are already contiguous float arrays
    flat = [np.ascontiguousarray(a.reshape(-1, n)) for a in (q_arr, qd_arr, qdd_arr)]
    *model, armature = rnea_arrays(chain)
    kernel = _rnea_parallel if spread(len(flat[0]), PARALLEL_SAMPLES) else _rnea_serial
    tau = kernel(flat[0], flat[1], flat[2], *model)
    if np.any(armature):
        add_armature(tau, flat[2], armature)
    return np.asarray(tau.reshape(shape), dtype=np.float64)


@numba.njit(cache=True, nogil=True)
def add_armature(tau: FloatArray, qdd: FloatArray, armature: FloatArray) -> None:
    """``tau += armature * qdd`` for samples (m, n): the drives' reflected rotor inertia."""
    for t in range(tau.shape[0]):
        for j in range(tau.shape[1]):
            tau[t, j] += armature[j] * qdd[t, j]


@functools.lru_cache(maxsize=64)  # by the chain's identity: a chain is frozen
def rnea_arrays(chain: Chain) -> tuple[Any, ...]:
    """The chain as the compiled RNEA takes it: joint offsets, placements (rotations row-major),
    prismatic flags, masses, centres of mass, inertias of the loaded bodies only (up to the last
    with mass), the base's acceleration ``-gravity``, and every joint's armature."""
    m = _dynamic_joints(chain)
    return (
        np.ascontiguousarray(chain.joint_offset[:m]),
        np.ascontiguousarray(chain.joint_rotation[:m].reshape(m, 9)),
        np.ascontiguousarray(chain.joint_translation[:m]),
        np.ascontiguousarray(chain.joint_type[:m] == PRISMATIC),
        np.ascontiguousarray(chain.mass[:m]),
        np.ascontiguousarray(chain.com[:m]),
        np.ascontiguousarray(chain.inertia[:m].reshape(m, 9)),
        np.ascontiguousarray(-chain.gravity),
        np.ascontiguousarray(chain.armature, dtype=float),
    )
