"""Rest-to-rest joint trajectories: the paper's cubic (Eqs. 1–4), quintic and trapezoidal velocity.

Each profile is a normalised path ``s(u)`` from 0 to 1 over ``u = t / T`` in [0, 1], so a joint moves
as ``q(t) = q0 + (q1 - q0) s(t / T)``. For the cubic with zero end rates this is exactly Eq. (1) with
the corrected Eq. (4): ``c0 = q0, c1 = 0, c2 = 3 (q1 - q0) / T^2, c3 = -2 (q1 - q0) / T^3``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike

from .chain import FloatArray

TRAPEZOID_BLEND = 1.0 / 3.0  # fraction of the move spent accelerating (and decelerating)

#: Chebyshev–Lobatto nodes per smooth piece that integrate a move's work to 1e-9 relative or better,
#: for joint excursions up to 2 pi and durations down to 0.3 s on the paper's arm
#: (tests/test_criteria.py measures it).
QUADRATURE_NODES = {"cubic": 33, "quintic": 41, "trapezoidal": 17}


def breakpoints(profile: str) -> FloatArray:
    """Normalised times where the profile's acceleration jumps (the ends included).

    Quadrature runs on each smooth piece separately, which keeps it spectrally accurate.
    """
    if profile in ("cubic", "quintic"):
        return np.array([0.0, 1.0])
    if profile == "trapezoidal":
        return np.array([0.0, TRAPEZOID_BLEND, 1.0 - TRAPEZOID_BLEND, 1.0])
    raise ValueError(f"unknown trajectory profile {profile!r}")


def peak_rate_factor(profile: str) -> float:
    """max |s'(u)|: the peak joint rate is this times |q1 - q0| / T."""
    return {"cubic": 1.5, "quintic": 1.875, "trapezoidal": 1.0 / (1.0 - TRAPEZOID_BLEND)}[profile]


def normalised_path(
    profile: str, u: ArrayLike, piece: ArrayLike | None = None
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``s(u)``, ``s'(u)`` and ``s''(u)`` for ``u`` in [0, 1], each with the shape of ``u``.

    ``piece`` (same shape as ``u``) names the smooth piece of the profile each sample belongs to, so
    that a sample exactly on a breakpoint takes that piece's one-sided values; by default the piece
    is found from ``u``.
    """
    u = np.asarray(u, dtype=float)
    if profile == "cubic":
        return 3 * u**2 - 2 * u**3, 6 * u - 6 * u**2, 6 - 12 * u
    if profile == "quintic":
        return (
            10 * u**3 - 15 * u**4 + 6 * u**5,
            30 * u**2 - 60 * u**3 + 30 * u**4,
            60 * u - 180 * u**2 + 120 * u**3,
        )
    if profile == "trapezoidal":
        blend = TRAPEZOID_BLEND
        speed = 1.0 / (1.0 - blend)
        accel = speed / blend
        if piece is None:
            rising, falling = u < blend, u > 1.0 - blend
        else:
            rising, falling = np.asarray(piece) == 0, np.asarray(piece) == 2
        s = np.where(
            rising,
            0.5 * accel * u**2,
            np.where(
                falling,
                1.0 - 0.5 * accel * (1.0 - u) ** 2,
                0.5 * accel * blend**2 + speed * (u - blend),
            ),
        )
        ds = np.where(rising, accel * u, np.where(falling, accel * (1.0 - u), speed))
        dds = np.where(rising, accel, np.where(falling, -accel, 0.0))
        return s, ds, dds
    raise ValueError(f"unknown trajectory profile {profile!r}")


@dataclass(frozen=True, eq=False)
class PathSamples:
    """A move's normalised path ``s`` and its first and second time derivatives [1/s, 1/s^2] at
    the quadrature nodes of every piece, (T,) each with T = P K samples in piece order: what
    every call for the same move duration shares (a search makes one call per step)."""

    s: FloatArray
    rate: FloatArray
    acceleration: FloatArray


def path_samples(profile: str, duration_s: float, piece_nodes: FloatArray) -> PathSamples:
    """:class:`PathSamples` of a move of ``profile`` lasting ``duration_s`` [s], sampled at
    ``piece_nodes`` (P, K) [s], the Chebyshev–Lobatto nodes of each smooth piece."""
    n_pieces, n_nodes = piece_nodes.shape
    piece = np.repeat(np.arange(n_pieces), n_nodes)
    s, ds, dds = normalised_path(profile, piece_nodes.ravel() / duration_s, piece)
    return PathSamples(
        s=np.ascontiguousarray(s, dtype=float),
        rate=np.ascontiguousarray(ds / duration_s, dtype=float),
        acceleration=np.ascontiguousarray(dds / duration_s**2, dtype=float),
    )


def sample_trajectory(
    profile: str, q_start: ArrayLike, q_goal: ArrayLike, duration_s: float, times_s: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Joint positions, rates and accelerations of a rest-to-rest move at the given times.

    Parameters
    ----------
    profile : {"cubic", "quintic", "trapezoidal"}
    q_start, q_goal : array-like, shape (..., n)
        End positions [rad or m]; the path is the straight line between them in joint space.
    duration_s : float
        Move time T [s].
    times_s : array-like, shape (m,)
        Sample times in [0, T] [s].

    Returns
    -------
    q, qd, qdd : ndarray, shape (..., m, n)
    """
    start = np.asarray(q_start, dtype=float)[..., None, :]
    delta = np.asarray(q_goal, dtype=float)[..., None, :] - start
    u = np.asarray(times_s, dtype=float)[:, None] / duration_s
    s, ds, dds = normalised_path(profile, u)
    return start + delta * s, delta * (ds / duration_s), delta * (dds / duration_s**2)


def sample_pieces(
    profile: str, q_start: ArrayLike, q_goal: ArrayLike, duration_s: float, piece_nodes: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Like :func:`sample_trajectory`, at nodes grouped by smooth piece.

    Parameters
    ----------
    piece_nodes : array-like, shape (P, K)
        Sample times [s] of each of the profile's ``P`` pieces (see :func:`breakpoints`); a node on
        a breakpoint takes the one-sided value of its own piece.

    Returns
    -------
    q, qd, qdd : ndarray, shape (..., P * K, n)
    """
    times = np.asarray(piece_nodes, dtype=float)
    piece = np.broadcast_to(np.arange(times.shape[0])[:, None], times.shape).ravel()
    s, ds, dds = normalised_path(profile, times.ravel() / duration_s, piece)
    start = np.asarray(q_start, dtype=float)
    goal = np.broadcast_to(np.asarray(q_goal, dtype=float), start.shape)
    batch, n = start.shape[:-1], start.shape[-1]
    flat_start = np.ascontiguousarray(start.reshape(-1, n))
    flat_goal = np.ascontiguousarray(goal.reshape(-1, n))
    out = tuple(np.empty((flat_start.shape[0], s.size, n)) for _ in range(3))
    _along_path(flat_start, flat_goal, s, ds / duration_s, dds / duration_s**2, *out)
    q, qd, qdd = (a.reshape(*batch, s.size, n) for a in out)
    return q, qd, qdd


@numba.njit(cache=True, nogil=True)
def along_path(start: float, delta: float, s: float, ds: float, dds: float) -> tuple[float, float, float]:
    """Position, rate and acceleration of one joint at one sample of a path ``start + delta s(u)``:
    the one place every compiled kernel computes them."""
    return start + delta * s, delta * ds, delta * dds


@numba.njit(cache=True, nogil=True)
def along_path_of_element(
    start: FloatArray,
    goal: FloatArray,
    s: FloatArray,
    ds: FloatArray,
    dds: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
) -> None:
    """Joint positions, rates and accelerations (T, n) of one move from ``start`` to ``goal``
    (n,) at the samples ``s, ds, dds`` (T,) of its normalised path, into ``q, qd, qdd``."""
    for j in range(start.shape[0]):
        delta = goal[j] - start[j]
        for t in range(s.shape[0]):
            q[t, j], qd[t, j], qdd[t, j] = along_path(start[j], delta, s[t], ds[t], dds[t])


@numba.njit(cache=True, nogil=True)
def _along_path(
    start: FloatArray,
    goal: FloatArray,
    s: FloatArray,
    ds: FloatArray,
    dds: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
) -> None:
    """:func:`along_path_of_element` of every batch element (B, n) at every sample (m,), into
    (B, m, n)."""
    for b in range(start.shape[0]):
        along_path_of_element(start[b], goal[b], s, ds, dds, q[b], qd[b], qdd[b])
