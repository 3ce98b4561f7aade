"""The batched evaluator: every criterion of a task at many candidate base placements at once.

A base placement is ``(x, y, z)`` [m], optionally with a yaw about the vertical axis [rad]. The base
frame's z stays the world's z, so gravity is the same for every placement and only the task points
move in the robot's frame. There is no Python loop over bases: each chunk of bases goes through
the compiled inverse kinematics, then one compiled call for the whole cycle (every move's joint
path, inverse dynamics and criteria, the rated limits and the configuration choice), with the
cell's check of the cycle before the choice when there is a cell.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .cell_check import CellCheck
from .evaluation import Evaluation
from .kernels.chain import FloatArray
from .kernels.choice import choose_configurations, most_basic_failures
from .kernels.compiled import map_on_threads
from .kernels.criteria import piece_times
from .kernels.cycle import CycleArrays, cycle_arrays, cycle_criteria
from .kernels.quadrature import ChebyshevRule, chebyshev_rule
from .kernels.reasons import Reason
from .kernels.scores import Scoring, scoring
from .kernels.spatial import in_base_frames, wrap_angle
from .kernels.symmetry import turns_about_base_vertical, yaw_sources
from .kernels.trajectories import QUADRATURE_NODES, breakpoints, path_samples, peak_rate_factor
from .kernels.turns import first_joint_outside
from .model.ik import carry_turns
from .model.robot import RobotModel
from .model.task import Criterion, Task

#: The size of a chunk of bases, in samples of one move (bases x configurations x quadrature
#: nodes): 2,048 bases of the paper's arm (4 configurations, 33 nodes of a cubic). A chunk is what
#: one thread takes at a time and what the yaw symmetry shares dynamics within; the compiled cycle
#: kernel holds no trajectory of it, only each element's own samples, so its arrays are the joint
#: ends (N, k, 2M, n) and, for a full evaluation (not a search's costs), the moves' works
#: (N, M, k, n).
CHUNK_SAMPLES = 270_336


# the codes as plain ints in the batched code: numpy compares an array with an IntEnum member
# five times slower than with an int, which a small batch (a PACS step) notices
_POSITION_LIMIT, _VELOCITY_LIMIT, _TORQUE_LIMIT, _FOOTPRINT, _COLLISION = (
    int(code)
    for code in (
        Reason.POSITION_LIMIT,
        Reason.VELOCITY_LIMIT,
        Reason.TORQUE_LIMIT,
        Reason.FOOTPRINT,
        Reason.COLLISION,
    )
)


def configurations(robot: RobotModel, task: Task) -> tuple[str, ...]:
    """The IK configurations a task is evaluated on: all of the robot's for ``auto``, else one."""
    return tuple(robot.ik.labels) if task.configuration == "auto" else (task.configuration,)


def chunk_bases(robot: RobotModel, task: Task) -> int:
    """Bases per chunk of the evaluator: as many as hold :data:`CHUNK_SAMPLES` samples of a move.

    The one chunk policy: a pass over many bases (a sweep, a Dask task) goes in whole chunks of
    this size, so that every base is evaluated beside the same others and gives the same bits.
    It counts every configuration of the robot, whichever the task keeps: the passes of one
    configuration each (the cost maps) then chunk as the ``auto`` pass does.
    """
    per_base = len(robot.ik.labels) * QUADRATURE_NODES[task.profile] * (len(breakpoints(task.profile)) - 1)
    return max(1, CHUNK_SAMPLES // per_base)


def evaluate(
    robot: RobotModel,
    task: Task,
    bases: ArrayLike,
    criterion: Criterion | None = None,
    *,
    n_nodes: int | None = None,
    chunk_size: int | None = None,
) -> Evaluation:
    """Evaluate a task at many base placements.

    Parameters
    ----------
    robot : RobotModel
    task : Task
        Moves in world coordinates; each move's payload is added to the robot for that move.
    bases : array-like, shape (N, 3) or (N, 4)
        Base positions ``x, y, z`` [m], optionally with ``yaw`` [rad].
    criterion : Criterion, optional
        Index-ed by default.
    n_nodes : int, optional
        Chebyshev–Lobatto nodes per smooth piece of each move; by default
        :data:`~baseplace.kernels.trajectories.QUADRATURE_NODES` for the task's profile.
    chunk_size : int, optional
        Bases evaluated together; memory grows linearly with it. By default
        :func:`chunk_bases`.

    Returns
    -------
    Evaluation
    """
    return _prepare(robot, task, criterion, n_nodes).evaluate(bases, chunk_size)


def make_objective(
    robot: RobotModel,
    task: Task,
    criterion: Criterion | None = None,
    *,
    n_nodes: int | None = None,
    chunk_size: int | None = None,
) -> Callable[[FloatArray], FloatArray]:
    """A batched cost function ``bases (N, d) -> cost (N,)`` for the search strategies.

    What does not depend on the bases (the payload of every move, the quadrature rule) is
    prepared once, not at every call: a search calls it with a few bases at a time.
    """
    setup = _prepare(robot, task, criterion, n_nodes)

    def objective(bases: FloatArray) -> FloatArray:
        return setup.costs(bases, chunk_size)

    return objective


def _prepare(robot: RobotModel, task: Task, criterion: Criterion | None, n_nodes: int | None) -> _Setup:
    criterion = criterion or Criterion()
    energy_joints = criterion.energy_joints or robot.energy_joints
    critic = robot.critic_joint if criterion.critic_joint is None else criterion.critic_joint
    for j in (*energy_joints, critic):
        if not 0 <= j < robot.n_joints:
            raise ValueError(f"criterion: joint {j + 1} does not exist on {robot.name}")
    rule = chebyshev_rule(n_nodes or QUADRATURE_NODES[task.profile])
    return _Setup(robot, task, criterion, tuple(energy_joints), critic, rule)


@dataclass(frozen=True, eq=False)
class _Setup:
    robot: RobotModel
    task: Task
    criterion: Criterion
    energy_joints: tuple[int, ...]
    critic_joint: int
    rule: ChebyshevRule

    @property
    def labels(self) -> tuple[str, ...]:
        return configurations(self.robot, self.task)

    @cached_property
    def durations_s(self) -> FloatArray:
        """Each move's duration (M,) [s]."""
        return np.array([m.duration_s for m in self.task.moves])

    @cached_property
    def targets(self) -> FloatArray:
        """Every move's start and goal in the world, in cycle order: (2M, 3) points or (2M, 4, 4)
        poses."""
        return np.stack([p for m in self.task.moves for p in (m.start, m.goal)])

    @cached_property
    def any_unlimited(self) -> bool:
        return bool(self.robot.unlimited.any())

    @cached_property
    def cycle(self) -> CycleArrays:
        """Each move's duration, path samples and payload, as the cycle kernel takes them."""
        task = self.task
        profile = task.profile
        durations = sorted({m.duration_s for m in task.moves})
        paths = []
        for duration_s in durations:
            cuts = breakpoints(profile) * duration_s
            samples = path_samples(profile, duration_s, piece_times(cuts, self.rule))
            paths.append((samples.s, samples.rate, samples.acceleration, np.diff(cuts)))
        payloads = [task.payload_kg if m.payload_kg is None else m.payload_kg for m in task.moves]
        distinct = sorted(set(payloads))
        path_of = {d: i for i, d in enumerate(durations)}
        chain_of = {p: i for i, p in enumerate(distinct)}
        return cycle_arrays(
            self.durations_s,
            paths,
            [path_of[m.duration_s] for m in task.moves],
            [self.robot.with_payload(p).chain for p in distinct],
            [chain_of[p] for p in payloads],
            peak_rate_factor(profile),
        )

    @cached_property
    def scoring(self) -> Scoring:
        """How the cycle kernel scores a configuration: this criterion on this robot."""
        robot, criterion = self.robot, self.criterion
        return scoring(
            self.energy_joints,
            self.critic_joint,
            criterion.kind,
            criterion.gamma,
            robot.velocity_limits,
            robot.torque_limits,
        )

    @cached_property
    def cell_check(self) -> CellCheck | None:
        if self.task.cell is None:
            return None
        return CellCheck(self.robot, self.task.cell, self.task.profile, self.durations_s)

    @property
    def geometry_names(self) -> tuple[str, ...]:
        return () if self.cell_check is None else self.cell_check.names

    @cached_property
    def yaw_symmetric(self) -> bool:
        return turns_about_base_vertical(self.robot.chain)

    @cached_property
    def closed_cycle(self) -> bool:
        """The cycle ends where it starts (so a limited joint ends on the turn it started on)."""
        return bool(np.allclose(self.task.moves[-1].goal, self.task.moves[0].start, rtol=0, atol=1e-12))

    def _chunks(self, bases: ArrayLike, chunk_size: int | None) -> tuple[FloatArray, list[FloatArray]]:
        base_arr = np.asarray(bases, dtype=float)
        if base_arr.ndim != 2 or base_arr.shape[1] not in (3, 4):
            raise ValueError(f"bases: expected shape (N, 3) or (N, 4), got {base_arr.shape}")
        step = max(chunk_bases(self.robot, self.task) if chunk_size is None else chunk_size, 1)
        return base_arr, [base_arr[i : i + step] for i in range(0, max(len(base_arr), 1), step)]

    def costs(self, bases: ArrayLike, chunk_size: int | None = None) -> FloatArray:
        """The cost alone (N,) of bases (N, 3 | 4), as in :meth:`evaluate`: what a search asks for,
        without the other arrays of every base."""
        _, chunks = self._chunks(bases, chunk_size)
        return np.concatenate(map_on_threads(lambda chunk: self.chunk(chunk, cost_only=True)["cost"], chunks))

    def evaluate(self, bases: ArrayLike, chunk_size: int | None = None) -> Evaluation:
        """:func:`evaluate` of bases (N, 3 | 4), chunk by chunk."""
        base_arr, chunks = self._chunks(bases, chunk_size)
        parts = map_on_threads(self.chunk, chunks)  # a chunk per thread, each on serial kernels
        fields = {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}
        return Evaluation(
            bases=base_arr,
            criterion=self.criterion,
            labels=self.labels,
            energy_joints=self.energy_joints,
            critic_joint=self.critic_joint,
            geometry_names=self.geometry_names,
            **fields,
        )

    def chunk(self, bases: FloatArray, cost_only: bool = False) -> dict[str, np.ndarray]:
        """Every :class:`Evaluation` array for one chunk of bases (N, d), or (``cost_only``, what
        a search asks for) the cost alone: the same costs, without assembling the rest."""
        robot = self.robot
        n_bases = len(bases)
        ends, reason, range_joint = self._ik(bases)  # (N, k, 2M, n), (N, k), (N, k)
        check = self.cell_check
        pedestal = np.full(n_bases, -1) if check is None else check.pedestal(bases)
        on_zone = pedestal >= 0
        ends[on_zone] = np.nan  # no dynamics for a base that cannot stand there
        reason = np.where(on_zone[:, None], _FOOTPRINT, reason)
        q_start = ends[:, :, 0::2]  # (N, k, M, n), a view of the starts
        delta = ends[:, :, 1::2] - q_start
        if self.any_unlimited:
            delta = np.where(robot.unlimited, wrap_angle(delta), delta)  # unlimited joints: short way
            ends[:, :, 1::2] = q_start + delta

        # the dynamics of a base that differs from an earlier one of the chunk by its yaw alone
        # are that one's (exact symmetry): computed once, shared
        if self.yaw_symmetric:
            source = yaw_sources(bases, q_start, delta, robot.revolute)
        else:
            source = np.arange(n_bases)
        reason = np.ascontiguousarray(reason, dtype=np.int64)  # changed in place from here
        checks_cycle = check is not None and check.checks_cycle
        absolute_energy = self.criterion.energy == "absolute"
        # dynamics, criteria, rated limits and, unless the cell's check of the cycle comes first,
        # the configuration each base keeps
        choose = not checks_cycle
        keep_moves = not cost_only  # a search's step holds nothing the size of the cycle
        cycle = cycle_criteria(
            ends,
            self.cycle,
            self.rule.arrays,
            absolute_energy,
            source,
            self.scoring,
            reason,
            choose,
            keep_moves,
        )
        q_start, delta = np.swapaxes(q_start, 1, 2), np.swapaxes(delta, 1, 2)  # (N, M, k, n)
        masked = np.ascontiguousarray(cycle.figure("masked_cost"))
        speed_excess, torque_excess = cycle.figure("speed_excess"), cycle.figure("torque_excess")
        contacts = self._check_cycles(bases, q_start, delta, reason, masked, cost_only)
        if checks_cycle:  # the cheapest configuration free of contact
            choice, any_ok = _choose_configuration(masked, reason, speed_excess, torque_excess)
        else:
            choice, any_ok = cycle.choice, cycle.any_feasible
        rows = np.arange(n_bases)
        if cost_only:
            return {"cost": np.where(any_ok, masked[rows, choice], np.inf)}
        contacts["contact_with"] = np.where(on_zone[:, None], pedestal[:, None], contacts["contact_with"])

        move_work, joint_energy = cycle.move_work_j, cycle.joint_energy_j
        absolute, peak, peak_rate = cycle.absolute_work_j, cycle.peak_torque_nm, cycle.peak_rate
        speed_ratio = peak_rate / robot.velocity_limits
        torque_ratio = peak / robot.torque_limits
        base_reason = reason[rows, choice]
        limit_ratio = np.where(
            (base_reason == _VELOCITY_LIMIT)[:, None],
            speed_ratio[rows, choice],
            torque_ratio[rows, choice],
        )
        is_limit = (base_reason == _VELOCITY_LIMIT) | (base_reason == _TORQUE_LIMIT)
        limit_joint = np.where(is_limit, np.argmax(np.nan_to_num(limit_ratio, nan=-1), -1), -1)
        on_range = base_reason == _POSITION_LIMIT
        limit_joint = np.where(on_range, range_joint[rows, choice], limit_joint)
        bad = ~any_ok

        def nan_where_bad(a: np.ndarray) -> np.ndarray:
            a = a.astype(float, copy=True)
            a[bad] = np.nan
            return a

        out = {
            "cost": np.where(any_ok, masked[rows, choice], np.inf),
            "feasible": any_ok,
            "reason": base_reason.astype(np.int64),
            "limit_joint": limit_joint.astype(np.int64),
            "limit_ratio": np.where(is_limit, limit_ratio[rows, np.maximum(limit_joint, 0)], np.nan),
            "configuration": np.where(any_ok, choice, -1).astype(np.int64),
            "move_work_j": nan_where_bad(move_work[rows, :, choice]),
            "joint_energy_j": nan_where_bad(joint_energy[rows, choice]),
            "energy_j": nan_where_bad(cycle.figure("energy_j")[rows, choice]),
            "index_ed": nan_where_bad(cycle.figure("index_ed")[rows, choice]),
            "absolute_work_j": nan_where_bad(absolute[rows, choice][:, list(self.energy_joints)].sum(-1)),
            "peak_torque_nm": nan_where_bad(peak[rows, choice]),
            "peak_rate": nan_where_bad(peak_rate[rows, choice]),
            "critic_torque_nm": nan_where_bad(cycle.figure("critic_torque_nm")[rows, choice]),
            "pacs_t": nan_where_bad(cycle.figure("pacs_t")[rows, choice]),
            "q_start": nan_where_bad(q_start[rows, :, choice]),
            "q_goal": nan_where_bad(q_start[rows, :, choice] + delta[rows, :, choice]),
            **{name: values[rows, choice] for name, values in contacts.items()},
        }
        return out

    def _check_cycles(
        self,
        bases: FloatArray,
        q_start: FloatArray,
        delta: FloatArray,
        reason: NDArray[np.int64],
        masked: FloatArray,
        cost_only: bool = False,
    ) -> dict[str, np.ndarray]:
        """Check the cycles of the feasible configurations against the cell, cheapest first, until
        each base has one free of contact; a configuration in contact gets the collision reason
        and an infinite cost (``reason`` and ``masked``, (N, k), change in place). Returns the
        contact arrays of :class:`Evaluation` per configuration, (N, k) each (none for
        ``cost_only`` when there is no cycle to check: a search step does not read them)."""
        check = self.cell_check
        if cost_only and (check is None or not check.checks_cycle):
            return {}
        n_bases, k = masked.shape
        out: dict[str, np.ndarray] = {
            "clearance_m": np.full((n_bases, k), np.nan),
            "contact_link": np.full((n_bases, k), -1, dtype=np.int64),
            "contact_with": np.full((n_bases, k), -1, dtype=np.int64),
            "contact_move": np.full((n_bases, k), -1, dtype=np.int64),
            "contact_time_s": np.full((n_bases, k), np.nan),
            "clearance_at_least": np.zeros((n_bases, k), dtype=np.bool_),
        }
        if check is None or not check.checks_cycle:
            return out
        order = np.argsort(masked, axis=1, kind="stable")
        pending: NDArray[np.bool_] = np.asarray(np.isfinite(masked).any(axis=1))
        for rank in range(k):
            config = order[:, rank]
            todo = np.flatnonzero(pending & np.isfinite(masked[np.arange(n_bases), config]))
            if not len(todo):
                break
            c = config[todo]
            found = check.cycles(bases[todo], q_start[todo, :, c], delta[todo, :, c])
            for name, values in zip(
                out,
                (found.distance_m, found.link, found.other, found.move, found.time_s, found.at_least),
                strict=True,
            ):
                out[name][todo, c] = values
            reason[todo[found.hit], c[found.hit]] = _COLLISION
            masked[todo[found.hit], c[found.hit]] = np.inf
            pending[todo[~found.hit]] = False
        return out

    def _ik(self, bases: FloatArray) -> tuple[FloatArray, NDArray[np.int64], NDArray[np.int64]]:
        """Joint positions at every move's start and goal per configuration (N, k, 2M, n), a reason
        per configuration that covers the whole cycle (one configuration for all its points), and
        the first joint out of its range per configuration (-1 if none), both (N, k)."""
        robot, task = self.robot, self.task
        local = in_base_frames(self.targets, bases)  # (N, 2M, ...)
        configuration = None if task.configuration == "auto" else task.configuration
        if robot.ik.is_numeric:
            # continue every configuration from the previous point, so a branch stays a branch
            first = robot.inverse_kinematics(local[:, 0], configuration)
            results = [first]
            for p in range(1, local.shape[1]):
                results.append(robot.inverse_kinematics(local[:, p], configuration, near=results[-1].q))
            q = np.stack([r.q for r in results], axis=1)
            reasons = np.stack([r.reason for r in results], axis=1)
        else:
            result = robot.inverse_kinematics(local, configuration)
            q, reasons = result.q, result.reason
        # limited joints follow the cycle point to point, the short way where their range allows;
        # a closed cycle (it ends where it starts) ends on the same turn, so that it can repeat
        paths = np.ascontiguousarray(carry_turns(np.swapaxes(q, 1, 2), robot.position_limits, robot.revolute))
        if self.closed_cycle:
            limited = robot.revolute & np.all(np.isfinite(robot.position_limits), axis=-1)
            paths[:, :, -1] = np.where(limited, paths[:, :, 0], paths[:, :, -1])
        # a configuration fails at its most basic failure over the cycle's points: a point out of
        # reach is reported as such even if another point only breaks a joint's range
        reason = np.empty((reasons.shape[0], reasons.shape[2]), dtype=np.int64)
        most_basic_failures(np.ascontiguousarray(reasons, dtype=np.int64), reason)
        # the joint that leaves its range, for the position-limit reason (-1 otherwise)
        n_bases, k, n_points, n = paths.shape
        range_joint = np.empty(n_bases * k, dtype=np.int64)
        flat = paths.reshape(n_bases * k, n_points, n)
        first_joint_outside(flat, robot.position_limits[:, 0], robot.position_limits[:, 1], range_joint)
        return paths, reason, range_joint.reshape(n_bases, k)


def _floats(*arrays: np.ndarray) -> tuple[FloatArray, ...]:
    """Arrays as the compiled kernels take them: contiguous float64."""
    return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in arrays)


def _choose_configuration(
    masked_cost: FloatArray,
    reason: NDArray[np.int64],
    speed_excess: FloatArray,
    torque_excess: FloatArray,
) -> tuple[NDArray[np.intp], NDArray[np.bool_]]:
    """The configuration kept at each base (N,), and whether any is feasible (N,), from the
    masked costs, reasons and the largest speed and torque ratios over the joints (N, k).

    A feasible base keeps its cheapest feasible configuration (``auto``). An infeasible one reports
    the configuration that got furthest through the checks and, among those stopped by a rated
    limit, the one that misses it by the least (:func:`~.kernels.choice.choose_configurations`).
    """
    n_bases = masked_cost.shape[0]
    choice = np.empty(n_bases, dtype=np.intp)
    any_ok = np.empty(n_bases, dtype=np.bool_)
    masked_cost, speed_excess, torque_excess = _floats(masked_cost, speed_excess, torque_excess)
    choose_configurations(
        masked_cost, np.ascontiguousarray(reason, dtype=np.int64), speed_excess, torque_excess, choice, any_ok
    )
    return choice, any_ok
