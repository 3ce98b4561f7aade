"""The arm's collision geometry: capsules fixed in its bodies, and the link pairs checked.

Body 0 is the base (it stands on the floor or its pedestal and is never checked against the
floor); body ``i`` is the one joint ``i`` moves. A robot without stated geometry gets its
*skeleton*: in each body, a capsule from the body's origin along its own x to the foot of the next
joint's offset, and one from there to the next joint (the ``a`` and ``d`` of a modified-DH row),
of one radius per body; the last body's capsules reach the tool point. A body with no length of
its own (the bodies of a spherical wrist) has no capsule: the sphere that ends its parent's
last capsule covers it, if the parent's radius is the larger.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kernels.chain import PRISMATIC, Chain, FloatArray
from ..kernels.contact import pair_distances

#: Radius of a skeleton's capsules when a robot states none [m].
DEFAULT_LINK_RADIUS_M = 0.05
#: Pieces of a skeleton shorter than this are left out [m].
_SHORTEST_M = 1e-3
#: Random configurations sampled to find the link pairs that always or never touch (MoveIt's
#: setup assistant samples too), and the share that counts as "always".
SELF_COLLISION_SAMPLES = 2000
ALWAYS_SHARE = 0.95
#: A pair whose distance changes by less than this over the samples is held rigid by the joints
#: between (a wrist's housings): its capsules' overlap says nothing about a real contact [m].
RIGID_PAIR_M = 0.01


@dataclass(frozen=True, eq=False)
class Capsules:
    """Capsules fixed in the bodies of a chain.

    Attributes
    ----------
    body : ndarray of int, shape (C,)
        Body each capsule is fixed in (0 = base, ``i`` = moved by joint ``i``).
    a, b : ndarray, shape (C, 3)
        Ends of each capsule's segment in its body's frame [m].
    radius : ndarray, shape (C,)
        [m]
    body_names : tuple of str
        Names of bodies ``0..n`` (link names, e.g. ``forearm_link``).
    source : str
        Where the geometry comes from.
    """

    body: NDArray[np.int64]
    a: FloatArray
    b: FloatArray
    radius: FloatArray
    body_names: tuple[str, ...]
    source: str = ""

    def __post_init__(self) -> None:
        c = len(self.body)
        for name, shape in (("a", (c, 3)), ("b", (c, 3)), ("radius", (c,))):
            value = np.array(getattr(self, name), dtype=float).reshape(shape)
            if not np.all(np.isfinite(value)):
                raise ValueError(f"collision capsules: {name} must be finite")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        body = np.array(self.body, dtype=np.int64).reshape(c)
        if np.any(body < 0) or np.any(body >= len(self.body_names)) or np.any(self.radius < 0):
            raise ValueError("collision capsules: a body index or a radius is out of range")
        body.setflags(write=False)
        object.__setattr__(self, "body", body)
        object.__setattr__(self, "body_names", tuple(self.body_names))

    def __len__(self) -> int:
        return len(self.body)

    def arrays(self) -> tuple[NDArray[np.int64], FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
        """Kernel arrays: body, a, b, radius, and which capsules the floor is checked against (all
        but the base's)."""
        return self.body, self.a, self.b, self.radius, np.asarray(self.body > 0, dtype=np.bool_)


def skeleton(chain: Chain, radii: ArrayLike, body_names: tuple[str, ...], source: str) -> Capsules:
    """Capsules along the chain's links (see the module's notes).

    Parameters
    ----------
    chain : Chain
    radii : float or array-like, shape (n + 1,)
        Radius of the capsules of each body [m].
    body_names : tuple of str, length n + 1
    source : str
    """
    n = chain.n_joints
    radius = np.broadcast_to(np.asarray(radii, dtype=float), (n + 1,))
    reaches = [*chain.joint_translation, chain.tool_translation]  # the next joint's offset, per body
    body, a, b, r = [], [], [], []
    for i, end in enumerate(reaches):
        foot = np.array([end[0], 0.0, 0.0])
        pieces = [(np.zeros(3), foot), (foot, np.asarray(end))]
        # a body with no length of its own (a wrist's) is covered by the sphere that ends its
        # parent's last capsule at its origin, with the parent's radius
        kept = [(p, q) for p, q in pieces if np.linalg.norm(q - p) >= _SHORTEST_M]
        if not kept and i == 0:
            kept = [(np.zeros(3), np.zeros(3))]
        for p, q in kept:
            body.append(i)
            a.append(p)
            b.append(q)
            r.append(radius[i])
    return Capsules(np.array(body), np.array(a), np.array(b), np.array(r), body_names, source)


def chain_arrays(chain: Chain) -> tuple[FloatArray, FloatArray, NDArray[np.int64], FloatArray]:
    """The chain as the clearance kernels take it."""
    return chain.joint_rotation, chain.joint_translation, chain.joint_type, chain.joint_offset


def self_collision_pairs(
    chain: Chain,
    capsules: Capsules,
    position_limits: FloatArray,
    ignore: tuple[tuple[str, str], ...] = (),
    check: tuple[tuple[str, str], ...] = (),
    seed: int = 0,
) -> NDArray[np.int64]:
    """The capsule pairs checked against each other, (S, 2).

    Pairs on the same or on adjacent bodies are never checked. Of the rest, those in contact in at
    least :data:`ALWAYS_SHARE` of :data:`SELF_COLLISION_SAMPLES` random configurations within the
    joint ranges (drawn from ``numpy.random.default_rng(seed)``; an unlimited joint over one turn)
    or in none of them are left out, as MoveIt's setup assistant does, and so are pairs whose
    distance changes by less than :data:`RIGID_PAIR_M` over the samples; then the link pairs of
    ``ignore`` are left out and those of ``check`` put back.
    """
    names = capsules.body_names
    for pair in (*ignore, *check):
        for name in pair:
            if name not in names:
                raise ValueError(
                    f"cell self_collision: unknown link {name!r}; the links are {', '.join(names)}"
                )
    body = capsules.body
    candidates = [
        (i, j)
        for i in range(len(body))
        for j in range(i + 1, len(body))
        if abs(int(body[i]) - int(body[j])) >= 2
    ]
    pairs = np.array(candidates, dtype=np.int64).reshape(-1, 2)
    keep = np.ones(len(pairs), dtype=bool)
    if len(pairs):
        low = np.where(np.isfinite(position_limits[:, 0]), position_limits[:, 0], -np.pi)
        high = np.where(np.isfinite(position_limits[:, 1]), position_limits[:, 1], np.pi)
        low = np.where(chain.joint_type == PRISMATIC, np.nan_to_num(position_limits[:, 0]), low)
        rng = np.random.default_rng(seed)
        q = rng.uniform(low, high, size=(SELF_COLLISION_SAMPLES, chain.n_joints))
        distance = pair_distances(q, chain_arrays(chain), capsules.arrays(), pairs)
        share = (distance < 0).mean(axis=0)
        varies = np.ptp(distance, axis=0) >= RIGID_PAIR_M
        keep = (share > 0) & (share < ALWAYS_SHARE) & varies

    def named(p: NDArray[np.int64]) -> frozenset[str]:
        return frozenset((names[body[p[0]]], names[body[p[1]]]))

    ignored = {frozenset(p) for p in ignore}
    checked = {frozenset(p) for p in check}
    keep = np.array(
        [(k and named(p) not in ignored) or named(p) in checked for k, p in zip(keep, pairs, strict=True)]
    )
    return pairs[keep.astype(bool)] if len(pairs) else pairs


def bounding_capsule(points: ArrayLike) -> tuple[FloatArray, FloatArray, float]:
    """A capsule that holds every point (P, 3): its axis the points' principal axis, its radius
    the largest distance from that axis, its segment as short as that radius allows.

    Returns the segment's ends (3,), (3,) and the radius [m]; covering, not minimal.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    centre = p.mean(axis=0)
    spread = p - centre
    axis = np.linalg.eigh(spread.T @ spread)[1][:, -1] if len(p) > 1 else np.array([0.0, 0.0, 1.0])
    along = spread @ axis
    radial = np.linalg.norm(spread - along[:, None] * axis, axis=1)
    radius = float(radial.max(initial=0.0))
    # a point at (along, radial) lies within the radius of the segment [lo, hi] if it lies within
    # the caps: lo <= along + room and hi >= along - room, room = sqrt(r^2 - radial^2)
    room = np.sqrt(np.maximum(radius**2 - radial**2, 0.0))
    lo, hi = float((along + room).min(initial=0.0)), float((along - room).max(initial=0.0))
    if lo > hi:
        lo = hi = 0.5 * (lo + hi)
    return centre + lo * axis, centre + hi * axis, radius


def primitive_capsule(kind: str, size: ArrayLike) -> tuple[FloatArray, FloatArray, float]:
    """A capsule holding a URDF primitive in its own frame: ``box`` (full sizes (3,)), ``cylinder``
    ((radius, length), axis z) or ``sphere`` ((radius,)); ends (3,), (3,) and radius [m]."""
    s = np.asarray(size, dtype=float).reshape(-1)
    if kind == "sphere":
        return np.zeros(3), np.zeros(3), float(s[0])
    if kind == "cylinder":
        half = np.array([0.0, 0.0, 0.5 * s[1]])
        return -half, half, float(s[0])
    if kind == "box":
        along = int(np.argmax(s))
        others = [i for i in range(3) if i != along]
        half = np.zeros(3)
        half[along] = 0.5 * s[along]
        return -half, half, float(0.5 * np.hypot(s[others[0]], s[others[1]]))
    raise ValueError(f"unknown primitive {kind!r}")
