"""Clearance of an arm's cycle in a cell: link capsules against obstacles, the floor and each other.

The arm's collision geometry is a set of capsules (a segment and a radius) fixed in its bodies;
the obstacles are boxes, spheres, cylinders (:mod:`.distance`) and closed meshes (:mod:`.mesh`).
A move's joint path ``q(u) = q0 + delta s(u)`` is checked by conservative advancement, feature by
feature (a capsule against the cell, or a pair of capsules): if a feature's distance at both ends
of an interval of the path is ``d0, d1`` and its two sides cannot approach each other by more
than ``L`` along the interval, its distance anywhere inside is at least ``min(d0, d1) - L / 2``.
An interval where that bound is below a feature's margin (the clearance; 0 between links) is
split in two until the bound passes, a sample comes closer than the margin (a contact), or ``L``
is within :func:`resolution` (twice the margin, at least :data:`RESOLUTION_M`: both ends pass, so
the feature cannot come nearer than its margin less half of that, i.e. never into contact). ``L``
is the sum over joints of the joint's travel along the interval times :func:`motion_weights`, so
no sampling step has to be guessed.

Every function here is compiled and serial; the evaluator spreads chunks over threads.
"""

from __future__ import annotations

import numba
import numpy as np

from .chain import PRISMATIC, FloatArray
from .distance import point_shape_distance, segment_segment_distance, segment_shape_distance, to_frame
from .mesh import Tree, segment_solid_distance

#: The least travel below which an interval of a path is not split further [m] (with a
#: clearance, twice the clearance: :func:`resolution`).
RESOLUTION_M = 1e-3
#: Distances within this of a feature's margin are always exact [m]; beyond it a cheap lower
#: bound may stand in for one (and a reported clearance there is "at least").
EXACT_BAND_M = 0.05
#: The path parameter lives on a grid of 2**DEPTH steps per move, so intervals split exactly.
DEPTH = 14
#: The cell as the kernels take it: obstacles' shape codes (O,), sizes (O, 3), rotations (O, 3, 3),
#: centres (O, 3), which are active (O,), the floor's height (NaN: none), the self pairs (S, 2),
#: each obstacle's mesh root node (O,; -1: a primitive), and every mesh's vertices (V, 3),
#: triangles (T, 3) and tree (:func:`.mesh.join_trees`), all in their obstacle's frame.
CellArrays = tuple[
    np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray, float, np.ndarray,
    np.ndarray, FloatArray, np.ndarray, Tree,
]  # fmt: skip
#: ``other`` codes of a contact that is not an obstacle (obstacles are 0, 1, ...).
FLOOR = -1
SELF = -2  # self-contact with capsule c is coded SELF - c
NOTHING = -(2**40)  # no geometry within reach: the clearance is +inf


@numba.njit(cache=True, nogil=True)
def body_poses(
    joint_rotation: FloatArray,
    joint_translation: FloatArray,
    joint_type: np.ndarray,
    joint_offset: FloatArray,
    base_rotation: FloatArray,
    base_translation: FloatArray,
    q: FloatArray,
    rotation: FloatArray,
    translation: FloatArray,
) -> None:
    """World poses of body 0 (the base) and bodies 1..n at joint positions ``q`` (n,), into
    ``rotation`` (n + 1, 3, 3) and ``translation`` (n + 1, 3): the chain's placement, then the
    joint's motion about or along its local z. Written out element by element: it runs at every
    sample of every path, where a small matrix product's call costs more than its arithmetic."""
    rotation[0] = base_rotation
    translation[0] = base_translation
    for i in range(q.shape[0]):
        x = q[i] + joint_offset[i]
        c, s = np.cos(x), np.sin(x)
        prismatic = joint_type[i] == PRISMATIC
        for row in range(3):
            p = translation[i, row]
            for k in range(3):
                p += rotation[i, row, k] * joint_translation[i, k]
            placed = (0.0, 0.0, 0.0)
            r0 = rotation[i, row, 0] * joint_rotation[i, 0, 0] + rotation[i, row, 1] * joint_rotation[i, 1, 0]
            r0 += rotation[i, row, 2] * joint_rotation[i, 2, 0]
            r1 = rotation[i, row, 0] * joint_rotation[i, 0, 1] + rotation[i, row, 1] * joint_rotation[i, 1, 1]
            r1 += rotation[i, row, 2] * joint_rotation[i, 2, 1]
            r2 = rotation[i, row, 0] * joint_rotation[i, 0, 2] + rotation[i, row, 1] * joint_rotation[i, 1, 2]
            r2 += rotation[i, row, 2] * joint_rotation[i, 2, 2]
            placed = (r0, r1, r2)
            if prismatic:
                rotation[i + 1, row, 0], rotation[i + 1, row, 1] = placed[0], placed[1]
                p += placed[2] * x
            else:  # turned by x about the local z
                rotation[i + 1, row, 0] = placed[0] * c + placed[1] * s
                rotation[i + 1, row, 1] = placed[1] * c - placed[0] * s
            rotation[i + 1, row, 2] = placed[2]
            translation[i + 1, row] = p


@numba.njit(cache=True, nogil=True)
def _capsule_ends(
    rotation: FloatArray,
    translation: FloatArray,
    body: np.ndarray,
    a: FloatArray,
    b: FloatArray,
    ends: FloatArray,
) -> None:
    """Both ends of every capsule in the world (C, 2, 3) from the bodies' poses."""
    for c in range(body.shape[0]):
        i = body[c]
        for row in range(3):
            pa = pb = translation[i, row]
            for k in range(3):
                pa += rotation[i, row, k] * a[c, k]
                pb += rotation[i, row, k] * b[c, k]
            ends[c, 0, row], ends[c, 1, row] = pa, pb


@numba.njit(cache=True, nogil=True)
def _into_frame(rotation: FloatArray, translation: FloatArray, p: FloatArray, out: FloatArray) -> None:
    """:func:`~.distance.to_frame` into ``out`` (3,): no allocation at every sample."""
    x, y, z = p[0] - translation[0], p[1] - translation[1], p[2] - translation[2]
    for i in range(3):
        out[i] = rotation[0, i] * x + rotation[1, i] * y + rotation[2, i] * z


@numba.njit(cache=True, nogil=True)
def feature_distances(
    ends: FloatArray,
    radius: FloatArray,
    on_floor: np.ndarray,
    cell: CellArrays,
    distance: FloatArray,
    nearest: np.ndarray,
    enough: FloatArray,
    inside_too: bool,
    margin: FloatArray,
    loose: np.ndarray,
) -> None:
    """The distance of every *feature* at one pose, into ``distance`` (C + S,): for each capsule
    (world ends (C, 2, 3)) the nearest of the active obstacles and the floor (the floor only for
    capsules ``on_floor``), then for each self pair (S, 2) its two capsules; ``nearest`` (C,) gets
    what each capsule nears (an obstacle's index, :data:`FLOOR`, or :data:`NOTHING`).

    An obstacle is first bounded by the sphere holding the capsule: it is left out when that
    bound is beyond the capsule's best so far, and the bound stands in for the distance when it
    is at least ``enough`` (C,) (a distance no interval of the move can fall short of). Below
    that, and always for the floor, self pairs and within :data:`EXACT_BAND_M` of the margin, the
    distance is exact; ``loose`` (C,) says which capsules got a bound. A mesh's distance is
    to its surface; ``inside_too`` also asks whether a capsule lies inside it (negative), which
    the first sample of each move needs: along a path whose samples pass, no capsule crosses a
    surface, so one that starts outside stays out. Far from a mesh (beyond its ``margin`` (C + S,))
    the distance may be a lower bound (:func:`.mesh.segment_mesh_distance`)."""
    kind, size, rotation, translation, active, floor_z, pairs, root, vertices, triangles, tree = cell
    n_capsules = ends.shape[0]
    local = np.empty((3, 3))  # the capsule's centre and ends in an obstacle's frame
    for c in range(n_capsules):
        best, code, bounded = np.inf, NOTHING, False
        # beyond this a lower bound serves as well as the distance (and is reported as one)
        sure = max(enough[c], margin[c] + EXACT_BAND_M)
        if on_floor[c] and np.isfinite(floor_z):
            best, code = min(ends[c, 0, 2], ends[c, 1, 2]) - floor_z - radius[c], FLOOR
        half = 0.0
        for k in range(3):
            local[2, k] = 0.5 * (ends[c, 0, k] + ends[c, 1, k])  # the bounding sphere's centre
            half += (ends[c, 1, k] - ends[c, 0, k]) ** 2
        reach = 0.5 * np.sqrt(half) + radius[c]
        for o in range(kind.shape[0]):
            if not active[o]:
                continue
            rot, pos = rotation[o], translation[o]
            _into_frame(rot, pos, local[2], local[0])
            bound = point_shape_distance(kind[o], size[o], local[0]) - reach
            if bound >= best:
                continue  # the bounding sphere is further than the best already
            if bound >= sure:
                best, code, bounded = bound, o, True
                continue
            _into_frame(rot, pos, ends[c, 0], local[0])
            _into_frame(rot, pos, ends[c, 1], local[1])
            if root[o] >= 0:  # nothing nearer than the best so far, or than enough, is worth finding
                far = min(best, sure) + radius[c]
                exact_below = margin[c] + EXACT_BAND_M + radius[c]
                args = (vertices, triangles, tree, root[o], inside_too, far, exact_below)
                d = segment_solid_distance(local[0], local[1], *args)
                if d - radius[c] < best:
                    best, code, bounded = d - radius[c], o, d > exact_below
                continue
            d = segment_shape_distance(kind[o], size[o], local[0], local[1])[0]
            if d - radius[c] < best:
                best, code, bounded = d - radius[c], o, False
        distance[c], nearest[c], loose[c] = best, code, bounded
    for s in range(pairs.shape[0]):
        c1, c2 = pairs[s, 0], pairs[s, 1]
        d = segment_segment_distance(ends[c1, 0], ends[c1, 1], ends[c2, 0], ends[c2, 1])[0]
        distance[n_capsules + s] = d - radius[c1] - radius[c2]


@numba.njit(cache=True, nogil=True)
def _sample(
    q_start: FloatArray,
    delta: FloatArray,
    s: float,
    chain: tuple[FloatArray, FloatArray, np.ndarray, FloatArray],
    base: tuple[FloatArray, FloatArray],
    capsules: tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray],
    cell: CellArrays,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray, np.ndarray, FloatArray, np.ndarray],
    margin: FloatArray,
    distance: FloatArray,
) -> tuple[float, float, int, int, bool]:
    """:func:`feature_distances` at the point ``s`` of the path (the profile's progress, 0..1),
    into ``distance``. Returns, for the feature nearest its margin (F,), the distance less the
    margin, the distance, its capsule and what it nears (``SELF - c`` for capsule ``c``)."""
    q, rotation, translation, ends, nearest, enough, loose = work
    for j in range(q.shape[0]):
        q[j] = q_start[j] + delta[j] * s
    body_poses(chain[0], chain[1], chain[2], chain[3], base[0], base[1], q, rotation, translation)
    body, a, b, radius, on_floor = capsules
    _capsule_ends(rotation, translation, body, a, b, ends)
    feature_distances(ends, radius, on_floor, cell, distance, nearest, enough, s == 0.0, margin, loose)
    f = 0
    for g in range(1, distance.shape[0]):
        if distance[g] - margin[g] < distance[f] - margin[f]:
            f = g
    n_capsules = ends.shape[0]
    if f < n_capsules:
        return distance[f] - margin[f], distance[f], f, nearest[f], loose[f]
    pair = cell[6][f - n_capsules]
    return distance[f] - margin[f], distance[f], pair[0], SELF - pair[1], False


@numba.njit(cache=True, nogil=True)
def _yaw_frame(base: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World rotation and origin of a base ``x, y, z[, yaw]``."""
    rotation = np.eye(3)
    if base.shape[0] == 4:
        c, s = np.cos(base[3]), np.sin(base[3])
        rotation[0, 0], rotation[0, 1], rotation[1, 0], rotation[1, 1] = c, -s, s, c
    return rotation, base[:3].copy()


@numba.njit(cache=True, nogil=True)
def _passes(d0: FloatArray, d1: FloatArray, travel: FloatArray, margin: FloatArray) -> bool:
    """Whether every feature is settled on an interval: ends ``d0, d1`` and the most its two sides
    can approach each other along it, ``travel`` (F,). A feature is settled when it cannot come
    closer than its margin inside, or when its travel is within :func:`resolution` (its ends pass,
    so it cannot come nearer than its margin less half of that: never into contact)."""
    for f in range(travel.shape[0]):
        if min(d0[f], d1[f]) - 0.5 * travel[f] < margin[f] and travel[f] > resolution(margin[f]):
            return False
    return True


@numba.njit(cache=True, nogil=True)
def resolution(margin_m: float) -> float:
    """Travel below which an interval is not split [m]: twice the margin (a contact can hide
    only inside the clearance, never through it), and at least :data:`RESOLUTION_M`."""
    return max(2.0 * margin_m, RESOLUTION_M)


@numba.njit(cache=True, nogil=True)
def cycle_clearance(
    base: FloatArray,
    q_start: FloatArray,
    delta: FloatArray,
    progress: FloatArray,
    weights: FloatArray,
    margin: FloatArray,
    chain: tuple[FloatArray, FloatArray, np.ndarray, FloatArray],
    capsules: tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray],
    cell: CellArrays,
    reach_m: float,
) -> tuple[bool, float, int, int, int, float, bool]:
    """Check every move of a cycle at one base (see the module's notes).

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
        path parameter, and whether that distance is only a lower bound (beyond
        :data:`EXACT_BAND_M` of the margin).
    """
    n_moves, n = q_start.shape
    rotation, origin = _yaw_frame(base)
    kind, size, rot, pos, _, floor_z, pairs, root, vertices, triangles, tree = cell
    active = np.zeros(kind.shape[0], dtype=np.bool_)
    for o in range(kind.shape[0]):
        active[o] = point_shape_distance(kind[o], size[o], to_frame(rot[o], pos[o], origin)) < reach_m
    local_cell = (kind, size, rot, pos, active, floor_z, pairs, root, vertices, triangles, tree)
    n_capsules, n_features = capsules[0].shape[0], weights.shape[0]
    nearest = np.empty(n_capsules, dtype=np.int64)
    enough = np.empty(n_capsules)
    loose = np.zeros(n_capsules, dtype=np.bool_)
    work = (
        np.empty(n),
        np.empty((n + 1, 3, 3)),
        np.empty((n + 1, 3)),
        np.empty((n_capsules, 2, 3)),
        nearest,
        enough,
        loose,
    )
    frame = (rotation, origin)
    best = (np.inf, np.inf, -1, NOTHING, -1, 0.0, False)
    steps = progress.shape[0] - 1
    # a depth-first split keeps at most DEPTH + 2 intervals and their end samples alive
    slots = 2 * DEPTH + 8
    sampled = np.empty((slots, n_features))
    users = np.zeros(slots, dtype=np.int64)
    stack = np.empty((slots, 4), dtype=np.int64)  # k0, k1, slot of k0, slot of k1
    sweep, travel = np.empty(n_features), np.empty(n_features)
    for m in range(n_moves):
        for f in range(n_features):  # how far each feature's sides can approach over the move
            sweep[f] = 0.0
            for j in range(n):
                sweep[f] += abs(delta[m, j]) * weights[f, j]
        for c in range(n_capsules):  # beyond this, a distance passes every interval of the move
            enough[c] = margin[c] + 0.5 * sweep[c]
        users[:] = 0
        for slot, u in ((0, 0.0), (1, 1.0)):
            args = (chain, frame, capsules, local_cell, work, margin, sampled[slot])
            slack, d, c, o, bound = _sample(q_start[m], delta[m], u, *args)
            if slack < best[0]:
                best = (slack, d, c, o, m, u, bound)
            if slack < 0:
                return True, d, c, o, m, u, False
        stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = 0, steps, 0, 1
        users[0], users[1] = 1, 1
        top = 0
        while top >= 0:
            k0, k1, s0, s1 = stack[top]
            top -= 1
            share = progress[k1] - progress[k0]
            for f in range(n_features):
                travel[f] = share * sweep[f]
            if k1 - k0 >= 2 and not _passes(sampled[s0], sampled[s1], travel, margin):
                km = (k0 + k1) // 2
                sm = int(np.argmin(users))  # a free slot: no interval on the stack uses it
                u = km / steps
                args = (chain, frame, capsules, local_cell, work, margin, sampled[sm])
                slack, d, c, o, bound = _sample(q_start[m], delta[m], progress[km], *args)
                if slack < best[0]:
                    best = (slack, d, c, o, m, u, bound)
                if slack < 0:
                    return True, d, c, o, m, u, False
                for lo, hi, a, b in ((km, k1, sm, s1), (k0, km, s0, sm)):
                    top += 1
                    stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = lo, hi, a, b
                    users[a] += 1
                    users[b] += 1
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
def pair_distances(
    q: FloatArray,
    chain: tuple[FloatArray, FloatArray, np.ndarray, FloatArray],
    capsules: tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray],
    pairs: np.ndarray,
) -> FloatArray:
    """Distance between the capsules of every pair (P, 2) at every configuration (S, n), (S, P)
    [m]; negative when they overlap."""
    n = q.shape[1]
    body, a, b, radius, _ = capsules
    rotation, translation = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3))
    ends = np.empty((body.shape[0], 2, 3))
    out = np.empty((q.shape[0], pairs.shape[0]))
    for s in range(q.shape[0]):
        body_poses(
            chain[0], chain[1], chain[2], chain[3], np.eye(3), np.zeros(3), q[s], rotation, translation
        )
        _capsule_ends(rotation, translation, body, a, b, ends)
        for p in range(pairs.shape[0]):
            c1, c2 = pairs[p, 0], pairs[p, 1]
            d = segment_segment_distance(ends[c1, 0], ends[c1, 1], ends[c2, 0], ends[c2, 1])[0]
            out[s, p] = d - radius[c1] - radius[c2]
    return out


@numba.njit(cache=True, nogil=True)
def pedestal_contacts(
    bases: FloatArray, footprint_radius_m: float, cell: CellArrays, margin_m: FloatArray
) -> np.ndarray:
    """For each base (N, 3 | 4), the first solid (O,) that its pedestal comes closer to than the
    solid's margin (O,), or -1.

    The pedestal is the capsule of the footprint's radius around the vertical from the floor up to
    the base (the base point alone when there is no floor); the solids are those of ``cell``.
    """
    kind, size, rotation, translation, _, floor_z, _, root, vertices, triangles, tree = cell
    out = np.full(bases.shape[0], -1, dtype=np.int64)
    for i in range(bases.shape[0]):
        top = bases[i, :3].copy()
        foot = top.copy()
        if np.isfinite(floor_z):
            foot[2] = min(floor_z, top[2])
        for o in range(kind.shape[0]):
            a = to_frame(rotation[o], translation[o], foot)
            b = to_frame(rotation[o], translation[o], top)
            if root[o] >= 0:
                far = margin_m[o] + footprint_radius_m
                d = segment_solid_distance(a, b, vertices, triangles, tree, root[o], True, far, far)
            else:
                d = segment_shape_distance(kind[o], size[o], a, b)[0]
            if d - footprint_radius_m < margin_m[o]:
                out[i] = o
                break
    return out


@numba.njit(cache=True, nogil=True)
def cycles_clearance(
    bases: FloatArray,
    q_start: FloatArray,
    delta: FloatArray,
    progress: FloatArray,
    weights: FloatArray,
    margin: FloatArray,
    chain: tuple[FloatArray, FloatArray, np.ndarray, FloatArray],
    capsules: tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray],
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
    for i in range(p):
        hit[i], distance[i], capsule[i], other[i], move[i], u[i], bound[i] = cycle_clearance(
            bases[i], q_start[i], delta[i], progress, weights, margin, chain, capsules, cell, reach_m
        )
    return hit, distance, capsule, other, move, u, bound
