"""Denavit–Hartenberg tables to the canonical :class:`~baseplace.kernels.chain.Chain`.

Modified (Craig) DH row ``i`` is ``(a_{i-1}, alpha_{i-1}, d_i, theta_i)`` and places frame ``i`` at
``Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`` in frame ``i-1``. Because ``Rz`` and ``Tz``
commute, the fixed part ``Rx(alpha) Tx(a) Tz(d)`` is the joint placement and ``Rz(theta)`` the
motion, so modified-DH frames *are* the chain's body frames.

Standard DH row ``i`` is ``(d_i, theta_i, a_i, alpha_i)`` and places frame ``i`` at
``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``. It is the same chain with the ``(a, alpha)`` of each row
moved to the next joint: body frame ``i`` is the standard frame ``i-1`` moved by ``Tz(d_i) Rz(theta_i)``.
Inertial data given in standard frames is moved into body frames here, once.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .chain import GRAVITY_M_S2, PRISMATIC, REVOLUTE, Chain, FloatArray
from .spatial import rot_x

MODIFIED = "modified"
STANDARD = "standard"


def chain_from_dh(
    rows: ArrayLike,
    *,
    convention: str,
    mass: ArrayLike,
    com: ArrayLike,
    inertia: ArrayLike,
    joint_types: Sequence[str] | None = None,
    tool_rotation: ArrayLike | None = None,
    tool_translation: ArrayLike | None = None,
    gravity: ArrayLike = GRAVITY_M_S2,
) -> Chain:
    """Build a chain from a DH table and per-link inertial data given in the DH link frames.

    Parameters
    ----------
    rows : array-like, shape (n, 4)
        ``(a_{i-1}, alpha_{i-1}, d_i, theta_i)`` for ``"modified"``; ``(d_i, theta_i, a_i, alpha_i)``
        for ``"standard"`` [m, rad]. ``theta`` (revolute) or ``d`` (prismatic) is the joint's offset.
    convention : {"modified", "standard"}
    mass : array-like, shape (n,)  [kg]
    com : array-like, shape (n, 3)
        Centre of mass of link ``i`` in DH frame ``i`` [m].
    inertia : array-like, shape (n, 3, 3)
        Inertia of link ``i`` about its centre of mass, in DH frame ``i`` [kg m^2].
    joint_types : sequence of {"revolute", "prismatic"}, optional
        All revolute by default.
    tool_rotation, tool_translation : array-like, optional
        Tool frame in DH frame ``n``.
    gravity : array-like, shape (3,)
        Gravity in the base frame [m/s^2].
    """
    table = np.asarray(rows, dtype=float)
    if table.ndim != 2 or table.shape[1] != 4:
        raise ValueError(f"DH table: expected shape (n, 4), got {table.shape}")
    n = table.shape[0]
    types = np.array([_joint_type(t) for t in (joint_types or ["revolute"] * n)], dtype=np.int64)
    if len(types) != n:
        raise ValueError(f"DH table: {n} rows but {len(types)} joint types")
    com_arr = np.asarray(com, dtype=float).reshape(n, 3)
    inertia_arr = np.asarray(inertia, dtype=float).reshape(n, 3, 3)
    tool_r = np.eye(3) if tool_rotation is None else np.asarray(tool_rotation, dtype=float)
    tool_p = np.zeros(3) if tool_translation is None else np.asarray(tool_translation, dtype=float)

    if convention == MODIFIED:
        a_prev, alpha_prev, d, theta = table.T
    elif convention == STANDARD:
        d, theta, a, alpha = table.T
        a_prev = np.concatenate([[0.0], a[:-1]])
        alpha_prev = np.concatenate([[0.0], alpha[:-1]])
        # Standard frame i = body frame i . Tx(a_i) Rx(alpha_i): move inertials and tool into bodies.
        r_link = rot_x(alpha)
        p_link = np.stack([a, np.zeros(n), np.zeros(n)], axis=-1)
        com_arr = p_link + np.einsum("nij,nj->ni", r_link, com_arr)
        inertia_arr = r_link @ inertia_arr @ np.swapaxes(r_link, -1, -2)
        tool_p = p_link[-1] + r_link[-1] @ tool_p
        tool_r = r_link[-1] @ tool_r
    else:
        raise ValueError(f"DH convention must be 'modified' or 'standard', got {convention!r}")

    rotation = rot_x(alpha_prev)
    translation = np.stack([a_prev, np.zeros(n), np.zeros(n)], axis=-1)
    # A revolute joint's d is part of its fixed placement; a prismatic joint's d is its offset.
    revolute = types == REVOLUTE
    translation = translation + np.where(
        revolute[:, None], rotation @ np.array([0.0, 0.0, 1.0]) * d[:, None], 0.0
    )
    offset = np.where(revolute, theta, d)
    # A prismatic joint's fixed theta rotates its placement instead.
    rotation = np.where(
        revolute[:, None, None], rotation, rotation @ _rot_z_stack(np.where(revolute, 0.0, theta))
    )
    return Chain(
        joint_rotation=rotation,
        joint_translation=translation,
        joint_type=types,
        joint_offset=offset,
        mass=np.asarray(mass, dtype=float),
        com=com_arr,
        inertia=inertia_arr,
        tool_rotation=tool_r,
        tool_translation=tool_p,
        gravity=np.asarray(gravity, dtype=float),
    )


def _rot_z_stack(angles: FloatArray) -> FloatArray:
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros((len(angles), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out


def _joint_type(name: str) -> int:
    if name == "revolute":
        return REVOLUTE
    if name == "prismatic":
        return PRISMATIC
    raise ValueError(f"joint type must be 'revolute' or 'prismatic', got {name!r}")
