"""Closed-form IK found from a chain's geometry, whatever frames the chain is written in.

:func:`recognise_closed_form` reads a 6-joint revolute chain's joint axes as lines in space, checks
them against the two geometries whose closed forms the built-in arms use, and on a match returns a
:class:`RecognisedIK` that maps targets into the closed form's DH frames and its solutions back:

``ur``
    Joints 2, 3 and 4 parallel (Universal Robots UR3/5/10/16, CB3 and e-Series):
    :func:`~baseplace.kernels.ik_ur.ur_ik`.
``puma``
    Axes 4–6 meeting in a point (a spherical wrist), joints 2 and 3 parallel and joint 1 meeting
    joint 2 at a right angle, with or without a shoulder offset along joint 2:
    :func:`~baseplace.kernels.ik_spherical.puma_ik`.

Tolerance: axes count as parallel or perpendicular when ``|sin|`` or ``|cos|`` of the angle between
them is below ``1e-9``, and as meeting when their common normal is shorter than ``1e-9`` times the
arm's size (the summed lengths of its joint placements). That accepts URDFs written with ``pi/2``
to 11 digits (ROS ``ur_description``: ``1.57079632679``, 5e-12 off) and rejects anything a
manufacturer would have built on purpose. A match is then *verified*: the forward kinematics of
the ideal DH model (exact twists, exactly meeting axes) and of the chain must agree within the same
tolerance at a few dozen random joint vectors, or there is no match, so a recognised solver's
solutions reach their targets on the chain to that tolerance.

Labels: the eight :data:`~baseplace.kernels.ik_spherical.LABELS_8`, with the meaning they have for
the built-in arms, stated on the chain's own axis directions ``u_i`` (a joint's positive turn):
``front`` when the wrist (where axes 5 and 6 meet on a UR, the wrist centre on a Puma) lies ahead
along ``u1 x u2``; elbow ``up`` when the elbow lies above the shoulder–wrist line along ``u1``,
seen along ``u2``; ``noflip`` when ``(w x u6) . u5 >= 0``, with ``w = u2`` on a UR (joint 4's axis
run with joint 2's) and ``w = u4`` on a Puma, which is ``sin q5 >= 0`` in the built-ins'
coordinates. Joints 3 (and 4 on a UR) running opposite to joint 2 are turned round internally
(``sign``), which changes no label. So a URDF of a built-in arm with the maker's joint directions
gets the built-in's labels.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import REVOLUTE, Chain, FloatArray
from ..kernels.ik_geometry import fit_standard_dh, joint_lines, standard_dh
from ..kernels.ik_spherical import LABELS_8
from ..kernels.kinematics import forward_kinematics
from ..kernels.spatial import homogeneous, rigid_inverse, wrap_angle
from .ik_closed import (
    TOOL_DOWN,
    URIK,
    ClosedFormPoses,
    SphericalWristIK,
    check_joints,
    finish,
    flange_poses,
)

#: |sin| (parallel) or |cos| (perpendicular) of the angle between two axes, and common normals
#: relative to the arm's size, below which the geometry counts as exact (see the module docstring).
GEOMETRY_TOLERANCE = 1e-9
#: Random joint vectors at which a candidate DH model must reproduce the chain's kinematics.
N_VERIFY = 48

ClosedForm = URIK | SphericalWristIK


@dataclass(frozen=True)
class _Geometry:
    """A closed form's DH pattern.

    ``alpha`` are the twists; ``meeting`` the links (zero-based) whose length ``a`` must vanish
    and ``flat`` those whose offset ``d`` must; ``long`` gives, from ``(d, a)``, the lengths that
    must not (the closed form divides by them); ``flange_on_body`` puts DH frame 6 at the last
    body's origin (else at the wrist centre); ``build`` makes the solver from ``(d, a)``.
    """

    name: str
    alpha: tuple[float, ...]
    meeting: tuple[int, ...]
    flat: tuple[int, ...]
    long: Callable[[FloatArray, FloatArray], tuple[float, ...]]
    flange_on_body: bool
    build: Callable[[FloatArray, FloatArray], ClosedForm]


def _ur(d: FloatArray, a: FloatArray) -> ClosedForm:
    d1, a2, a3, d4, d5, d6 = (float(v) for v in (d[0], a[1], a[2], d[3], d[4], d[5]))
    return URIK(d1=d1, a2=a2, a3=a3, d4=d4, d5=d5, d6=d6)


def _puma(d: FloatArray, a: FloatArray) -> ClosedForm:
    return SphericalWristIK(d1=float(d[0]), a2=float(a[1]), a3=float(a[2]), d3=float(d[2]), d4=float(d[3]))


_HALF = np.pi / 2
GEOMETRIES = (
    # upper arm and forearm (the elbow's cosine divides by a2 a3)
    _Geometry(
        "ur", (_HALF, 0.0, 0.0, _HALF, -_HALF, 0.0), (0, 3, 4), (), lambda d, a: (a[1], a[2]), True, _ur
    ),
    # upper arm and the elbow-to-wrist-centre distance
    _Geometry(
        "puma",
        (_HALF, 0.0, -_HALF, _HALF, -_HALF, 0.0),
        (0, 3, 4),
        (4,),
        lambda d, a: (a[1], float(np.hypot(a[2], d[3]))),
        False,
        _puma,
    ),
)


@dataclass(frozen=True, eq=False)
class RecognisedIK(ClosedFormPoses):
    """A built-in closed form serving a chain written in other frames.

    The chain's last body pose at kinematic angles ``theta = q + joint_offset`` is
    ``base . DH(sign * theta + zero) . flange``, with ``DH`` the closed form's standard-DH model.
    All of it is fixed to the bodies, so the tool, payload and joint offsets are read from the
    chain given to :meth:`solve`; its joint placements must be those recognised.

    Attributes
    ----------
    closed_form : URIK or SphericalWristIK
        The closed form, with the fitted DH lengths [m].
    geometry : str
        ``"ur"`` or ``"puma"``.
    base : ndarray, shape (4, 4)
        DH frame 0 in the chain's base frame.
    flange : ndarray, shape (4, 4)
        The chain's last body frame in DH frame 6.
    sign, zero : ndarray, shape (6,)
        DH angle ``x = sign * theta + zero`` [rad].
    placements : ndarray, shape (6, 4, 4)
        The chain's joint placements the solver was recognised on.
    point_rotation : 3x3 nested tuple
        Tool orientation for point targets, in the chain's base frame.
    """

    closed_form: ClosedForm
    geometry: str
    base: FloatArray
    flange: FloatArray
    sign: FloatArray
    zero: FloatArray
    placements: FloatArray
    point_rotation: tuple[tuple[float, ...], ...] = TOOL_DOWN
    labels: tuple[str, ...] = LABELS_8
    inverse_base: FloatArray = field(init=False, repr=False)
    inverse_flange: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "inverse_base", rigid_inverse(self.base))
        object.__setattr__(self, "inverse_flange", rigid_inverse(self.flange))

    def solve(
        self, chain: Chain, targets: FloatArray, near: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        """Eight labelled solutions (..., 8, 6) and reason codes (..., 8); ``near`` is ignored."""
        check_joints(chain)
        if not np.array_equal(_placements(chain), self.placements):
            raise ValueError("RecognisedIK: the chain's joint placements are not those it was recognised on")
        flange = flange_poses(chain, np.asarray(targets, dtype=float), self.point_rotation)
        x, ok, delicate = self.closed_form.solve_flange(self.inverse_base @ flange @ self.inverse_flange)
        # theta = sign * (x - zero) and q = theta - joint_offset, in one pass over the solutions
        q = wrap_angle(x * self.sign - (self.sign * self.zero + chain.joint_offset))
        return finish(chain, flange, q, ok, delicate)


def _placements(chain: Chain) -> FloatArray:
    return homogeneous(chain.joint_rotation, chain.joint_translation)


def arm_size(chain: Chain) -> float:
    """The length scale [m] of the tolerances: the summed lengths of the joint placements."""
    return max(float(np.linalg.norm(chain.joint_translation, axis=-1).sum()), 1e-3)


def recognise_closed_form(chain: Chain, tolerance: float = GEOMETRY_TOLERANCE) -> RecognisedIK | None:
    """The closed-form solver for ``chain``'s geometry, or None if it has none here.

    Parameters
    ----------
    chain : Chain
        Any chain; only six revolute joints can match.
    tolerance : float
        Angles [rad] and lengths relative to :func:`arm_size` within which the axes must have the
        closed form's geometry, and the verified forward kinematics must agree.

    Returns
    -------
    RecognisedIK or None
        A solver whose DH model reproduces the chain's kinematics (checked at :data:`N_VERIFY`
        random joint vectors), or None.
    """
    if chain.n_joints != 6 or np.any(chain.joint_type != REVOLUTE):
        return None
    lines = joint_lines(chain)
    size = arm_size(chain)
    for geometry in GEOMETRIES:
        solver = _match(chain, lines.direction, lines.point, lines.last_body, geometry, tolerance, size)
        if solver is not None:
            return solver
    return None


def _match(
    chain: Chain,
    direction: FloatArray,
    point: FloatArray,
    last_body: FloatArray,
    geometry: _Geometry,
    tolerance: float,
    size: float,
) -> RecognisedIK | None:
    # turn an axis round only to make a parallel pair run the same way (alpha = 0, not pi)
    sign = np.ones(6)
    for i in range(1, 6):
        if geometry.alpha[i - 1] == 0.0 and direction[i] @ direction[i - 1] * sign[i - 1] < 0:
            sign[i] = -1.0
    length_tol = tolerance * size
    fit = fit_standard_dh(
        sign[:, None] * direction,
        point,
        geometry.alpha,
        last_body[:3, 3] if geometry.flange_on_body else None,
        angle_tol=tolerance,
        length_tol=length_tol,
    )
    if fit is None:
        return None
    if np.any(np.abs(fit.a[list(geometry.meeting)]) > length_tol):
        return None
    if np.any(np.abs(fit.d[list(geometry.flat)]) > length_tol):
        return None
    d, a = fit.d.copy(), fit.a.copy()
    a[list(geometry.meeting)] = 0.0
    d[list(geometry.flat)] = 0.0
    if np.any(np.abs(geometry.long(d, a)) <= length_tol):
        return None
    alpha = np.array(geometry.alpha)
    # the last body in DH frame 6 of the ideal model, at the configuration the lines were read at
    flange = rigid_inverse(fit.base @ standard_dh(fit.theta, d, a, alpha)) @ last_body
    # verify on the ideal model, which is what the closed form solves exactly
    theta = np.random.default_rng(0).uniform(-np.pi, np.pi, (N_VERIFY, 6))
    expected = forward_kinematics(chain, theta - chain.joint_offset).frames[:, -1]
    model = fit.base @ standard_dh(sign * theta + fit.theta, d, a, alpha) @ flange
    error = np.abs(model - expected)
    if error[:, :3, :3].max() > tolerance or error[:, :3, 3].max() > length_tol:
        return None
    return RecognisedIK(
        closed_form=geometry.build(d, a),
        geometry=geometry.name,
        base=fit.base,
        flange=flange,
        sign=sign,
        zero=fit.theta,
        placements=_placements(chain),
    )
