"""Energy and torque criteria of a move, from torques and rates sampled on Chebyshev nodes.

Definitions (docs/conventions.md): the signed work of joint i is ``E_i = int tau_i qd_i dt``; the energy of
a set of joints is ``E_t = sum |E_i|`` and the energy-distribution index is ``index-ed = ||E||_2``;
the absolute work ``int |tau_i qd_i| dt`` is what a drive that cannot regenerate spends. The
costs made of these figures are in :mod:`baseplace.kernels.costs`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .chain import FloatArray
from .quadrature import ChebyshevRule, move_criteria


class JointCriteria(NamedTuple):
    """Per-joint figures of one move; every array has shape (..., n).

    Attributes
    ----------
    signed_work_j : signed work ``int tau qd dt`` [J]
    absolute_work_j : ``int |tau qd| dt`` [J]
    peak_torque_nm : ``max_t |tau(t)|`` [N m]
    """

    signed_work_j: FloatArray
    absolute_work_j: FloatArray
    peak_torque_nm: FloatArray


def joint_criteria(
    tau: ArrayLike, qd: ArrayLike, piece_durations_s: ArrayLike, rule: ChebyshevRule
) -> JointCriteria:
    """Work and peak torque per joint of a move sampled piecewise on Chebyshev–Lobatto nodes.

    Parameters
    ----------
    tau, qd : array-like, shape (..., P, K, n)
        Joint torques [N m] and rates [rad/s] at the ``K`` nodes of each of the ``P`` smooth pieces
        of the move (the nodes of :func:`piece_times`).
    piece_durations_s : array-like, shape (P,)
        Duration of each piece [s].
    rule : ChebyshevRule

    Returns
    -------
    JointCriteria
    """
    pieces = move_criteria(np.asarray(tau, dtype=float), np.asarray(qd, dtype=float), rule)
    return over_the_move(*pieces, piece_durations_s)


def over_the_move(
    signed: FloatArray, absolute: FloatArray, peak: FloatArray, piece_durations_s: ArrayLike
) -> JointCriteria:
    """A move's criteria from its pieces' (..., P, n), each integrated over [-1, 1]."""
    half = 0.5 * np.asarray(piece_durations_s, dtype=float)[:, None]  # dt = half dx
    return JointCriteria((signed * half).sum(axis=-2), (absolute * half).sum(axis=-2), peak.max(axis=-2))


def piece_times(breakpoints_s: ArrayLike, rule: ChebyshevRule) -> FloatArray:
    """Sample times of every piece, shape (P, K) [s], for breakpoints (P + 1,) [s]."""
    b = np.asarray(breakpoints_s, dtype=float)
    mid, half = 0.5 * (b[1:] + b[:-1]), 0.5 * (b[1:] - b[:-1])
    return np.asarray(mid[:, None] + half[:, None] * rule.nodes[None, :], dtype=np.float64)
