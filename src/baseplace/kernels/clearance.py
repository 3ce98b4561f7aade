"""Clearance of an arm's cycle in a cell: every move checked along its whole path.

A move's joint path ``q(u) = q0 + delta s(u)`` is checked by conservative advancement, feature by
feature (a capsule against the cell, or a pair of capsules; :mod:`.contact` measures them): if a
feature's distance at both ends of an interval of the path is ``d0, d1`` and its two sides cannot
approach each other (or part) by more than ``L`` along the interval, its distance anywhere inside
is at least ``(d0 + d1 - L) / 2``: at a share ``s`` of the travel it is at least ``d0 - s L`` and
at least ``d1 - (1 - s) L``, and the larger of two numbers is at least their mean. An interval
where that bound is below a feature's margin (the clearance; 0 between links) is split in two,
where the path is halfway, until the bound passes, a sample comes closer than the margin (a
contact), or ``L`` is within :func:`resolution` (twice the margin, at least :data:`RESOLUTION_M`:
both ends pass, so the feature cannot come nearer than its margin less half of that, i.e. never
into contact). ``L`` is the sum over joints of the
joint's travel along the interval times :func:`motion_weights`, so no sampling step has to be
guessed.

Distances are computed lazily: at a sample, a capsule further than :data:`~.contact.EXACT_BAND_M`
beyond its margin from everything gets only a cheap lower bound, made exact when an interval
fails on it. Contacts and near misses are exact; a large clearance may be reported as "at least".

Every function here is compiled and serial; the evaluator spreads chunks over threads.
"""

from __future__ import annotations

import numba
import numpy as np

from .chain import PRISMATIC, FloatArray
from .contact import (
    EXACT_BAND_M,
    NOTHING,
    SELF,
    CellArrays,
    body_poses,
    capsule_distance,
    capsule_ends,
    in_frame,
    pair_distance,
)
from .distance import point_shape_distance_v

#: The least travel below which an interval of a path is not split further [m] (with a
#: clearance, twice the clearance: :func:`resolution`).
RESOLUTION_M = 1e-3
#: The path parameter lives on a grid of 2**DEPTH steps per move, so intervals split exactly.
DEPTH = 14
#: Pieces a move is cut into before any interval is checked, at equal shares of its progress (the
#: points a split would reach at the second level anyway). With 4, not 2, the UR5e palletizing
#: cycle beside two meshes, whose contacts lie a quarter to three quarters of the way along a
#: move, is checked in 33% less time; Example 3's cell and ten primitives take the same (3 and 6
#: pieces were no faster; 8 slower).
_FIRST_PIECES = 4
#: Moves whose first samples are all looked at before any of them is refined, so that a contact
#: in a later move shows before the earlier moves are checked finely. On the UR5e palletizing
#: cycle beside two meshes, 92% of the contacts were in the second move, near its middle.
_SCREENED_MOVES = 8
#: Samples kept alive at once: the first samples of the screened moves, and a depth-first split's
#: (two per level).
_SLOTS = _SCREENED_MOVES * (_FIRST_PIECES + 1) + 2 * DEPTH + 8

Chain4 = tuple[FloatArray, FloatArray, np.ndarray, FloatArray]
#: Per slot of samples: feature distances (F,), what each capsule nears (C,), which capsules hold a
#: lazy bound (C,), which hold any bound (C,), and the capsules' world ends (C, 2, 3).
Store = tuple[FloatArray, np.ndarray, np.ndarray, np.ndarray, FloatArray]
Capsules5 = tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray]
#: :func:`workspace`'s arrays.
Workspace = tuple[
    Store, FloatArray, np.ndarray, np.ndarray, np.ndarray, FloatArray, FloatArray, FloatArray,
    FloatArray, FloatArray, FloatArray, FloatArray, np.ndarray,
]  # fmt: skip


@numba.njit(cache=True, nogil=True)
def resolution(margin_m: float) -> float:
    """Travel below which an interval is not split [m]: twice the margin (a contact can hide
    only inside the clearance, never through it), and at least :data:`RESOLUTION_M`."""
    return max(2.0 * margin_m, RESOLUTION_M)


@numba.njit(cache=True, nogil=True)
def _halfway(progress: FloatArray, k0: int, k1: int) -> int:
    """The grid step between ``k0`` and ``k1`` (apart by 2 or more) where the path is halfway in
    its progress, so that both halves travel alike: the profile moves slowly at its ends."""
    target = 0.5 * (progress[k0] + progress[k1])
    k = k0 + int(np.searchsorted(progress[k0 : k1 + 1], target))
    return min(max(k, k0 + 1), k1 - 1)


@numba.njit(cache=True, nogil=True)
def _yaw_frame(base: FloatArray, rotation: FloatArray, origin: FloatArray) -> None:
    """World rotation and origin of a base ``x, y, z[, yaw]``, into ``rotation`` (3, 3) and
    ``origin`` (3,)."""
    c, s = (np.cos(base[3]), np.sin(base[3])) if base.shape[0] == 4 else (1.0, 0.0)
    rotation[:] = 0.0
    rotation[0, 0], rotation[0, 1], rotation[1, 0], rotation[1, 1], rotation[2, 2] = c, -s, s, c, 1.0
    origin[0], origin[1], origin[2] = base[0], base[1], base[2]


@numba.njit(cache=True, nogil=True)
def _failing(distance: FloatArray, s0: int, s1: int, travel: FloatArray, margin: FloatArray) -> int:
    """The first feature not settled on an interval, or -1: the feature distances at its ends
    (slots ``s0, s1`` of ``distance``) and the most its two sides can approach each other along
    it, ``travel`` (F,). A feature is settled when it cannot come closer than its margin inside,
    or when its travel is within :func:`resolution`."""
    for f in range(travel.shape[0]):
        lowest = 0.5 * (distance[s0, f] + distance[s1, f] - travel[f])
        if lowest < margin[f] and travel[f] > resolution(margin[f]):
            return f
    return -1


@numba.njit(cache=True, nogil=True)
def _measure(
    slot: int,
    refine: int,
    store: Store,
    radius: FloatArray,
    on_floor: np.ndarray,
    cell: CellArrays,
    margin: FloatArray,
    inside_too: bool,
    hints: np.ndarray,
) -> None:
    """Fill a slot's feature distances from its capsule ends (``refine < 0``: every feature,
    lazily), or make capsule ``refine``'s exact."""
    distance, nearest, lazy, bounded, ends = store
    n_capsules = ends.shape[1]
    pairs = cell[6]
    at = ends[slot]
    if refine >= 0:
        c = refine
        distance[slot, c], nearest[slot, c], bounded[slot, c] = capsule_distance(
            c, at, radius, on_floor, cell, np.inf, margin[c] + EXACT_BAND_M, inside_too, hints
        )
        lazy[slot, c] = False
        return
    for c in range(n_capsules):
        sure = margin[c] + EXACT_BAND_M
        distance[slot, c], nearest[slot, c], bounded[slot, c] = capsule_distance(
            c, at, radius, on_floor, cell, sure, sure, inside_too, hints
        )
        lazy[slot, c] = bounded[slot, c]
    for s in range(pairs.shape[0]):
        distance[slot, n_capsules + s] = pair_distance(at, radius, pairs[s, 0], pairs[s, 1])


@numba.njit(cache=True, nogil=True)
def _tightest(
    slot: int,
    store: Store,
    margin: FloatArray,
    below: float,
    radius: FloatArray,
    on_floor: np.ndarray,
    cell: CellArrays,
    inside_too: bool,
    hints: np.ndarray,
) -> tuple[float, float, int, int, bool]:
    """The feature of a slot nearest its margin: its distance less the margin, its distance, its
    capsule, what it nears (``SELF - c`` for capsule ``c``) and whether that is a bound. A lazy
    bound that comes out nearest, below ``below`` (the best of the path so far), is made exact
    first, so that what is reported is a distance wherever one can be."""
    distance, nearest, lazy, bounded, ends = store
    n_capsules = ends.shape[1]
    while True:
        f = 0
        for g in range(1, distance.shape[1]):
            if distance[slot, g] - margin[g] < distance[slot, f] - margin[f]:
                f = g
        slack = distance[slot, f] - margin[f]
        if not (f < n_capsules and lazy[slot, f] and slack < below):
            break
        _measure(slot, f, store, radius, on_floor, cell, margin, inside_too, hints)
    pairs = cell[6]
    if f < n_capsules:
        return slack, distance[slot, f], f, nearest[slot, f], bounded[slot, f]
    return slack, distance[slot, f], pairs[f - n_capsules, 0], SELF - pairs[f - n_capsules, 1], False


@numba.njit(cache=True, nogil=True)
def _sample(
    slot: int,
    q: FloatArray,
    start: bool,
    best_slack: float,
    store: Store,
    arm: tuple[Chain4, Capsules5, FloatArray, FloatArray, FloatArray, FloatArray],
    margin: FloatArray,
    cell: CellArrays,
    hints: np.ndarray,
) -> tuple[float, float, int, int, bool]:
    """Place the arm at joint positions ``q`` (n,), fill ``slot`` with its features' distances,
    and return :func:`_tightest` of it (``start``: the move's first pose)."""
    chain, capsules, rotation, origin, poses_r, poses_t = arm
    body, a, b, radius, on_floor = capsules
    body_poses(chain[0], chain[1], chain[2], chain[3], rotation, origin, q, poses_r, poses_t)
    capsule_ends(poses_r, poses_t, body, a, b, store[4][slot])
    _measure(slot, -1, store, radius, on_floor, cell, margin, start, hints)
    return _tightest(slot, store, margin, best_slack, radius, on_floor, cell, start, hints)


@numba.njit(cache=True, nogil=True)
def _pose(q_start: FloatArray, delta: FloatArray, m: int, s: float, q: FloatArray) -> FloatArray:
    """Move ``m``'s joint positions at progress ``s``, into ``q``."""
    for j in range(q.shape[0]):
        q[j] = q_start[m, j] + delta[m, j] * s
    return q


@numba.njit(cache=True, nogil=True)
def workspace(n: int, n_capsules: int, n_features: int, n_obstacles: int) -> Workspace:
    """The scratch arrays of :func:`cycle_clearance`, made once per batch of cycles: per slot of
    samples the :data:`Store` and its path parameter; the mesh hints (C, O); each slot's users;
    the stack of intervals; joint positions, body poses, the base's frame, each feature's sweep
    and travel, and which obstacles are within reach."""
    store = (
        np.empty((_SLOTS, n_features)),
        np.empty((_SLOTS, n_capsules), dtype=np.int64),
        np.zeros((_SLOTS, n_capsules), dtype=np.bool_),
        np.zeros((_SLOTS, n_capsules), dtype=np.bool_),
        np.empty((_SLOTS, n_capsules, 2, 3)),
    )
    return (
        store,
        np.zeros(_SLOTS),
        np.full((n_capsules, n_obstacles), -1, dtype=np.int64),
        np.zeros(_SLOTS, dtype=np.int64),
        np.empty((_SLOTS, 4), dtype=np.int64),
        np.empty(n),
        np.empty((n + 1, 3, 3)),
        np.empty((n + 1, 3)),
        np.empty((3, 3)),
        np.empty(3),
        np.empty(n_features),
        np.empty(n_features),
        np.zeros(n_obstacles, dtype=np.bool_),
    )


@numba.njit(cache=True, nogil=True)
def cycle_clearance(
    base: FloatArray,
    q_start: FloatArray,
    delta: FloatArray,
    progress: FloatArray,
    weights: FloatArray,
    margin: FloatArray,
    chain: Chain4,
    capsules: Capsules5,
    cell: CellArrays,
    reach_m: float,
    work: Workspace,
) -> tuple[bool, float, int, int, int, float, bool]:
    """Check every move of a cycle at one base (see the module's notes), in ``work``
    (:func:`workspace`).

    Parameters
    ----------
    base : ndarray, shape (3,) or (4,)
    q_start, delta : ndarray, shape (M, n)
        Start and travel of every joint in every move.
    progress : ndarray, shape (2**DEPTH + 1,)
        The profile's ``s(u)`` on the grid of the path parameter.
    weights : ndarray, shape (C + S, n)
        How far a unit of each joint's travel can bring each feature's two sides together
        (:func:`motion_weights`) [m per rad or m per m].
    margin : ndarray, shape (C + S,)
        The distance below which each feature counts as touching [m].
    reach_m : float
        No point of the arm is further than this from the base's origin: obstacles beyond it are
        left out.

    Returns
    -------
    hit, distance_m, capsule, other, move, u, bound
        Whether some feature comes closer than its margin; the distance of the sample nearest
        to its margin (the contact's, for a hit), the capsule and what it nears, the move, the
        path parameter, and whether that distance is only a lower bound.
    """
    n_moves, n = q_start.shape
    store, slot_u, hints, users, stack, q, poses_r, poses_t, rotation, origin, sweep, travel, active = work
    _yaw_frame(base, rotation, origin)
    kind, size, rot, pos, _, floor_z, pairs, root, vertices, triangles, tree = cell
    here = (origin[0], origin[1], origin[2])
    for o in range(kind.shape[0]):
        shape = (size[o, 0], size[o, 1], size[o, 2])
        active[o] = point_shape_distance_v(kind[o], shape, in_frame(rot, pos, o, here)) < reach_m
    local_cell = (kind, size, rot, pos, active, floor_z, pairs, root, vertices, triangles, tree)
    n_capsules, n_features = capsules[0].shape[0], weights.shape[0]
    hints[:] = -1  # nearest mesh triangles: none yet at this base
    users[:] = 0  # intervals on the stack (or a screened move) using a slot
    arm = (chain, capsules, rotation, origin, poses_r, poses_t)
    best = (np.inf, np.inf, -1, NOTHING, -1, 0.0, False)
    steps = progress.shape[0] - 1
    # each move's first samples: its ends and the points that cut its progress into equal shares
    first_k = np.zeros(_FIRST_PIECES + 1, dtype=np.int64)
    for piece in range(1, _FIRST_PIECES):
        k = int(np.searchsorted(progress, piece / _FIRST_PIECES))
        first_k[piece] = min(max(k, 1), steps - 1)
    first_k[_FIRST_PIECES] = steps
    per_move = _FIRST_PIECES + 1

    for block in range(0, n_moves, _SCREENED_MOVES):
        moves = range(block, min(block + _SCREENED_MOVES, n_moves))
        for m in moves:  # the block's first samples, all looked at before any move is refined
            for piece in range(per_move):
                slot, k = (m - block) * per_move + piece, first_k[piece]
                slot_u[slot] = k / steps
                users[slot] = 1  # kept for the move's refinement
                _pose(q_start, delta, m, progress[k], q)
                slack, d, c, o, bound = _sample(
                    slot, q, k == 0, best[0], store, arm, margin, local_cell, hints
                )
                if slack < best[0]:
                    best = (slack, d, c, o, m, slot_u[slot], bound)
                if slack < 0:
                    return True, d, c, o, m, slot_u[slot], False
        for m in moves:
            for f in range(n_features):  # how far each feature's sides can approach over the move
                sweep[f] = 0.0
                for j in range(n):
                    sweep[f] += abs(delta[m, j]) * weights[f, j]
            first = (m - block) * per_move
            top = -1
            for piece in range(_FIRST_PIECES - 1, -1, -1):  # the first piece on top
                top += 1
                stack[top, 0], stack[top, 1] = first_k[piece], first_k[piece + 1]
                stack[top, 2], stack[top, 3] = first + piece, first + piece + 1
                users[first + piece] += 1
                users[first + piece + 1] += 1
            for piece in range(per_move):
                users[first + piece] -= 1  # now held by the intervals alone
            while top >= 0:
                k0, k1, s0, s1 = stack[top]
                top -= 1
                share = progress[k1] - progress[k0]
                for f in range(n_features):
                    travel[f] = share * sweep[f]
                split = False
                while k1 - k0 >= 2:
                    f = _failing(store[0], s0, s1, travel, margin)
                    if f < 0:
                        break
                    if f < n_capsules and (store[2][s0, f] or store[2][s1, f]):
                        for end in (s0, s1):  # a lazy bound failed: make it exact and look again
                            if store[2][end, f]:
                                start = slot_u[end] == 0.0
                                radius, on_floor = capsules[3], capsules[4]
                                _measure(end, f, store, radius, on_floor, local_cell, margin, start, hints)
                                look = (radius, on_floor, local_cell, start, hints)
                                slack, d, c, o, bound = _tightest(end, store, margin, best[0], *look)
                                if slack < best[0]:
                                    best = (slack, d, c, o, m, slot_u[end], bound)
                                if slack < 0:
                                    return True, d, c, o, m, slot_u[end], False
                        continue
                    split = True
                    break
                if split:
                    km = _halfway(progress, k0, k1)
                    sm = int(np.argmin(users))  # a free slot: no interval on the stack uses it
                    slot_u[sm] = km / steps
                    _pose(q_start, delta, m, progress[km], q)
                    slack, d, c, o, bound = _sample(
                        sm, q, False, best[0], store, arm, margin, local_cell, hints
                    )
                    if slack < best[0]:
                        best = (slack, d, c, o, m, slot_u[sm], bound)
                    if slack < 0:
                        return True, d, c, o, m, slot_u[sm], False
                    for lo, hi, e0, e1 in ((km, k1, sm, s1), (k0, km, s0, sm)):
                        top += 1
                        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = lo, hi, e0, e1
                        users[e0] += 1
                        users[e1] += 1
                users[s0] -= 1  # the interval just handled no longer needs its ends
                users[s1] -= 1
    return False, best[1], best[2], best[3], best[4], best[5], best[6]


def motion_weights(
    joint_translation: FloatArray,
    joint_type: np.ndarray,
    capsule_body: np.ndarray,
    capsule_a: FloatArray,
    capsule_b: FloatArray,
    capsule_radius: FloatArray,
    prismatic_travel_m: FloatArray,
    self_pairs: np.ndarray,
) -> tuple[FloatArray, float]:
    """How far a unit of each joint's travel can bring each feature's two sides together,
    (C + S, n), and how far from the base's origin any point of the capsules can be [m].

    For a capsule against the cell and revolute joint ``j`` that carries it: an upper bound on the
    distance of any of its points from the joint's axis, the lengths of the links in between plus
    the capsule's far end and radius (``prismatic_travel_m`` (n,) adds each prismatic joint's
    largest extension); 1 for a prismatic joint (a metre of travel moves it a metre); 0 for a
    joint that does not carry it. For a self pair, the joints between the two bodies only, with
    the weights of the capsule further out: the rest moves both alike.
    """
    n = len(joint_type)
    links = np.linalg.norm(joint_translation, axis=-1) + prismatic_travel_m  # (n,)
    far = np.maximum(np.linalg.norm(capsule_a, axis=-1), np.linalg.norm(capsule_b, axis=-1)) + capsule_radius
    capsule_weights = np.zeros((len(capsule_body), n))
    for c, body in enumerate(capsule_body):
        for j in range(body):  # joints 0..body-1 carry body `body`
            capsule_weights[c, j] = 1.0 if joint_type[j] == PRISMATIC else links[j + 1 : body].sum() + far[c]
    pair_weights = np.zeros((len(self_pairs), n))
    for s, (c1, c2) in enumerate(self_pairs):
        inner, outer = sorted((int(c1), int(c2)), key=lambda c: int(capsule_body[c]))
        between = np.arange(n) >= capsule_body[inner]
        pair_weights[s] = np.where(between, capsule_weights[outer], 0.0)
    from_base = max((links[:body].sum() + far[c] for c, body in enumerate(capsule_body)), default=0.0)
    return np.concatenate([capsule_weights, pair_weights]), float(from_base)


@numba.njit(cache=True, nogil=True)
def cycles_clearance(
    bases: FloatArray,
    q_start: FloatArray,
    delta: FloatArray,
    progress: FloatArray,
    weights: FloatArray,
    margin: FloatArray,
    chain: Chain4,
    capsules: Capsules5,
    cell: CellArrays,
    reach_m: float,
) -> tuple[np.ndarray, FloatArray, np.ndarray, np.ndarray, np.ndarray, FloatArray, np.ndarray]:
    """:func:`cycle_clearance` of P pairs: bases (P, d), ``q_start`` and ``delta`` (P, M, n); the
    seven results as arrays (P,)."""
    p = bases.shape[0]
    hit, bound = np.zeros(p, dtype=np.bool_), np.zeros(p, dtype=np.bool_)
    distance, u = np.empty(p), np.empty(p)
    capsule, other, move = (
        np.empty(p, dtype=np.int64),
        np.empty(p, dtype=np.int64),
        np.empty(p, dtype=np.int64),
    )
    work = workspace(q_start.shape[2], capsules[0].shape[0], weights.shape[0], cell[0].shape[0])
    for i in range(p):
        hit[i], distance[i], capsule[i], other[i], move[i], u[i], bound[i] = cycle_clearance(
            bases[i], q_start[i], delta[i], progress, weights, margin, chain, capsules, cell, reach_m, work
        )
    return hit, distance, capsule, other, move, u, bound
