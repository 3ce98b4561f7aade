"""The robot model: a chain plus names, limits and the defaults a task starts from."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kernels import bounds
from ..kernels.chain import REVOLUTE, Chain, FloatArray, replace_arrays
from ..kernels.dynamics import inverse_dynamics
from ..kernels.kinematics import Kinematics, forward_kinematics
from ..kernels.reasons import Reason
from .collision import DEFAULT_LINK_RADIUS_M, Capsules, skeleton
from .drawing import BodyMeshes
from .ik import IKSolver, fit_position_limits, is_pose
from .ik_held_wrist import recognise_held_wrist
from .ik_numeric import NumericIK
from .ik_recognise import recognise_closed_form


@dataclass(frozen=True)
class IKResult:
    """Inverse kinematics of a batch of targets on every configuration.

    Attributes
    ----------
    q : ndarray, shape (..., k, n)
        Joint positions per configuration [rad or m]; NaN where there is none.
    reason : ndarray of int, shape (..., k)
        :class:`~baseplace.kernels.reasons.Reason` codes; 0 where the solution is feasible.
    labels : tuple of str, length k
        Configuration names, e.g. ``("front-up", "front-down", "back-up", "back-down")``.
    """

    q: FloatArray
    reason: NDArray[np.int64]
    labels: tuple[str, ...]

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Shape (..., k)."""
        return np.asarray(self.reason == Reason.FEASIBLE, dtype=np.bool_)


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A serial robot arm, in SI units and radians.

    Attributes
    ----------
    name : str
    chain : Chain
        Kinematic and inertial description in canonical form.
    joint_names : tuple of str
    position_limits : ndarray, shape (n, 2)
        ``[low, high]`` per joint [rad or m]; ``(-inf, inf)`` for an unlimited joint.
    velocity_limits : ndarray, shape (n,)
        Rated joint speeds [rad/s or m/s]; ``inf`` when not rated.
    torque_limits : ndarray, shape (n,)
        Rated joint torques [N m or N]; ``inf`` when not rated.
    energy_joints : tuple of int
        Zero-based joints whose work enters energy and index-ed by default.
    critic_joint : int
        Zero-based joint whose peak torque enters PACS-T by default.
    ik : IKSolver
        Inverse-kinematics solver; by default the built-ins' closed form when the chain's
        geometry has one (:func:`~baseplace.model.ik_recognise.recognise_closed_form`), a
        seven-joint arm's closed form swept along joint 7 where it has one
        (:mod:`baseplace.model.ik_held_wrist`), else
        :class:`~baseplace.model.ik_numeric.NumericIK` inside ``position_limits``.
    source : str
        Where the parameters come from.
    collision : Capsules
        Collision geometry; when not given, the chain's skeleton of
        :data:`~baseplace.model.collision.DEFAULT_LINK_RADIUS_M` capsules.
    drawing : BodyMeshes or None
        Surfaces of the bodies for drawing (a URDF's collision elements); None: draw the capsules.
    """

    name: str
    chain: Chain
    joint_names: tuple[str, ...] = ()
    position_limits: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    velocity_limits: FloatArray = field(default_factory=lambda: np.zeros(0))
    torque_limits: FloatArray = field(default_factory=lambda: np.zeros(0))
    energy_joints: tuple[int, ...] = ()
    critic_joint: int = 1
    ik: IKSolver = cast(IKSolver, None)  # None: found from the chain (see __post_init__)
    source: str = ""
    collision: Capsules = cast(Capsules, None)  # None: the chain's skeleton (see __post_init__)
    drawing: BodyMeshes | None = None

    def __post_init__(self) -> None:
        n = self.chain.n_joints
        if not self.joint_names:
            object.__setattr__(self, "joint_names", tuple(f"joint{i + 1}" for i in range(n)))
        defaults = {
            "position_limits": np.tile([-np.inf, np.inf], (n, 1)),
            "velocity_limits": np.full(n, np.inf),
            "torque_limits": np.full(n, np.inf),
        }
        for name, default in defaults.items():
            value = np.array(getattr(self, name), dtype=float)
            if value.size == 0:
                value = default
            if value.shape != default.shape:
                raise ValueError(f"{self.name}: {name} must have shape {default.shape}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if len(self.joint_names) != n:
            raise ValueError(f"{self.name}: {len(self.joint_names)} joint names for {n} joints")
        if not self.energy_joints:
            object.__setattr__(self, "energy_joints", tuple(range(n)))
        for j in (*self.energy_joints, self.critic_joint):
            if not 0 <= j < n:
                raise ValueError(f"{self.name}: joint index {j} outside 0..{n - 1}")
        if np.any(self.position_limits[:, 0] > self.position_limits[:, 1]):
            raise ValueError(f"{self.name}: a position limit has low > high")
        finite = self.position_limits[np.isfinite(self.position_limits)]
        if np.isnan(self.position_limits).any() or np.any(np.abs(finite) > bounds.POSITION_LIMIT):
            raise ValueError(
                f"{self.name}: position limits must be within +-{bounds.POSITION_LIMIT:g} (rad or m) "
                "or infinite"
            )
        for what, ratings, unit in (
            ("velocity_limits", self.velocity_limits, "rad/s or m/s"),
            ("torque_limits", self.torque_limits, "N m or N"),
        ):
            for j, value in enumerate(ratings):
                bounds.rating(value, f"{self.name}: {what}[{j}]", unit)
        if self.collision is None:
            names = ("base", *(f"link{i + 1}" for i in range(n)))
            source = f"capsules of {DEFAULT_LINK_RADIUS_M} m along the links (no geometry stated)"
            object.__setattr__(self, "collision", skeleton(self.chain, DEFAULT_LINK_RADIUS_M, names, source))
        if len(self.collision.body_names) != n + 1:
            raise ValueError(
                f"{self.name}: collision geometry names {len(self.collision.body_names)} bodies, not {n + 1}"
            )
        if self.ik is None:  # a closed form if the geometry has one (swept on 7 joints), else numeric
            solver = (
                recognise_closed_form(self.chain)
                or recognise_held_wrist(self.chain, self.position_limits)
                or NumericIK.for_chain(self.chain, self.position_limits)
            )
            object.__setattr__(self, "ik", solver)

    @property
    def n_joints(self) -> int:
        return self.chain.n_joints

    @cached_property
    def revolute(self) -> NDArray[np.bool_]:
        """Which joints are revolute, shape (n,); read-only (kept: every evaluation asks)."""
        return _read_only(np.asarray(self.chain.joint_type == REVOLUTE, dtype=np.bool_))

    @cached_property
    def unlimited(self) -> NDArray[np.bool_]:
        """Revolute joints without a position range: they move the short way, shape (n,);
        read-only."""
        limited = np.all(np.isfinite(self.position_limits), axis=-1)
        return _read_only(np.asarray(self.revolute & ~limited, dtype=np.bool_))

    def with_payload(self, mass_kg: float) -> RobotModel:
        """The same robot carrying a point mass at the tool point [kg]."""
        return replace(self, chain=self.chain.with_payload(mass_kg))

    def with_tool(self, rotation: ArrayLike, translation: ArrayLike) -> RobotModel:
        """The same robot with a tool mounted on its current tool frame (usually the flange).

        Parameters
        ----------
        rotation : array-like, shape (3, 3)
            The new tool frame's orientation in the current tool frame.
        translation : array-like, shape (3,)
            The tool centre point in the current tool frame [m].
        """
        if not self.ik.accepts_poses:
            raise ValueError(f"{self.name} places its wrist centre and takes no tool offset")
        r = np.asarray(rotation, dtype=float)
        p = np.asarray(translation, dtype=float)
        chain = replace_arrays(
            self.chain,
            tool_rotation=self.chain.tool_rotation @ r,
            tool_translation=self.chain.tool_translation + self.chain.tool_rotation @ p,
        )
        return replace(self, chain=chain)

    def forward_kinematics(self, q: ArrayLike) -> Kinematics:
        """Poses of every body and of the tool for joint positions ``q`` of shape (..., n).

        Returns a :class:`~baseplace.kernels.kinematics.Kinematics` with ``frames`` of shape
        (..., n, 4, 4), ``tool`` of shape (..., 4, 4) and ``tool_point`` of shape (..., 3), in the
        robot's base frame.
        """
        return forward_kinematics(self.chain, q)

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
        """Joint torques [N m] of shape (..., n) for positions, rates and accelerations (..., n)."""
        return inverse_dynamics(self.chain, q, qd, qdd)

    def inverse_kinematics(
        self,
        targets: ArrayLike,
        configuration: str | None = None,
        near: ArrayLike | None = None,
    ) -> IKResult:
        """Joint positions that put the tool at ``targets``, on every configuration.

        Parameters
        ----------
        targets : array-like, shape (..., 3) or (..., 4, 4)
            Tool points [m] or tool poses in the base frame.
        configuration : str, optional
            Keep only this configuration (one of the robot's labels).
        near : array-like, shape (..., k, n), optional
            Previous solutions to continue from (numeric solvers only).

        Returns
        -------
        IKResult
            Unreachable targets and solutions outside a joint's range are marked by reason, with
            NaN joint values for unreachable ones.
        """
        target = np.asarray(targets, dtype=float)
        batch = target.shape[:-2] if is_pose(target) else target.shape[:-1]
        finite = np.all(np.isfinite(target), axis=(-2, -1) if is_pose(target) else -1)
        target = np.where(finite.reshape(*batch, *([1] * (target.ndim - len(batch)))), target, 0.0)
        labels = tuple(self.ik.labels)
        if configuration is not None and configuration not in labels:
            raise ValueError(
                f"{self.name}: unknown configuration {configuration!r}; choose from {', '.join(labels)}"
            )
        previous = None if near is None else np.asarray(near, dtype=float)
        if previous is not None and configuration is not None and previous.shape[-2] == 1:
            # near holds the kept configuration only: the solver continues every configuration
            full = np.full((*previous.shape[:-2], len(labels), previous.shape[-1]), np.nan)
            full[..., labels.index(configuration), :] = previous[..., 0, :]
            previous = full
        q, reason = self.ik.solve(self.chain, target, previous)
        q, within = fit_position_limits(q, self.position_limits, self.revolute)
        # the codes as plain ints: numpy compares an array with an IntEnum member several times
        # slower than with an int, which a search's batch of a few bases notices
        feasible, not_finite = int(Reason.FEASIBLE), int(Reason.NOT_FINITE)
        reason = np.where((reason == feasible) & ~within, int(Reason.POSITION_LIMIT), reason)
        reason = np.where(finite[..., None], reason, not_finite)
        # no joint values to show for these (np.isin costs more than the comparisons here)
        no_solution = (
            (reason == int(Reason.UNREACHABLE))
            | (reason == int(Reason.NO_IK_SOLUTION))
            | (reason == not_finite)
        )
        q = np.where(no_solution[..., None], np.nan, q)
        if configuration is not None:
            k = labels.index(configuration)
            q, reason, labels = q[..., k : k + 1, :], reason[..., k : k + 1], (configuration,)
        return IKResult(q=q, reason=reason.astype(np.int64), labels=labels)


def _read_only(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
