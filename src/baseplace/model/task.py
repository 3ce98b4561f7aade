"""What the robot has to do: point-to-point moves, and the criterion a placement is judged by."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kernels import bounds
from ..kernels.costs import COST_FIGURE, PACS_T_FIGURE, pacs_t_cost
from .cell import Cell

PROFILES = ("cubic", "quintic", "trapezoidal")
CRITERIA = tuple(COST_FIGURE)  # "index-ed", "energy", "pacs-t", "absolute-work", "peak-torque"
ENERGY_MODES = ("signed", "absolute")


def _target(value: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.array(value, dtype=float)
    if arr.shape not in ((3,), (4, 4)):
        raise ValueError(f"{what}: expected a point (3,) or a pose (4, 4), got shape {arr.shape}")
    bounds.lengths_m(arr if arr.shape == (3,) else arr[:3, 3], what)
    if arr.shape == (4, 4) and not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: values must be finite")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False, init=False)
class Move:
    """One rest-to-rest point-to-point move of the tool, in world coordinates.

    Attributes
    ----------
    start, goal : ndarray, shape (3,) or (4, 4)
        Tool point [m] or full tool pose in the world frame.
    duration_s : float
        Time the move takes [s], within :data:`~baseplace.kernels.bounds.DURATION_S`.
    payload_kg : float or None
        Mass carried during this move [kg]; the task's payload when None (e.g. 0 on the way back
        from a place).

    Raises
    ------
    ValueError
        For a value outside the bounds of :mod:`baseplace.kernels.bounds` (points within 1 km of
        the origin, durations 1 ms to 1e5 s, masses up to 1e5 kg).
    """

    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    duration_s: float
    payload_kg: float | None

    def __init__(
        self, start: ArrayLike, goal: ArrayLike, duration_s: float = 1.0, payload_kg: float | None = None
    ) -> None:
        object.__setattr__(self, "start", _target(start, "move start"))
        object.__setattr__(self, "goal", _target(goal, "move goal"))
        object.__setattr__(self, "duration_s", bounds.duration_s(duration_s, "move duration"))
        if payload_kg is not None:
            payload_kg = bounds.mass_kg(payload_kg, "move payload")
        object.__setattr__(self, "payload_kg", payload_kg)
        if self.start.shape != self.goal.shape:
            raise ValueError("move start and goal must both be points or both be poses")

    @property
    def is_pose(self) -> bool:
        return self.start.shape == (4, 4)


@dataclass(frozen=True)
class Task:
    """A cycle of moves under one trajectory profile, with an optional payload.

    Attributes
    ----------
    moves : tuple of Move
        Executed in order; the cycle's energy is the sum of the moves'.
    profile : {"cubic", "quintic", "trapezoidal"}
        Joint-space profile of every move (rest to rest).
    payload_kg : float
        Point mass carried at the tool point during every move that gives none of its own [kg].
    configuration : str
        ``"auto"`` (cheapest feasible by the active criterion) or a configuration label kept for
        the whole cycle.
    cell : Cell, optional
        Obstacles, floor and keep-out zones; None: the arm alone (not even checked against
        itself).
    """

    moves: tuple[Move, ...]
    profile: str = "cubic"
    payload_kg: float = 0.0
    configuration: str = "auto"
    cell: Cell | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "moves", tuple(self.moves))
        if not self.moves:
            raise ValueError("a task needs at least one move")
        if len({m.is_pose for m in self.moves}) > 1:
            raise ValueError("moves must all give points or all give poses")
        if self.profile not in PROFILES:
            raise ValueError(f"profile must be one of {', '.join(PROFILES)}, got {self.profile!r}")
        object.__setattr__(self, "payload_kg", bounds.mass_kg(self.payload_kg, "payload"))


@dataclass(frozen=True)
class Criterion:
    """How a placement is scored; lower is better.

    Attributes
    ----------
    kind : str
        ``"index-ed"`` (the norm of the energy-joint energies, PACS), ``"energy"`` (their sum,
        Eq. 5), ``"pacs-t"`` (energy times peak critic torque to the power ``gamma``),
        ``"absolute-work"`` (the energy with ``energy="absolute"``) or ``"peak-torque"`` (peak
        absolute torque of the critic joint).
    gamma : float
        PACS-T exponent.
    energy : {"signed", "absolute"}, optional
        Per-joint energy: the paper's |signed work| per move, or the work a drive without
        regeneration spends, the integral of |tau q'|. By default ``"absolute"`` for
        ``"absolute-work"`` (the only mode it accepts) and ``"signed"`` for every other kind.
    energy_joints : tuple of int, optional
        Zero-based joints that enter energy and index-ed; the robot's default when empty.
    critic_joint : int, optional
        Zero-based joint for PACS-T and peak-torque; the robot's default when None.

    Raises
    ------
    ValueError
        For an unknown kind or energy mode, a gamma outside +-10, or ``"absolute-work"`` with
        ``energy="signed"``.
    """

    kind: str = "index-ed"
    gamma: float = 1.0
    energy: str | None = None
    energy_joints: tuple[int, ...] = field(default_factory=tuple)
    critic_joint: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in CRITERIA:
            raise ValueError(f"criterion must be one of {', '.join(CRITERIA)}, got {self.kind!r}")
        if self.energy is None:
            object.__setattr__(self, "energy", "absolute" if self.kind == "absolute-work" else "signed")
        if self.energy not in ENERGY_MODES:
            raise ValueError(f"energy must be 'signed' or 'absolute', got {self.energy!r}")
        if self.kind == "absolute-work" and self.energy != "absolute":
            raise ValueError("absolute-work counts the absolute work: it cannot take energy='signed'")
        object.__setattr__(self, "gamma", bounds.gamma(self.gamma))
        object.__setattr__(self, "energy_joints", tuple(int(j) for j in self.energy_joints))

    @property
    def label(self) -> str:
        if self.kind == "pacs-t":
            return f"PACS-T (gamma={self.gamma:g})"
        return self.kind

    @property
    def unit(self) -> str:
        """The cost's unit, e.g. ``"J"`` or ``"J (N m)^2"``."""
        if self.kind == "peak-torque":
            return "N m"
        if self.kind == "pacs-t" and self.gamma != 0:
            return f"J (N m)^{self.gamma:g}"
        return "J"

    def with_kind(self, kind: str, gamma: float | None = None) -> Criterion:
        """The same joints and energy mode under another kind (and gamma).

        Moving to ``"absolute-work"`` switches the energy to absolute; moving away from it keeps
        the absolute energy (an index-ed of absolute work).
        """
        energy = "absolute" if kind == "absolute-work" else self.energy
        return replace(self, kind=kind, energy=energy, gamma=self.gamma if gamma is None else float(gamma))

    def cost(
        self, index_ed: ArrayLike, energy_j: ArrayLike, critic_torque_nm: ArrayLike
    ) -> NDArray[np.float64]:
        """This criterion's cost from the criteria of an evaluation: the one formula for every caller.

        Parameters
        ----------
        index_ed, energy_j : array-like, shape (...)
            Index-ed and energy E_t [J] under this criterion's energy mode and joints (for
            ``"absolute-work"`` the energy is the absolute work).
        critic_torque_nm : array-like, shape (...)
            Peak |torque| of the critic joint [N m].

        Returns
        -------
        cost : ndarray, shape (...)
            Index-ed, E_t, the PACS-T cost or the critic torque; NaN where an input is NaN.
        """
        figure = COST_FIGURE[self.kind]
        if figure != PACS_T_FIGURE:
            return np.asarray((index_ed, energy_j, critic_torque_nm)[figure], dtype=float)
        with np.errstate(invalid="ignore", over="ignore"):
            return pacs_t_cost(energy_j, critic_torque_nm, self.gamma)
