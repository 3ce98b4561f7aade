"""Numeric inverse kinematics for any chain, with configurations a person can name.

Seeded starts drawn inside the joint limits are refined by the compiled Levenberg–Marquardt of
:mod:`baseplace.kernels.ik_levenberg`, which keeps every joint inside its range while it iterates.
Each converged solution is then labelled by the arm's *branch* (shoulder, elbow, wrist:
:mod:`baseplace.model.ik_labels`).

A batch of targets is often one point seen from neighbouring bases. Every fourth target (an
anchor) is then searched from the seed table, and each target between starts from the anchor's
solutions if near: one start per branch, which converges in a few iterations. Only a branch those
starts miss is searched from the table, without the table starts of the branches found
(:attr:`NumericIK.warm_starts`).

A redundant arm (seven joints) has a self-motion: a joint held at chosen angles makes it a six-joint
arm. Joint 3 (the upper arm's rotation of a Panda, iiwa, xArm7 or Kinova Gen3) is held at
:data:`SELF_MOTION_SAMPLES` angles across its range, and every held angle with every branch is a
configuration (``j3=+45deg front-up-noflip``), so ``configuration: auto`` picks the cheapest.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import PRISMATIC, REVOLUTE, Chain, FloatArray
from ..kernels.ik_levenberg import STALL_ITERATIONS, chain_reach, solve_from_starts
from ..kernels.kinematics import forward_kinematics
from ..kernels.reasons import Reason
from ..kernels.spatial import homogeneous, wrap_angle
from .ik_closed import TOOL_DOWN
from .ik_labels import Branches
from .ik_seeds import (
    PER_BRANCH,
    TABLE_SIZE,
    TABLE_STALL_ITERATIONS,
    SeedTable,
    on_bounds,
    one_turn,
    warm_pairs,
)

#: Held angles of the self-motion joint of a seven-joint arm, as fractions of half its range
#: (within a turn) either side of its middle (or of 0 when the range holds 0).
SELF_MOTION_SAMPLES = (0.0, -0.25, 0.25, -0.5, 0.5)
_TABLE_SALT = 1000  # seeds the tables' draws apart from the random starts'


def _held_angles(limits: FloatArray) -> tuple[float, ...]:
    """The self-motion joint's held angles [rad] for its range ``[low, high]``: the
    :data:`SELF_MOTION_SAMPLES`, then NaN (the joint free, for a pose no held angle reaches)."""
    low, high = limits
    span = (max(low, -np.pi), min(high, np.pi))
    middle = 0.0 if span[0] <= 0.0 <= span[1] else 0.5 * (span[0] + span[1])
    half = 0.5 * (span[1] - span[0])
    # the middle first, then outwards: each held angle continues from its neighbour (an
    # unlimited joint: -180 and +180 deg are one angle, kept once)
    angles = (float(np.clip(middle + f * half, *span)) for f in SELF_MOTION_SAMPLES)
    held = dict.fromkeys(float(wrap_angle(a)) if np.isinf(low) else a for a in angles)
    return (*held, float("nan"))


@dataclass(frozen=True, eq=False)
class NumericIK:
    """Numeric IK inside the joint limits, one configuration per branch (and held self-motion angle).

    Build it with :meth:`for_chain`. Without ``near``, each target is refined from the starts of
    a :class:`~baseplace.model.ik_seeds.SeedTable` (the table's tool poses nearest the target, on
    every branch), with :attr:`n_starts` seeded random ones (none by default), and each
    configuration keeps the first converged solution (in start order) on its branch; a target none
    of the starts reaches is tried again from :attr:`retry_starts` random ones. With ``near`` (the
    previous point of a move), each configuration is refined from its own previous solution and
    must stay on its branch, so a configuration is one branch along the whole cycle. Targets of
    a batch near an earlier one start warm (:attr:`warm_starts`).

    Attributes
    ----------
    limits : ndarray, shape (n, 2)
        Joint ranges the solutions stay in [rad or m].
    branches : Branches
    free_joint : int or None
        The held (revolute) joint of a redundant arm.
    free_values : tuple of float
        Its held angles [rad], one set of configurations each; NaN for the set where it is free.
    n_starts : int
        Random starts of a target's first round besides the table's: none by default, since the
        table's :data:`~baseplace.model.ik_seeds.PER_BRANCH` starts per branch find as many
        configurations alone; with :attr:`table_starts` off, the first round's only starts.
    retry_starts, max_iterations, seed : int
    held_starts, held_per_branch : int
        Random starts (none by default), and table starts per branch, for a held angle its
        neighbour's solutions do not reach (the free set is the fallback for those).
    retry_iterations : int
        Iterations of each retry start: a pose none of the first starts reaches is often one that
        converges slowly.
    table_starts : bool
        Start from the seed tables (False: random starts only, as in earlier versions, which
        used ``n_starts=8``).
    warm_starts : bool
        Targets of a batch near an earlier one (the same point seen from neighbouring bases)
        start from its solutions (:func:`~baseplace.model.ik_seeds.warm_pairs`), where the arm
        is not redundant for the target (joints that can move at most 6 for a pose, 3 for a
        point). Their solutions then depend on the batch: by what the tolerance allows, and at
        the edge of a branch by whether it is found (the table starts of the branches found are
        left out, and those sometimes reach a neighbouring one).
    """

    limits: FloatArray
    branches: Branches
    free_joint: int | None = None
    free_values: tuple[float, ...] = ()
    n_starts: int = 0
    retry_starts: int = 128
    held_starts: int = 0
    held_per_branch: int = 2
    retry_iterations: int = 100
    max_iterations: int = 40
    seed: int = 0
    table_starts: bool = True
    warm_starts: bool = True
    # the seed tables, built on first use per chain geometry, set of limits and target kind; not
    # an argument, so that a solver made by dataclasses.replace (another seed) builds its own
    _tables: dict[bytes, SeedTable] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __getstate__(self) -> dict[str, object]:
        # a pickled solver (sent to a Dask worker) leaves its tables behind: rebuilt there
        return {**self.__dict__, "_tables": {}}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)

    @classmethod
    def for_chain(cls, chain: Chain, limits: FloatArray, **options: Any) -> NumericIK:
        """The solver of a chain with these joint ranges (``options``: ``n_starts`` ...)."""
        n = chain.n_joints
        limits = np.array(limits, dtype=float)
        free: int | None = None
        values: tuple[float, ...] = ()
        if n == 7 and chain.joint_type[2] == REVOLUTE:
            free = 2
            values = _held_angles(limits[free])
        joints = tuple(j for j in range(n) if j != free)
        return cls(limits, Branches.of(chain, joints), free, values, **options)

    @property
    def is_numeric(self) -> bool:
        return True

    @property
    def accepts_poses(self) -> bool:
        return True

    @property
    def labels(self) -> tuple[str, ...]:
        names = self.branches.names
        if self.free_joint is None:
            return names
        joint = f"j{self.free_joint + 1}"
        digits = 0
        while len({f"{np.degrees(v):.{digits}f}" for v in self.free_values}) < len(self.free_values):
            digits += 1  # a narrow range: as many decimals as tell the angles apart
        held = [
            f"{joint} free" if np.isnan(v) else f"{joint}={np.degrees(v):+.{digits}f}deg"
            for v in self.free_values
        ]
        return tuple(f"{h} {b}" if b != "any" else h for h in held for b in names)

    def _held_limits(self) -> list[FloatArray]:
        """The joint ranges of each set of configurations: the free joint held (or free, NaN)."""
        if self.free_joint is None:
            return [self.limits]
        out = []
        for v in self.free_values:
            held = self.limits.copy()
            if not np.isnan(v):
                held[self.free_joint] = v
            out.append(held)
        return out

    def _starts(self, chain: Chain, count: int, limits: FloatArray, salt: int) -> FloatArray:
        """Seeded starts (count, n) inside ``limits`` (an unlimited joint within a turn, or 2 m),
        the same for every target."""
        rng = np.random.default_rng([self.seed, salt])
        reach = np.where(chain.joint_type == PRISMATIC, 1.0, np.pi)
        given_low, given_high = np.isfinite(limits[:, 0]), np.isfinite(limits[:, 1])
        # a missing bound: a turn (or 2 m) from the other, or +-half of that from 0 with neither
        low = np.where(given_low, limits[:, 0], np.where(given_high, limits[:, 1] - 2 * reach, -reach))
        high = np.where(given_high, limits[:, 1], low + 2 * reach)
        return rng.uniform(low, high, size=(count, len(low)))

    def _table(self, chain: Chain, limits: FloatArray, pose: bool, salt: int) -> SeedTable:
        """The seed table of this chain's geometry, set of limits and kind of target (built once;
        the same for the same arguments, so two threads that build it at once agree)."""
        geometry = (
            chain.joint_offset,
            chain.joint_rotation,
            chain.joint_translation,
            chain.joint_type,
            chain.tool_rotation,
            chain.tool_translation,
            limits,
        )
        key = b"".join(np.ascontiguousarray(a).tobytes() for a in geometry) + bytes([pose, salt])
        table = self._tables.get(key)
        if table is None:
            q = self._starts(chain, TABLE_SIZE, one_turn(chain.joint_type, limits), _TABLE_SALT + salt)
            on_bounds(q, limits, np.random.default_rng([self.seed, _TABLE_SALT + salt, 1]))
            tool = forward_kinematics(chain, q).tool
            reach, _ = chain_reach(chain, limits)
            table = SeedTable.build(
                q,
                tool if pose else tool[:, :3, 3],
                self.branches.code(chain, q),
                len(self.branches.names),
                reach,
            )
            self._tables[key] = table
        return table

    def _first_starts(
        self,
        chain: Chain,
        targets: FloatArray,
        limits: FloatArray,
        set_index: int,
        count: int,
        salt: int,
        per_branch: int = PER_BRANCH,
        skip: NDArray[np.bool_] | None = None,
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        """A first round's starts (T, S, n) for targets (T, 3 | 4, 4), and the iterations in which
        each must cut its error to a quarter (S,): the seed table's (unless :attr:`table_starts`
        is off; NaN, so skipped, on the branches ``skip`` (T, b) marks), then ``count`` seeded
        random ones."""
        random = self._starts(chain, count, limits, salt)
        random = np.broadcast_to(random, (len(targets), *random.shape))
        stall = np.full(count, STALL_ITERATIONS)
        if not self.table_starts:
            return random, stall
        table = self._table(chain, limits, targets.ndim == 3, set_index).starts(targets, per_branch)
        if skip is not None and per_branch and skip.any():
            table.reshape(len(targets), skip.shape[1], per_branch, -1)[skip] = np.nan
        near = np.full(table.shape[1], TABLE_STALL_ITERATIONS)
        return np.concatenate([table, random], axis=1), np.concatenate([near, stall])

    def solve(
        self, chain: Chain, targets: FloatArray, near: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        pose = targets.ndim >= 2 and targets.shape[-2:] == (4, 4)
        batch = targets.shape[:-2] if pose else targets.shape[:-1]
        flat = targets.reshape(-1, 4, 4) if pose else targets.reshape(-1, 3)
        if not pose and chain.n_joints >= 6:
            # a point gets the tool pointing down, as on the built-ins' closed forms
            flat = homogeneous(np.broadcast_to(np.array(TOOL_DOWN), (len(flat), 3, 3)), flat)
        names = self.branches.names
        sets = self._held_limits()
        k, n = len(sets) * len(names), chain.n_joints
        q = np.full((len(flat), k, n), np.nan)
        found = np.zeros((len(flat), k), dtype=bool)
        previous = None if near is None else np.asarray(near, dtype=float).reshape(len(flat), k, n)
        context = self._prepare(chain, flat)
        for s, limits in enumerate(sets):
            cols = slice(s * len(names), (s + 1) * len(names))
            before = None if previous is None else previous[:, cols]
            if self._solve_set(context, chain, flat, limits, s, q, found, before):
                continue
            if previous is None:
                seeds = None if s == 0 else self._seeds(q, s, len(names))
                self._fill(chain, flat, limits, q[:, cols], found[:, cols], s, seeds)
                continue
            # continue each configuration from the previous point; one that loses its branch there
            # looks for it again from the seeded starts; one without a previous point stays off
            had = np.all(np.isfinite(previous[:, cols]), axis=-1)
            self._continue(chain, flat, limits, previous[:, cols], q[:, cols], found[:, cols])
            lost = np.flatnonzero((had & ~found[:, cols]).any(axis=1))
            if len(lost):
                # the first set and the free one search widely; the other held angles have the
                # free set as their fallback
                held = s > 0 and self.free_joint is not None and np.isfinite(self.free_values[s])
                count, per_branch = (
                    (self.held_starts, self.held_per_branch) if held else (self.n_starts, PER_BRANCH)
                )
                starts, stall = self._first_starts(chain, flat[lost], limits, s, count, 2 * s, per_branch)
                iterations = self.retry_iterations
                self._take(chain, flat, limits, starts, lost, q[:, cols], found[:, cols], iterations, stall)
            found[:, cols] &= had
        q[~found] = np.nan
        reason = np.where(found, Reason.FEASIBLE, Reason.NO_IK_SOLUTION).astype(np.int64)
        return q.reshape(*batch, k, n), reason.reshape(*batch, k)

    def _prepare(self, chain: Chain, targets: FloatArray) -> Any:
        """What :meth:`_solve_set` shares between the sets of one batch of targets (T, 4, 4)
        (nothing here; a subclass may fill it as its sets need)."""
        return None

    def _solve_set(
        self,
        context: Any,
        chain: Chain,
        targets: FloatArray,
        limits: FloatArray,
        s: int,
        q: FloatArray,
        found: NDArray[np.bool_],
        previous: FloatArray | None,
    ) -> bool:
        """Solve set ``s`` in one go, into its columns of q (T, k, n) and ``found`` (T, k), if the
        solver can (see :class:`~baseplace.model.ik_held_wrist.HeldWristIK`); ``previous`` holds
        the set's columns of ``near``. False: the set is left to the numeric search."""
        return False

    def _seeds(self, q: FloatArray, s: int, per_set: int) -> FloatArray:
        """Starts for set ``s`` of a redundant arm. A held angle continues the solutions of the set
        held nearest to it before it (the self-motion is a path: the next held angle is a small
        step), at the new angle; the joint left free starts, on each branch, from the first held
        set that has a solution there."""
        assert self.free_joint is not None
        values = np.array(self.free_values)
        sets = q[:, : s * per_set].reshape(len(q), s, per_set, -1)
        if np.isnan(values[s]):
            first = np.argmax(np.isfinite(sets[..., 0]), axis=1)  # (T, b)
            return np.take_along_axis(sets, first[:, None, :, None], axis=1)[:, 0]
        nearest = int(np.argmin(np.abs(np.nan_to_num(values[:s], nan=np.inf) - values[s])))
        seeds = sets[:, nearest].copy()
        seeds[..., self.free_joint] = values[s]
        return seeds

    def _continue(
        self,
        chain: Chain,
        targets: FloatArray,
        limits: FloatArray,
        previous: FloatArray,
        q: FloatArray,
        found: NDArray[np.bool_],
    ) -> None:
        """Each configuration (T, b) refined from its own previous solution, kept if it stays on
        its branch (a long way from the previous point: the retry's longer iteration count)."""
        refined, ok = solve_from_starts(
            chain, targets, np.ascontiguousarray(previous), limits, self.retry_iterations
        )
        same = np.zeros(ok.shape, dtype=bool)
        same[ok] = self.branches.code(chain, refined[ok]) == np.nonzero(ok)[1]
        q[same] = refined[same]
        found |= same

    def _take(
        self,
        chain: Chain,
        targets: FloatArray,
        limits: FloatArray,
        starts: FloatArray,
        rows: NDArray[np.intp],
        q: FloatArray,
        found: NDArray[np.bool_],
        iterations: int | None = None,
        stall: int | NDArray[np.int64] = STALL_ITERATIONS,
    ) -> None:
        """Refine ``starts`` (R, S, n) of the targets ``rows`` and keep, per branch not found yet,
        the first converged solution on it (S may be the branches, one start each); ``stall``
        as in :func:`~baseplace.kernels.ik_levenberg.solve_from_starts`."""
        if len(rows) == 0 or starts.shape[1] == 0:  # nothing to refine (no held starts)
            return
        refined, ok = solve_from_starts(
            chain,
            targets[rows],
            np.ascontiguousarray(starts),
            limits,
            iterations or self.max_iterations,
            stall,
        )
        codes = np.full(ok.shape, -1)
        codes[ok] = self.branches.code(chain, refined[ok])  # FK of the converged starts only
        for b in range(q.shape[1]):
            on_branch = codes == b
            first = np.argmax(on_branch, axis=1)
            hit = on_branch.any(axis=1) & ~found[rows, b]
            q[rows[hit], b] = refined[hit, first[hit]]
            found[rows[hit], b] = True

    def _fill(
        self,
        chain: Chain,
        targets: FloatArray,
        limits: FloatArray,
        q: FloatArray,
        found: NDArray[np.bool_],
        salt: int,
        seeds: FloatArray | None,
    ) -> None:
        """For each target (T) and branch not ``found`` yet, the first converged solution on the
        branch, into q (T, b, n), as :meth:`_search` finds it. Without ``seeds`` (and unless the
        set is redundant for the target), the targets near an anchor of the batch
        (:func:`~baseplace.model.ik_seeds.warm_pairs`) start from its solutions, the rest of
        their search only where a branch is still missing."""
        # a redundant set (the free joint, or more joints than the target fixes) has a self-motion:
        # a neighbour's solution would pull it along it, not give the cold search's solution
        movable = int(np.count_nonzero(limits[:, 0] < limits[:, 1]))
        redundant = movable > (6 if targets.ndim == 3 else 3)
        if self.warm_starts and seeds is None and not redundant and len(targets) > 1:
            cold, warm, anchor = warm_pairs(targets, chain_reach(chain, limits)[0])
            if len(warm):

                def search(rows: NDArray[np.intp]) -> None:
                    q_rows, found_rows = q[rows], found[rows]
                    self._search(chain, targets[rows], limits, q_rows, found_rows, salt, None)
                    q[rows], found[rows] = q_rows, found_rows

                search(cold)
                # one start per branch: the anchor's solution on it
                starts = q[anchor]
                self._take(chain, targets, limits, starts, warm, q, found, stall=TABLE_STALL_ITERATIONS)
                search(warm)
                return
        self._search(chain, targets, limits, q, found, salt, seeds)

    def _search(
        self,
        chain: Chain,
        targets: FloatArray,
        limits: FloatArray,
        q: FloatArray,
        found: NDArray[np.bool_],
        salt: int,
        seeds: FloatArray | None,
    ) -> None:
        """For each target (T) and branch not ``found`` yet, the first converged solution on the
        branch, into q (T, b, n): from ``seeds`` (T, b, n) when given (a target that gets some
        branch from them stops there), else (and then) from the seeded starts (those of a branch
        already found left out), and from :attr:`retry_starts` more for a target none of those
        reach. The result of each target depends on its own starts only."""
        todo = np.flatnonzero(~found.all(axis=1))
        rounds: tuple[int, ...] = (self.n_starts, self.retry_starts)
        per_branch = PER_BRANCH
        if seeds is not None:
            self._take(chain, targets, limits, seeds[todo], todo, q, found)
            todo = todo[~found[todo].any(axis=1)]
            # a held angle has the free set as its fallback, which searches as widely as the first
            if np.isfinite(self.free_values[salt]):
                rounds, per_branch = (self.held_starts,), self.held_per_branch
        elif self.free_joint is not None and np.isfinite(self.free_values[salt]):
            rounds = (self.n_starts,)  # the first held angle: the free set is its fallback too
        for round_, count in enumerate(rounds):
            if len(todo) == 0:
                break
            stall: int | NDArray[np.int64] = STALL_ITERATIONS
            if round_ == 0:
                first = self._first_starts(
                    chain, targets[todo], limits, salt, count, 2 * salt, per_branch, found[todo]
                )
                starts, stall = first
            else:  # hard poses: more random starts, iterated longer
                random = self._starts(chain, count, limits, 2 * salt + round_)
                starts = np.broadcast_to(random, (len(todo), *random.shape))
            iterations = self.max_iterations if round_ == 0 else self.retry_iterations
            self._take(chain, targets, limits, starts, todo, q, found, iterations, stall)
            todo = todo[~found[todo].any(axis=1)]  # nothing found at all: more starts
