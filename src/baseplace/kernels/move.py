"""One move at many bases, fused: joint path -> inverse dynamics -> work and peak torque.

Per batch element (a base on one configuration) the kernel samples the rest-to-rest path at the
move's quadrature nodes, runs the recursive Newton–Euler pass on them and integrates the result,
all in a few hundred floats of its own: no array of the whole batch's trajectories or torques is
ever made. The pieces are the same compiled functions the separate kernels use
(:func:`~baseplace.kernels.dynamics.inverse_dynamics`,
:func:`~baseplace.kernels.quadrature.move_criteria`), so each formula has one home.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import Chain, FloatArray
from .compiled import serial_and_parallel, spread
from .dynamics import PARALLEL_SAMPLES, add_armature, rnea_arrays, rnea_block, rnea_workspace
from .quadrature import ELEMENT_BLOCK, ChebyshevRule, RuleArrays, criteria_workspace, element_criteria
from .trajectories import along_path, normalised_path


@numba.njit(cache=True, nogil=True)
def _all_finite(row: FloatArray) -> bool:
    """Whether every value of ``row`` is finite (no temporary array, as ``np.isfinite`` makes)."""
    for value in row:
        if not math.isfinite(value):
            return False
    return True


def _fused(
    q_start: FloatArray,
    q_goal: FloatArray,
    s: FloatArray,
    ds: FloatArray,
    dds: FloatArray,
    n_pieces: int,
    offset: FloatArray,
    place_r: FloatArray,
    place_p: FloatArray,
    prismatic: NDArray[np.bool_],
    mass: FloatArray,
    com: FloatArray,
    inertia: FloatArray,
    accel0: FloatArray,
    armature: FloatArray,
    rule: RuleArrays,
    signed: FloatArray,
    absolute: FloatArray,
    peak: FloatArray,
) -> None:
    """Per batch element b of joint ends (B, n): the criteria (B, P, n) of the move whose
    normalised path ``s, ds, dds`` (T = P K samples, rates already divided by the duration) runs
    from ``q_start[b]`` to ``q_goal[b]``; NaN, with no dynamics computed, where an end is NaN."""
    n_batch, n = q_start.shape
    samples = s.shape[0]
    n_nodes = samples // n_pieces
    for block in numba.prange((n_batch + ELEMENT_BLOCK - 1) // ELEMENT_BLOCK):
        # one element's samples and workspace, reused by the block's elements
        q = np.empty((samples, n))
        qd = np.empty((samples, n))
        qdd = np.empty((samples, n))
        tau = np.empty((samples, n))
        dynamics = rnea_workspace(mass.shape[0])
        criteria = criteria_workspace(rule)
        for b in range(block * ELEMENT_BLOCK, min((block + 1) * ELEMENT_BLOCK, n_batch)):
            if not (_all_finite(q_start[b]) and _all_finite(q_goal[b])):
                # no IK solution at an end: no dynamics, NaN criteria
                signed[b] = np.nan
                absolute[b] = np.nan
                peak[b] = np.nan
                continue
            for j in range(n):
                delta = q_goal[b, j] - q_start[b, j]
                for t in range(samples):
                    q[t, j], qd[t, j], qdd[t, j] = along_path(q_start[b, j], delta, s[t], ds[t], dds[t])
            tau[:] = 0.0  # the joints past the last loaded body are not computed
            rnea_block(
                q,
                qd,
                qdd,
                0,
                samples,
                offset,
                place_r,
                place_p,
                prismatic,
                mass,
                com,
                inertia,
                accel0,
                tau,
                dynamics,
            )
            add_armature(tau, qdd, armature)
            element_criteria(
                tau.reshape(n_pieces, n_nodes, n),
                qd.reshape(n_pieces, n_nodes, n),
                rule,
                signed[b],
                absolute[b],
                peak[b],
                criteria,
            )


_fused_serial, _fused_parallel = serial_and_parallel(_fused, cache=True, nogil=True, error_model="numpy")


@dataclass(frozen=True, eq=False)
class PathSamples:
    """A move's normalised path ``s`` and its first and second time derivatives [1/s, 1/s^2] at
    the quadrature nodes of every piece, (T,) each with T = P K samples in piece order: what
    every call for the same move duration shares (a search makes one call per step)."""

    s: FloatArray
    rate: FloatArray
    acceleration: FloatArray
    n_pieces: int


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
        n_pieces=n_pieces,
    )


def move_criteria_of_paths(
    chain: Chain,
    q_start: FloatArray,
    q_goal: FloatArray,
    path: PathSamples,
    rule: ChebyshevRule,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Signed work, absolute work and peak torque on each piece of a move, for many joint ends.

    Parameters
    ----------
    chain : Chain
        The robot with the move's payload.
    q_start, q_goal : ndarray, shape (..., n)
        Joint ends of the move [rad or m]; an element with a NaN end is skipped (NaN criteria).
    path : PathSamples
        The move's profile at the nodes of ``rule`` on each piece (:func:`path_samples`).
    rule : ChebyshevRule

    Returns
    -------
    signed, absolute, peak : ndarray, shape (..., P, n)
        Over [-1, 1] of each piece (multiply the works by half the piece's duration); as
        :func:`~baseplace.kernels.quadrature.move_criteria` of the sampled torques.
    """
    n_pieces = path.n_pieces
    start = np.asarray(q_start, dtype=float)
    goal = np.asarray(q_goal, dtype=float)
    if goal.shape != start.shape:
        goal = np.broadcast_to(goal, start.shape)
    batch, n = start.shape[:-1], start.shape[-1]
    flat_start = np.ascontiguousarray(start.reshape(-1, n))
    flat_goal = np.ascontiguousarray(goal.reshape(-1, n))
    out = tuple(np.empty((flat_start.shape[0], n_pieces, n)) for _ in range(3))
    parallel = spread(flat_start.shape[0] * path.s.size, PARALLEL_SAMPLES)
    kernel: Callable[..., None] = _fused_parallel if parallel else _fused_serial
    kernel(
        flat_start,
        flat_goal,
        path.s,
        path.rate,
        path.acceleration,
        n_pieces,
        *rnea_arrays(chain),
        rule.arrays,
        *out,
    )
    signed, absolute, peak = (a.reshape(*batch, n_pieces, n) for a in out)
    return signed, absolute, peak
