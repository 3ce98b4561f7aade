"""Starts for numeric inverse kinematics near each target on every branch: a table of the arm's
own poses.

Random starts inside the limits are a poor way to find every branch of a target: on the arms of
``example-robot-data`` 15–38% of them converge (in a median of 11–12 iterations), the rest run
about 19 before they are given up, and most of those that converge land on a branch already
found. The arm's forward kinematics gives starts that are near
the target instead: :class:`SeedTable` holds :data:`TABLE_SIZE` joint vectors drawn inside the
limits, each with its tool pose and branch, and for a target returns, on each branch, the
:data:`PER_BRANCH` entries whose tool poses are nearest the target's. Such a start converges in a
few iterations when the target has a solution on its branch.

"Nearest" is the Euclidean distance between features: the tool point [m] and, for a pose, its
rotation matrix's nine entries times :data:`ROTATION_SHARE` of the arm's reach (a rotation of
``theta`` moves the matrix by about ``sqrt(2) theta``, so a turn of 0.1 rad weighs like a few
centimetres on these arms).

Measured on 400 random reachable poses of each of six arms of ``example-robot-data``, every
configuration solved (``benchmarks/bench_ik.py`` gives the times): the Panda's 48
configurations were found 2,801 times with the tables and 2,676 with the 64 random starts used
before (2,811 with 256), the xArm7's 4,106 and 3,941; within 3 of the 64 random starts on the
z1, so100 and TIAGo; 420 against 434 on the PR2. Numeric IK of the UR5e found 98.8% of its closed
form's configurations, against 96.2%. The solver took a half to a fifth of the time. Those
figures had 8 random starts after the table's; without them (and with :data:`PER_BRANCH` 4
rather than 3), on 1,000 poses per arm, the configurations found are within 5 of them on the
so100, z1, TIAGo and PR2 and 0.8–1.0% more on the xArm7 and Panda, and the solves 1.17–2.4x
faster.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..kernels.chain import REVOLUTE, FloatArray
from ..kernels.compiled import spread, thread_count

#: Joint vectors in a table (per set of limits: each held angle of a redundant arm has its own).
TABLE_SIZE = 16_384
#: Table starts per branch and target. With four, the table alone finds as many configurations as
#: three and 8 random starts did, in less time (see the module's docstring): a random start is
#: far from the target and runs longer before it converges or is given up.
PER_BRANCH = 4
#: Weight of the tool's rotation-matrix entries in the features, as a share of the arm's reach.
ROTATION_SHARE = 0.25
#: The neighbours may be this much further than the nearest ((1 + eps) times; scipy's ``eps``):
#: a start need not be the very nearest, and the queries take a third of the time.
APPROXIMATION = 1.0
#: Targets from which the queries run on every thread.
PARALLEL_QUERIES = 256
#: Every this many rows of a table has one joint on a bound.
BOUND_SHARE = 4
#: Iterations in which a table start must cut its error to a quarter (``STALL_RATIO``), or be
#: given up (random starts: 10, :data:`~baseplace.kernels.ik_levenberg.STALL_ITERATIONS`). A
#: table start with a solution on its branch converges in a median of 6–7 iterations; on the z1,
#: so100, Panda, xArm7 and TIAGo, 7 cut the iterations by 6–21% and lost none of the 3,019
#: branches found (5: 10–36%, 3 lost), when a start had to halve its error.
TABLE_STALL_ITERATIONS = 7
#: Of a batch of targets, every this many is solved from the table (an *anchor*); the targets
#: between start from the solutions of the anchor before them when it is near (a grid of bases
#: is a continuation problem: one base's solution is a few iterations from the next one's).
WARM_STRIDE = 4
#: A target starts from its anchor's solutions when their features are at most this share of
#: the arm's reach apart (features as the table's: a base step of a few centimetres is near).
WARM_DISTANCE_SHARE = 0.1


def one_turn(joint_type: NDArray[np.int64], limits: FloatArray) -> FloatArray:
    """The limits with each revolute range wider than a turn cut to one turn (-pi..pi where the
    range holds it): q and q + 2 pi are one pose, so a table drawn over two turns would hold each
    pose twice and be half as dense, per such joint."""
    out = np.array(limits, dtype=float)
    for j in np.flatnonzero(joint_type == REVOLUTE):
        low, high = out[j]
        if high - low > 2 * np.pi:
            start = -np.pi if low <= -np.pi and high >= np.pi else max(low, high - 2 * np.pi)
            out[j] = start, start + 2 * np.pi
    return out


def on_bounds(q: FloatArray, limits: FloatArray, rng: np.random.Generator) -> None:
    """Put one joint of every :data:`BOUND_SHARE`-th row of q (M, n) on one of its bounds, in place.

    Some branches exist only with a joint at a bound (on the PR2's arm, the wrist's "noflip" has
    its elbow at 0, the end of its range), and draws strictly inside the range never land there.
    """
    rows = np.arange(0, len(q), BOUND_SHARE)
    joints = rng.integers(0, q.shape[1], len(rows))
    upper = rng.random(len(rows)) < 0.5
    bounds = np.where(upper, limits[joints, 1], limits[joints, 0])
    finite = np.isfinite(bounds)
    q[rows[finite], joints[finite]] = bounds[finite]


def features(targets: FloatArray, rotation_weight_m: float) -> FloatArray:
    """The feature vectors of tool points (T, 3) or poses (T, 4, 4): (T, 3) or (T, 12) [m]."""
    if targets.ndim == 2:
        return np.asarray(targets, dtype=float)
    rotation = targets[:, :3, :3].reshape(len(targets), 9)
    return np.concatenate([targets[:, :3, 3], rotation_weight_m * rotation], axis=1)


def warm_pairs(
    targets: FloatArray, reach_m: float
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """Which targets (T, 3) or (T, 4, 4) of a batch start from another's solutions.

    Returns
    -------
    cold : ndarray of int
        The targets searched from the table: every :data:`WARM_STRIDE`-th (the anchors) and
        those far from their anchor.
    warm, anchor : ndarray of int
        The other targets, and for each the anchor before it whose solutions are its first starts.
    """
    count = len(targets)
    rows = np.arange(count)
    anchor = rows - rows % WARM_STRIDE
    points = features(targets, ROTATION_SHARE * reach_m)
    near = np.linalg.norm(points - points[anchor], axis=1) <= WARM_DISTANCE_SHARE * reach_m
    near[anchor == rows] = False
    return rows[~near], rows[near], anchor[near]


@dataclass(frozen=True, eq=False)
class SeedTable:
    """Joint vectors with their tool poses, by branch, for starting numeric IK near a target.

    Build it with :meth:`build`.

    Attributes
    ----------
    q : ndarray, shape (M, n)
        Joint vectors inside the limits [rad or m].
    by_branch : tuple of (scipy.spatial.cKDTree or None, ndarray of int)
        Per branch, a k-d tree of its entries' features and their rows of ``q``; no tree for a
        branch with fewer than :data:`PER_BRANCH` entries.
    rotation_weight_m : float
        The weight of the rotation entries in the features [m].
    """

    q: FloatArray
    by_branch: tuple[tuple[object | None, NDArray[np.intp]], ...]
    rotation_weight_m: float

    @classmethod
    def build(
        cls, q: FloatArray, tool: FloatArray, codes: NDArray[np.int64], n_branches: int, reach_m: float
    ) -> SeedTable:
        """The table of joint vectors ``q`` (M, n) whose tool points (M, 3) or poses (M, 4, 4) are
        ``tool`` and whose branches are ``codes`` (M,), for an arm reaching ``reach_m``."""
        from scipy.spatial import cKDTree  # only numeric IK needs it: kept off the start-up

        weight = ROTATION_SHARE * reach_m
        points = features(tool, weight)
        by_branch = []
        for b in range(n_branches):
            rows = np.flatnonzero(codes == b)
            tree = cKDTree(points[rows]) if len(rows) >= PER_BRANCH else None
            by_branch.append((tree, rows))
        return cls(np.asarray(q, dtype=float), tuple(by_branch), weight)

    def starts(self, targets: FloatArray, per_branch: int = PER_BRANCH) -> FloatArray:
        """The table's starts for each target (T, 3) or (T, 4, 4): (T, B * per_branch, n), branch
        by branch, nearest first; NaN (skipped by the solver) for a branch the table lacks."""
        points = features(targets, self.rotation_weight_m)
        # every core, unless this is already one of the evaluator's threads
        workers = thread_count() if spread(len(points), PARALLEL_QUERIES) else 1
        out = np.full((len(points), len(self.by_branch), per_branch, self.q.shape[1]), np.nan)
        for b, (tree, rows) in enumerate(self.by_branch):
            if tree is not None and len(points) and per_branch:
                _, nearest = tree.query(  # type: ignore[attr-defined]
                    points, k=per_branch, eps=APPROXIMATION, workers=workers
                )
                out[:, b] = self.q[rows[nearest.reshape(len(points), per_branch)]]
        return out.reshape(len(points), -1, self.q.shape[1])
