"""The canonical serial chain that every kernel computes with.

Each body ``i`` (1..n) hangs from body ``i-1`` (body 0 is the robot base) through a fixed placement
``(joint_rotation[i], joint_translation[i])`` followed by the joint's own motion about (revolute) or
along (prismatic) the local z axis. Modified DH rows, standard DH rows and URDF joints all map onto
this form (see :mod:`baseplace.kernels.dh`), so dynamics and kinematics are written once.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from . import bounds

REVOLUTE = 0
PRISMATIC = 1

FloatArray = NDArray[np.float64]

#: Gravitational acceleration of an upright base, in its frame [m/s^2]: 9.81 along -z.
GRAVITY_M_S2 = (0.0, 0.0, -9.81)


@dataclass(frozen=True, eq=False)
class Chain:
    """A serial chain of ``n`` one-axis joints with rigid bodies, in SI units.

    Attributes
    ----------
    joint_rotation : ndarray, shape (n, 3, 3)
        Rotation of joint frame ``i`` (before its motion) in body frame ``i-1``.
    joint_translation : ndarray, shape (n, 3)
        Origin of joint frame ``i`` in body frame ``i-1`` [m].
    joint_type : ndarray of int, shape (n,)
        ``REVOLUTE`` (0) or ``PRISMATIC`` (1); the joint moves about / along its local z.
    joint_offset : ndarray, shape (n,)
        Added to the user's joint coordinate before it enters the kinematics [rad or m]
        (DH tables with a constant theta or d offset).
    mass : ndarray, shape (n,)
        Body masses [kg].
    com : ndarray, shape (n, 3)
        Centre of mass of each body in its own frame [m].
    inertia : ndarray, shape (n, 3, 3)
        Inertia tensor of each body about its centre of mass, in its own frame [kg m^2].
    armature : ndarray, shape (n,)
        Reflected rotor inertia of each joint's drive, ``G^2 J_motor`` [kg m^2] (or reflected mass
        [kg] for a prismatic joint); it adds ``armature * qdd`` to the joint's own torque.
    tool_rotation, tool_translation : ndarray, shapes (3, 3) and (3,)
        Tool (end-effector) frame in the last body's frame.
    gravity : ndarray, shape (3,)
        Gravitational acceleration in the base frame [m/s^2]; ``GRAVITY_M_S2`` for an upright base.
    """

    joint_rotation: FloatArray
    joint_translation: FloatArray
    joint_type: NDArray[np.int64]
    mass: FloatArray
    com: FloatArray
    inertia: FloatArray
    joint_offset: FloatArray = field(default_factory=lambda: np.zeros(0))
    armature: FloatArray = field(default_factory=lambda: np.zeros(0))
    tool_rotation: FloatArray = field(default_factory=lambda: np.eye(3))
    tool_translation: FloatArray = field(default_factory=lambda: np.zeros(3))
    gravity: FloatArray = field(default_factory=lambda: np.array(GRAVITY_M_S2))

    def __post_init__(self) -> None:
        n = len(self.joint_type)
        as_float = {
            "joint_rotation": (n, 3, 3),
            "joint_translation": (n, 3),
            "mass": (n,),
            "com": (n, 3),
            "inertia": (n, 3, 3),
            "joint_offset": (n,),
            "armature": (n,),
            "tool_rotation": (3, 3),
            "tool_translation": (3,),
            "gravity": (3,),
        }
        for name in ("joint_offset", "armature"):
            if np.size(getattr(self, name)) == 0:
                object.__setattr__(self, name, np.zeros(n))
        for name, shape in as_float.items():
            value = np.array(getattr(self, name), dtype=float)
            if value.shape != shape:
                raise ValueError(f"Chain.{name}: expected shape {shape}, got {value.shape}")
            if not np.all(np.isfinite(value)):
                raise ValueError(f"Chain.{name}: values must be finite")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        joint_type = np.array(self.joint_type, dtype=np.int64)
        if not np.all((joint_type == REVOLUTE) | (joint_type == PRISMATIC)):
            raise ValueError("Chain.joint_type: each entry must be REVOLUTE (0) or PRISMATIC (1)")
        joint_type.setflags(write=False)
        object.__setattr__(self, "joint_type", joint_type)
        for i in range(n):
            bounds.mass_kg(self.mass[i], f"Chain.mass[{i}]")
            bounds.inertia_kg_m2(self.inertia[i], f"Chain.inertia[{i}]")
            bounds.within(self.armature[i], f"Chain.armature[{i}]", 0.0, bounds.INERTIA_KG_M2, "kg m^2")
        for name in ("joint_translation", "com", "tool_translation"):
            bounds.lengths_m(getattr(self, name), f"Chain.{name}")

    @property
    def n_joints(self) -> int:
        return len(self.joint_type)

    def with_payload(self, mass_kg: float) -> Chain:
        """Return the chain with a point mass rigidly attached at the tool point.

        The payload merges into the last body (parallel-axis theorem), so the dynamics kernels need
        no special case for it.
        """
        mass_kg = bounds.mass_kg(mass_kg, "payload")
        if mass_kg == 0:
            return self
        m0 = self.mass[-1]
        c0 = self.com[-1]
        cp = self.tool_translation
        m = m0 + mass_kg
        c = (m0 * c0 + mass_kg * cp) / m
        inertia = self.inertia[-1] + _steiner(m0, c0 - c) + _steiner(mass_kg, cp - c)
        mass = self.mass.copy()
        com = self.com.copy()
        inertias = self.inertia.copy()
        mass[-1], com[-1], inertias[-1] = m, c, inertia
        return replace_arrays(self, mass=mass, com=com, inertia=inertias)


def _steiner(mass: float, offset: FloatArray) -> FloatArray:
    """Inertia of a point mass at ``offset`` about the origin (parallel-axis term)."""
    return mass * (float(offset @ offset) * np.eye(3) - np.outer(offset, offset))


def replace_arrays(chain: Chain, **changes: object) -> Chain:
    """``dataclasses.replace`` for a chain (kept here so callers need not know the fields)."""
    return replace(chain, **changes)  # type: ignore[arg-type]
