"""The batched evaluator: every criterion of a task at many candidate base placements at once.

A base placement is ``(x, y, z)`` [m], optionally with a yaw about the vertical axis [rad]. The base
frame's z stays the world's z, so gravity is the same for every placement and only the task points
move in the robot's frame. There is no Python loop over bases: each chunk of bases goes through
inverse kinematics, trajectory sampling, inverse dynamics and the criteria as whole arrays.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .cell_check import CellCheck
from .evaluation import Evaluation
from .kernels.chain import Chain, FloatArray
from .kernels.choice import choose_configurations, most_basic_failures, rated_limit_reasons
from .kernels.compiled import map_on_threads
from .kernels.costs import energy_and_index, pacs_t_cost
from .kernels.criteria import over_the_move, piece_times
from .kernels.move import PathSamples, move_criteria_of_paths, path_samples
from .kernels.quadrature import ChebyshevRule, chebyshev_rule
from .kernels.reasons import Reason
from .kernels.short_axes import all_along, largest
from .kernels.spatial import in_base_frames, wrap_angle
from .kernels.symmetry import turns_about_base_vertical, yaw_sources
from .kernels.trajectories import QUADRATURE_NODES, breakpoints, peak_rate_factor
from .kernels.turns import first_joint_outside
from .model.ik import carry_turns
from .model.robot import RobotModel
from .model.task import Criterion, Task

#: Trajectory samples of one move (bases x configurations x quadrature nodes) the evaluator holds
#: at once (it takes a chunk's moves one after another); with the arrays of a 6-joint arm about
#: 100 MB, for each thread that has a chunk in hand. This is 2,048 bases of the paper's arm (4
#: configurations, 33 nodes of a cubic).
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
    def pieces_by_duration(self) -> dict[float, tuple[PathSamples, FloatArray]]:
        """Per move duration [s], its profile sampled on each piece and the pieces' durations
        (P,) [s]."""
        out: dict[float, tuple[PathSamples, FloatArray]] = {}
        profile = self.task.profile
        for duration_s, _ in self.move_groups:
            cuts = breakpoints(profile) * duration_s
            out[duration_s] = (path_samples(profile, duration_s, piece_times(cuts, self.rule)), np.diff(cuts))
        return out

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
    def move_chains(self) -> tuple[Chain, ...]:
        """The robot's chain with each move's payload."""
        task = self.task
        payloads = [task.payload_kg if m.payload_kg is None else m.payload_kg for m in task.moves]
        chains = {p: self.robot.with_payload(p).chain for p in set(payloads)}
        return tuple(chains[p] for p in payloads)

    @cached_property
    def move_groups(self) -> dict[tuple[float, float], list[int]]:
        """Moves by (duration [s], payload [kg]): those whose dynamics share a kernel call."""
        groups: dict[tuple[float, float], list[int]] = {}
        for m, move in enumerate(self.task.moves):
            payload = self.task.payload_kg if move.payload_kg is None else move.payload_kg
            groups.setdefault((move.duration_s, payload), []).append(m)
        return groups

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
        robot, task = self.robot, self.task
        n_bases = len(bases)
        q_ends, reason, range_joint = self._ik(bases)  # (N, 2M, k, n), (N, k), (N, k)
        check = self.cell_check
        pedestal = np.full(n_bases, -1) if check is None else check.pedestal(bases)
        on_zone = pedestal >= 0
        q_ends[on_zone] = np.nan  # no dynamics for a base that cannot stand there
        reason = np.where(on_zone[:, None], _FOOTPRINT, reason)
        q_start, q_goal = q_ends[:, 0::2], q_ends[:, 1::2]  # (N, M, k, n)
        delta = q_goal - q_start
        if self.any_unlimited:
            delta = np.where(robot.unlimited, wrap_angle(delta), delta)  # unlimited joints: short way
        q_goal = q_start + delta

        rate_factor = peak_rate_factor(task.profile)
        peak_rate = largest(np.abs(delta) * rate_factor / self.durations_s[None, :, None, None], axis=1)

        # the dynamics of a base that differs from an earlier one of the chunk by its yaw alone
        # are that one's (exact symmetry): computed once, shared
        if self.yaw_symmetric:
            source = yaw_sources(bases, q_start, delta, robot.revolute)
        else:
            source = np.arange(n_bases)
        computed = np.flatnonzero(source == np.arange(n_bases))
        criteria = self._move_criteria(q_start[computed], q_goal[computed])
        at = np.searchsorted(computed, source)
        move_work, joint_energy, absolute, peak = (c[at] for c in criteria)
        ej = list(self.energy_joints)
        energy, index_ed = energy_and_index(joint_energy[..., ej])
        critic_torque = peak[..., self.critic_joint]
        pacs_t = pacs_t_cost(energy, critic_torque, self.criterion.gamma)
        cost = self.criterion.cost(index_ed, energy, critic_torque)

        # rated limits, in checking order, after reach and position ranges
        speed_ratio = peak_rate / robot.velocity_limits
        torque_ratio = peak / robot.torque_limits
        speed_excess, torque_excess = largest(speed_ratio), largest(torque_ratio)  # (N, k)
        reason = np.ascontiguousarray(reason, dtype=np.int64)  # changed in place from here
        masked = np.empty(reason.shape)
        speed_excess, torque_excess, cost, index_ed, pacs_t = _floats(
            speed_excess, torque_excess, cost, index_ed, pacs_t
        )
        rated_limit_reasons(reason, speed_excess, torque_excess, cost, index_ed, pacs_t, masked)
        contacts = self._check_cycles(bases, q_start, delta, reason, masked, cost_only)
        choice, any_ok = _choose_configuration(masked, reason, speed_excess, torque_excess)
        rows = np.arange(n_bases)
        if cost_only:
            return {"cost": np.where(any_ok, masked[rows, choice], np.inf)}
        contacts["contact_with"] = np.where(on_zone[:, None], pedestal[:, None], contacts["contact_with"])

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
            "energy_j": nan_where_bad(energy[rows, choice]),
            "index_ed": nan_where_bad(index_ed[rows, choice]),
            "absolute_work_j": nan_where_bad(absolute[rows, choice][:, ej].sum(-1)),
            "peak_torque_nm": nan_where_bad(peak[rows, choice]),
            "peak_rate": nan_where_bad(peak_rate[rows, choice]),
            "critic_torque_nm": nan_where_bad(critic_torque[rows, choice]),
            "pacs_t": nan_where_bad(pacs_t[rows, choice]),
            "q_start": nan_where_bad(q_start[rows, :, choice]),
            "q_goal": nan_where_bad(q_goal[rows, :, choice]),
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

    def _move_criteria(
        self, q_start: FloatArray, q_goal: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Per-move signed work (N, M, k, n), and over the cycle the per-joint energy, absolute
        work and peak torque (N, k, n), from the joint ends of every move (N, M, k, n); NaN for a
        configuration with no IK solution at some point, whose dynamics are skipped.

        Moves of equal duration and payload go through the kernel together, as extra bases: a
        cycle of thousands of moves then costs a few kernel calls, not one per move."""
        ends_known = all_along(np.isfinite(q_start), 3) & all_along(np.isfinite(q_goal), 3)  # (N, M, k)
        solved = all_along(ends_known, 1)  # (N, k)
        if not solved.all():
            # a configuration without a point of the cycle gets no dynamics at any move: NaN ends,
            # which the kernel skips (in place of gathering the solved ones and scattering back)
            missing = ~solved[:, None, :, None]
            q_start, q_goal = np.where(missing, np.nan, q_start), np.where(missing, np.nan, q_goal)
        rule = self.rule
        n_bases, n_moves, k, n = q_start.shape
        signed = np.empty((n_bases, n_moves, k, n))
        absolute = np.empty((n_bases, n_moves, k, n))
        peak = np.empty((n_bases, n_moves, k, n))
        for (duration_s, _), moves in self.move_groups.items():
            path, piece_durations_s = self.pieces_by_duration[duration_s]
            g = len(moves)
            pieces = move_criteria_of_paths(
                self.move_chains[moves[0]],
                q_start[:, moves].reshape(n_bases * g, k, n),
                q_goal[:, moves].reshape(n_bases * g, k, n),
                path,
                rule,
            )  # (N g, k, P, n) each
            crit = over_the_move(*pieces, piece_durations_s)
            signed[:, moves] = crit.signed_work_j.reshape(n_bases, g, k, n)
            absolute[:, moves] = crit.absolute_work_j.reshape(n_bases, g, k, n)
            peak[:, moves] = crit.peak_torque_nm.reshape(n_bases, g, k, n)
        cycle_absolute = absolute.sum(axis=1)
        if self.criterion.energy == "absolute":
            joint_energy = cycle_absolute
        else:
            joint_energy = np.abs(signed).sum(axis=1)
        return signed, joint_energy, cycle_absolute, largest(peak, axis=1)

    def _ik(self, bases: FloatArray) -> tuple[FloatArray, NDArray[np.int64], NDArray[np.int64]]:
        """Joint positions at every move's start and goal per configuration (N, 2M, k, n), a reason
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
        q = np.swapaxes(paths, 1, 2)  # (N, 2M, k, n), a view of the paths (N, k, 2M, n)
        # a configuration fails at its most basic failure over the cycle's points: a point out of
        # reach is reported as such even if another point only breaks a joint's range
        reason = np.empty((reasons.shape[0], reasons.shape[2]), dtype=np.int64)
        most_basic_failures(np.ascontiguousarray(reasons, dtype=np.int64), reason)
        # the joint that leaves its range, for the position-limit reason (-1 otherwise)
        n_bases, n_points, k, n = q.shape
        range_joint = np.empty(n_bases * k, dtype=np.int64)
        flat = paths.reshape(n_bases * k, n_points, n)
        first_joint_outside(flat, robot.position_limits[:, 0], robot.position_limits[:, 1], range_joint)
        return q, reason, range_joint.reshape(n_bases, k)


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
