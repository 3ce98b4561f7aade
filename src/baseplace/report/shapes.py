"""Triangle meshes of the arm's capsules, for the 3-D view (numpy only, batched over poses)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: Sides of the prism drawn for a capsule.
SIDES = 10


def capsule_prisms(
    ends: NDArray[np.float64], radius_m: NDArray[np.float64], sides: int = SIDES
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Every capsule as a closed prism of ``sides`` faces around its segment.

    Parameters
    ----------
    ends : ndarray, shape (m, C, 2, 3)
        Both ends of each capsule's segment at ``m`` poses [m].
    radius_m : ndarray, shape (C,)
    sides : int

    Returns
    -------
    vertices : ndarray, shape (m, C * (2 * sides + 2), 3)
        The same vertex order at every pose, so one triangle list serves them all.
    triangles : ndarray of int, shape (C * 4 * sides, 3)
    """
    m, c = ends.shape[:2]
    axis = ends[:, :, 1] - ends[:, :, 0]
    length = np.linalg.norm(axis, axis=-1, keepdims=True)
    # a capsule with no length (a sphere) gets an arbitrary axis: its prism is a disc's thickness
    unit = np.where(length > 1e-12, axis / np.maximum(length, 1e-12), [0.0, 0.0, 1.0])
    helper = np.where(np.abs(unit[..., 2:3]) < 0.9, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    u = np.cross(unit, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    v = np.cross(unit, u)
    turn = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.cos(turn)[:, None] * u[:, :, None] + np.sin(turn)[:, None] * v[:, :, None]  # (m, C, s, 3)
    ring = ring * radius_m[None, :, None, None]
    # a sphere's prism would be flat: give it the sphere's height instead
    cap = np.where(length > 1e-12, 0.0, radius_m[None, :, None])[..., None] * unit[:, :, None]
    low = ends[:, :, 0, None] + ring - cap
    high = ends[:, :, 1, None] + ring + cap
    centres = np.stack([ends[:, :, 0] - cap[:, :, 0], ends[:, :, 1] + cap[:, :, 0]], axis=2)
    vertices = np.concatenate([low, high, centres], axis=2).reshape(m, -1, 3)
    per = 2 * sides + 2
    k = np.arange(sides)
    k1 = (k + 1) % sides
    bottom, top = 2 * sides, 2 * sides + 1
    one = np.concatenate(
        [
            np.stack([k, k1, sides + k1], axis=1),
            np.stack([k, sides + k1, sides + k], axis=1),
            np.stack([np.full(sides, bottom), k1, k], axis=1),
            np.stack([np.full(sides, top), sides + k, sides + k1], axis=1),
        ]
    )
    triangles = (one[None] + per * np.arange(c)[:, None, None]).reshape(-1, 3)
    return vertices, triangles.astype(np.int64)
