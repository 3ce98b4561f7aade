"""The branches of an arm's inverse kinematics, named from signs of its geometry.

A solution of an arm's inverse kinematics is labelled by its *branch*, from signs of the arm's
geometry, where the geometry has them:

* shoulder ``front`` / ``back``: the wrist point ahead of or behind the plane of joint 1's axis
  and joint 2's axis (the sign of ``(w - o1) . (z1 x z2)``);
* elbow ``up`` / ``down``, when joints 2 and 3 are parallel: the elbow above or below the
  shoulder–wrist line along joint 1's axis, in the plane square to joint 2's axis (the sign of
  ``e . z1``, with ``e`` the part of ``o3 - o2`` square to ``w - o2``, both projected on that
  plane);
* wrist ``noflip`` / ``flip``, for six or more joints: the sign of ``(z4 x z6) . z5``.

Here ``z_i`` and ``o_i`` are joint ``i``'s axis and origin in the base frame and ``w`` is joint 5's
origin (the tool point on shorter arms); for the elbow of an arm whose joint 4 is parallel to joints 2
and 3 (a UR), ``w`` is joint 4's origin, the end of the planar arm. The signs follow each robot's
own axis directions, so a label means the same branch at every base of one robot, and the
configuration choice can keep one branch for a whole cycle. The closed forms' labels follow the
same definitions (:mod:`baseplace.model.ik_recognise`): a UR or a Puma solved numerically gets
the labels of its closed form.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import REVOLUTE, Chain, FloatArray
from ..kernels.ik_branches import branch_codes
from ..kernels.kinematics import forward_kinematics

_PARALLEL = 1e-6  # |z_a x z_b| below this: the axes are parallel
_CROSSING = 0.1  # |z1 x z2| above this: the shoulder has a front and a back


@dataclass(frozen=True)
class Branches:
    """Which branch signs a chain's geometry has (see the module's docstring).

    Attributes
    ----------
    joints : tuple of int
        The zero-based joints the signs are taken on (the free joint of a redundant arm left out).
    shoulder, elbow, wrist : bool
    planar_arm : bool
        Joint 4 parallel to joints 2 and 3: the elbow is judged against joint 4's origin.
    """

    joints: tuple[int, ...]
    shoulder: bool
    elbow: bool
    wrist: bool
    planar_arm: bool = False  # joint 4 parallel to joints 2 and 3 (as on a UR)

    @classmethod
    def of(cls, chain: Chain, joints: tuple[int, ...]) -> Branches:
        frames = forward_kinematics(chain, np.zeros(chain.n_joints)).frames
        axes = frames[list(joints)][:, :3, 2]
        revolute = chain.joint_type[list(joints)] == REVOLUTE

        def cross(a: int, b: int) -> float:
            return float(np.linalg.norm(np.cross(axes[a], axes[b])))

        has = len(joints)
        shoulder = has >= 3 and bool(revolute[:2].all()) and cross(0, 1) > _CROSSING
        elbow = has >= 3 and bool(revolute[1:3].all()) and cross(1, 2) < _PARALLEL
        wrist = has >= 6 and bool(revolute[3:6].all())
        planar = elbow and has >= 4 and cross(1, 3) < _PARALLEL
        return cls(joints, shoulder, elbow, wrist, planar)

    @property
    def names(self) -> tuple[str, ...]:
        """Branch labels in the order of :meth:`code`; ``("any",)`` when there is no sign."""
        parts = [
            pair
            for pair, used in (
                (("front", "back"), self.shoulder),
                (("up", "down"), self.elbow),
                (("noflip", "flip"), self.wrist),
            )
            if used
        ]
        return tuple("-".join(p) for p in itertools.product(*parts)) if parts else ("any",)

    def code(self, chain: Chain, q: FloatArray) -> NDArray[np.int64]:
        """Index into :attr:`names` of the branch of each solution q (..., n) (compiled:
        :func:`~baseplace.kernels.ik_branches.branch_codes`)."""
        q = np.asarray(q, dtype=float)
        flat = q.reshape(-1, q.shape[-1])
        codes = branch_codes(chain, flat, self.joints, self.shoulder, self.elbow, self.wrist, self.planar_arm)
        return codes.reshape(q.shape[:-1])
