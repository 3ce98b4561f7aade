"""Redundant arms whose joint-7 closed form exists: the Panda and the xArm7, solved by sweeping it.

On the Franka Panda and the UFactory xArm7 the axes of joints 1–3 meet in one point and those of
joints 5 and 6 in another. With joint 7 held at an angle the arm is then a six-joint one with a
closed form (:mod:`baseplace.kernels.ik_held_wrist`). Joint 7 is a poor self-motion for a cell,
though: with the tool pointing down it alone turns the tool's yaw, so no held joint-7 angle could
follow a cycle whose poses differ in yaw. So the self-motion stays joint 3, as on every seven-joint
arm (:mod:`baseplace.model.ik_numeric`, same labels), and the closed form is a way to find its
solutions:

1. every target is solved in closed form at :data:`SWEEP_SAMPLES` joint-7 angles across its range
   (across one turn, closed, when the range spans one), and at :data:`END_SAMPLES` more inside
   each of the first :data:`END_INTERVALS` intervals where a slot's solutions begin or end (where
   the arm stretches and two slots merge: a held angle is often crossed just before);
2. a held joint-3 angle starts where one of the eight solution slots passes it between two
   samples (interpolated there), or ends within 0.5 rad of it, then from its neighbouring held
   angle's solutions (as in the numeric solver; farther from the pose, so tried last);
3. the set with joint 3 free starts from each branch's solution in the first held set that has
   one, then from each slot's solution nearest the middle of joint 7's range among those inside
   the limits; the numeric search runs only for a target none of these serves;
4. the starts are polished by :data:`POLISH_ITERATIONS` Levenberg–Marquardt steps on the chain
   itself, inside the set's limits, and kept if they reach the numeric solver's tolerance
   (:data:`~baseplace.kernels.ik_levenberg.TOLERANCE`): first the first start of each branch (the
   branch the start is on), then the others only where their branch is still missing; within
   each round, each branch takes its first solution in start order.

With ``near`` (the previous point of a move) each configuration is continued from its previous
solution, as by the numeric solver; only one that loses its branch there is searched for along a
sweep of its target, and takes the solution on its branch nearest its previous one.

On 1,000 random reachable poses (``benchmarks/bench_ik.py``) the sweep finds about a quarter
(Panda) and a sixth (xArm7) more configurations than the numeric search, and 93–97% of those the
numeric search finds (``tests/test_ik_held_wrist.py`` checks both on 200 poses).

Recognition: seven revolute joints whose axes 1–3 pass within :data:`MEETING_TOLERANCE` times the
arm's size of one point and axes 5 and 6 of another, axes 1 and 2, 2 and 3, and 5 and 6 not
parallel, and neither point on axis 4. The xArm7's URDF, written with ``1.5708``, meets its axes
only to about a micrometre; the polish on the chain absorbs that.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import REVOLUTE, Chain, FloatArray
from ..kernels.ik_geometry import joint_lines
from ..kernels.ik_held_wrist import gather_starts, sweep_held_wrist
from ..kernels.ik_levenberg import solve_from_starts
from ..kernels.spatial import homogeneous, rigid_inverse
from .ik_numeric import NumericIK
from .ik_recognise import arm_size

#: Common normals below this times the arm's size count as meeting axes (see the docstring).
MEETING_TOLERANCE = 1e-5
#: Levenberg–Marquardt iterations that polish a closed-form solution on the chain.
POLISH_ITERATIONS = 10
#: Joint-7 angles at which the closed form is solved, evenly across joint 7's range.
SWEEP_SAMPLES = 24
#: Joint-7 intervals (at most, per target) where a slot's solutions begin or end, and the angles
#: solved again inside each: a held angle is often crossed just before the arm stretches.
END_INTERVALS = 4
END_SAMPLES = 3
_PARALLEL = 1e-3  # |sin| of the angle between two axes below this: parallel
_SWEPT = 6  # joint 7
_EDGE = 0.5  # [rad] a slot's last solution this near the held angle is a start
#: Starts a target gets from the sweep in one set, at most (about 2-7 are used).
MAX_SWEEP_STARTS = 32
_START_SLACK = 0.1  # [rad] an interpolated start this far outside a range is clipped into it


@dataclass(frozen=True)
class ShoulderWrist:
    """What the closed form needs of a chain, at its kinematic zero (see
    :func:`~baseplace.kernels.ik_held_wrist.sweep_held_wrist`)."""

    axes: FloatArray
    points: FloatArray
    home: FloatArray
    shoulder: FloatArray
    wrist: FloatArray


def _nearest_point(
    p1: FloatArray, u1: FloatArray, p2: FloatArray, u2: FloatArray
) -> tuple[FloatArray, float]:
    """The middle of the common normal of two non-parallel lines, and its length."""
    normal = np.cross(u1, u2)
    s, t, _ = np.linalg.solve(np.column_stack([u1, -u2, normal]), p2 - p1)
    a, b = p1 + s * u1, p2 + t * u2
    return 0.5 * (a + b), float(np.linalg.norm(a - b))


def _line_distance(point: FloatArray, p: FloatArray, u: FloatArray) -> float:
    return float(np.linalg.norm(np.cross(point - p, u)))


def shoulder_wrist(chain: Chain, tolerance: float = MEETING_TOLERANCE) -> ShoulderWrist | None:
    """The chain's closed-form geometry with joint 7 held, or None if it has none."""
    if chain.n_joints != 7 or np.any(chain.joint_type != REVOLUTE):
        return None
    lines = joint_lines(chain)
    u, p = lines.direction, lines.point
    if any(np.linalg.norm(np.cross(u[a], u[b])) < _PARALLEL for a, b in ((0, 1), (1, 2), (4, 5))):
        return None
    limit = tolerance * arm_size(chain)
    shoulder, gap_12 = _nearest_point(p[0], u[0], p[1], u[1])
    wrist, gap_56 = _nearest_point(p[4], u[4], p[5], u[5])
    if max(gap_12, gap_56, _line_distance(shoulder, p[2], u[2])) > limit:
        return None
    if min(_line_distance(shoulder, p[3], u[3]), _line_distance(wrist, p[3], u[3])) < 1e3 * limit:
        return None  # joint 4 would not change the shoulder-wrist distance
    return ShoulderWrist(u, p, lines.last_body, shoulder, wrist)


@dataclass(frozen=True, eq=False)
class HeldWristIK(NumericIK):
    """:class:`~baseplace.model.ik_numeric.NumericIK` whose sets are solved by sweeping the
    closed form along joint 7 (see the module docstring); build it with :meth:`for_chain`.

    Of the numeric solver's options only ``retry_iterations`` (a move's continuation) is used
    outside its fallback; ``n_starts``, ``retry_starts``, ``table_starts``, ``max_iterations``
    and ``seed`` apply to the numeric search of a pose the sweep does not serve, and
    ``held_starts``, ``held_per_branch`` to none.
    """

    # the geometry of each chain solved (keyed by its joint placements), found on first use
    _geometry: dict[bytes, ShoulderWrist | None] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __getstate__(self) -> dict[str, object]:
        return {**super().__getstate__(), "_geometry": {}}

    def _geometry_of(self, chain: Chain) -> ShoulderWrist:
        key = b"".join(
            np.ascontiguousarray(a).tobytes()
            for a in (chain.joint_type, chain.joint_offset, chain.joint_rotation, chain.joint_translation)
        )
        if key not in self._geometry:
            self._geometry[key] = shoulder_wrist(chain)
        geometry = self._geometry[key]
        if geometry is None:
            raise ValueError("HeldWristIK: the chain has no spherical shoulder with joints 5 and 6 meeting")
        return geometry

    def _prepare(self, chain: Chain, targets: FloatArray) -> dict[str, FloatArray]:
        # the sweep of every target, made by the first set that needs it (with ``near``, only
        # the configurations that lose their branch need one, each set its own few rows)
        return {}

    def _samples(self) -> FloatArray:
        """Joint 7's sweep angles (K,) [rad]: :data:`SWEEP_SAMPLES` across its range, or across
        one turn and back to the first (so that the sweep closes) when the range spans a turn."""
        low, high = float(self.limits[_SWEPT, 0]), float(self.limits[_SWEPT, 1])
        if not np.isfinite(low):
            low = -np.pi if not np.isfinite(high) else high - 2 * np.pi
        if high - low < 2 * np.pi:
            return np.linspace(low, high, SWEEP_SAMPLES)
        return np.asarray(low + 2 * np.pi * np.arange(SWEEP_SAMPLES + 1) / SWEEP_SAMPLES, dtype=float)

    def _sweep(self, chain: Chain, targets: FloatArray) -> FloatArray:
        """Every closed-form solution (T, K, 8, 7) at :meth:`_samples` and, where a slot's
        solutions begin or end between two of them, at :data:`END_SAMPLES` more in between
        (joint 7 ascending; NaN where a slot has none)."""
        samples = self._samples()
        g = self._geometry_of(chain)
        tool = homogeneous(chain.tool_rotation, chain.tool_translation)
        geometry = (g.axes, g.points, g.home, g.shoulder, g.wrist)
        flanges = targets @ rigid_inverse(tool)
        rows = np.broadcast_to(samples, (len(targets), len(samples)))
        return sweep_held_wrist(flanges, rows, chain.joint_offset, *geometry, END_INTERVALS, END_SAMPLES)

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
        n_branches = len(self.branches.names)
        cols = slice(s * n_branches, (s + 1) * n_branches)
        q_set, found_set = q[:, cols], found[:, cols]
        held = self.free_values[s]
        if previous is not None:
            # continue each configuration from its previous solution (as the numeric solver
            # does); one that loses its branch there looks for it again along the sweep
            had = np.all(np.isfinite(previous), axis=-1)
            self._continue(chain, targets, limits, previous, q_set, found_set)
            lost = np.flatnonzero((had & ~found_set).any(axis=1))
            if len(lost):
                starts = self._sweep_starts(self._sweep(chain, targets[lost]), held, limits, None)
                refined, codes = self._polish(chain, targets[lost], starts, limits)
                _assign(q_set, found_set, lost, refined, codes, previous[lost])
            found_set &= had
            return True
        if "all" not in context:
            context["all"] = self._sweep(chain, targets)
        # a held angle continues its neighbour's solutions; the free joint starts from the held
        # sets' (as in the numeric solver), then from the sweep
        seeds = None if s == 0 else self._seeds(q, s, n_branches)
        starts = self._sweep_starts(context["all"], held, limits, seeds)
        self._polish_by_branch(chain, targets, starts, limits, q_set, found_set)
        if np.isnan(held):
            # a pose reachable only between two samples: the numeric search of the free set
            rows = np.flatnonzero(~found.any(axis=1))
            if len(rows):
                q_rows, found_rows = q_set[rows], found_set[rows]
                self._fill(chain, targets[rows], limits, q_rows, found_rows, s, None)
                q_set[rows], found_set[rows] = q_rows, found_rows
        return True

    def _sweep_starts(
        self, sweep: FloatArray, held: float, limits: FloatArray, seeds: FloatArray | None
    ) -> FloatArray:
        """A set's starts (T, S, 7) inside ``limits``: at most :data:`MAX_SWEEP_STARTS` of
        :func:`~baseplace.kernels.ik_held_wrist.gather_starts`' and ``seeds`` (T, b, 7) when
        given, those first where joint 3 is free (they are solutions already) and last where it
        is held (a neighbour's solution moved to the held angle is farther from the pose than
        the sweep's starts, and takes two or three times their iterations)."""
        assert self.free_joint is not None
        extra = 0 if seeds is None else seeds.shape[1]
        out = np.full((len(sweep), MAX_SWEEP_STARTS + extra, sweep.shape[-1]), np.nan)
        low, high = np.ascontiguousarray(limits[:, 0]), np.ascontiguousarray(limits[:, 1])
        free = np.isnan(held)
        front = extra if free else 0
        samples = self._samples()
        middle = 0.5 * (samples[0] + samples[-1])
        args = (self.free_joint, held, middle, low, high, _START_SLACK, _EDGE)
        counts = gather_starts(sweep, *args, out[:, front : front + MAX_SWEEP_STARTS])
        width = max(int(counts.max(initial=0)), 1)
        if seeds is not None:
            at = 0 if free else width
            out[:, at : at + extra] = np.clip(seeds, low, high)
        return np.ascontiguousarray(out[:, : width + extra])

    def _polish_by_branch(
        self,
        chain: Chain,
        targets: FloatArray,
        starts: FloatArray,
        limits: FloatArray,
        q: FloatArray,
        found: NDArray[np.bool_],
    ) -> None:
        """The starts (T, S, 7) polished into q (T, b, 7) and ``found`` (T, b) in two rounds: first
        each branch's first start (by the branch the start itself is on), then the others whose
        branch is still missing. Most starts repeat a branch found already: on the xArm7 this
        polishes about half of them, and finds 12,265 configurations of 1,000 poses against
        12,272 when every start is polished."""
        usable = np.isfinite(starts).all(axis=-1)
        branch = np.full(usable.shape, -1)
        branch[usable] = self.branches.code(chain, starts[usable])
        first = np.zeros(usable.shape, dtype=bool)
        rows = np.arange(len(targets))
        for b in range(q.shape[1]):
            on = branch == b
            pick = np.argmax(on, axis=1)
            first[rows, pick] |= on[rows, pick]
        self._polish_into(chain, targets, starts, first, limits, q, found)
        missing = ~np.take_along_axis(found, np.maximum(branch, 0), axis=1)
        self._polish_into(chain, targets, starts, usable & ~first & missing, limits, q, found)

    def _polish_into(
        self,
        chain: Chain,
        targets: FloatArray,
        starts: FloatArray,
        keep: NDArray[np.bool_],
        limits: FloatArray,
        q: FloatArray,
        found: NDArray[np.bool_],
    ) -> None:
        """The starts (T, S, 7) that ``keep`` (T, S) marks polished, each branch not yet found
        taking the first of them on it."""
        rows = np.flatnonzero(keep.any(axis=1))
        if len(rows):
            picked = _front(starts[rows], keep[rows])
            refined, codes = self._polish(chain, targets[rows], picked, limits)
            _assign(q, found, rows, refined, codes, None)

    def _polish(
        self, chain: Chain, targets: FloatArray, starts: FloatArray, limits: FloatArray
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        """The starts (T, S, 7) refined on the chain, and each one's branch (-1: not converged)."""
        refined, ok = solve_from_starts(chain, targets, starts, limits, POLISH_ITERATIONS)
        codes = np.full(ok.shape, -1)
        codes[ok] = self.branches.code(chain, refined[ok])
        return refined, codes


def _front(starts: FloatArray, keep: NDArray[np.bool_]) -> FloatArray:
    """The kept starts of each row (R, S, n) moved to its front, in order, NaN after them."""
    order = np.argsort(~keep, axis=1, kind="stable")[:, : max(int(keep.sum(axis=1).max()), 1)]
    picked = np.take_along_axis(starts, order[..., None], axis=1)
    picked[~np.take_along_axis(keep, order, axis=1)] = np.nan
    return np.ascontiguousarray(picked)


def _assign(
    q: FloatArray,
    found: NDArray[np.bool_],
    rows: NDArray[np.intp],
    refined: FloatArray,
    codes: NDArray[np.int64],
    previous: FloatArray | None,
) -> None:
    """Into q (T, b, n) and ``found`` (T, b), for ``rows`` (R,) and each branch not found yet: the
    first of the solutions ``refined`` (R, S, n) on it (``codes`` (R, S)) or, given the previous
    point's solutions (R, b, n), the one nearest the branch's previous solution (and none where
    the branch had none)."""
    for b in range(q.shape[1]):
        on_branch = codes == b
        if previous is None:
            pick = np.argmax(on_branch, axis=1)
        else:
            step = np.abs(refined - previous[:, b, None]).sum(axis=-1)
            pick = np.argmin(np.where(on_branch, step, np.inf), axis=1)
        hit = on_branch.any(axis=1) & ~found[rows, b]
        if previous is not None:
            hit &= np.all(np.isfinite(previous[:, b]), axis=-1)
        q[rows[hit], b] = refined[hit, pick[hit]]
        found[rows[hit], b] = True


def recognise_held_wrist(chain: Chain, limits: FloatArray, **options: Any) -> HeldWristIK | None:
    """The swept closed-form solver of a seven-joint arm with that geometry, or None."""
    if shoulder_wrist(chain) is None:
        return None
    solver = HeldWristIK.for_chain(chain, limits, **options)
    assert isinstance(solver, HeldWristIK)
    return solver
