"""Chebyshev–Lobatto sampling of smooth functions of time: quadrature, peaks and |f| integrals.

A move's torques are smooth on each piece of its profile, so a few dozen Chebyshev–Lobatto nodes
represent them to near machine precision. From the node values alone we get the integral
(Clenshaw–Curtis), the peak (a fine uniform grid of the interpolant, refined by a parabola), and the
integral of |f| (the interpolant's antiderivative between its sign changes), without evaluating the
dynamics anywhere else.

The per-row work is compiled (numba): one row (one joint on one piece of one move at one base) at
a time, with no temporaries beyond a row's fine grid, in parallel over rows for large batches.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numba
import numpy as np

from .chain import FloatArray
from .compiled import serial_and_parallel, spread

FINE_POINTS = 129  # uniform points per piece where peaks and sign changes are looked for (peak error < 1e-5)
#: Rows below which the compiled kernels run on one thread: waking threads costs more than it saves.
PARALLEL_ROWS = 4096
NEWTON_STEPS = 3  # polishing steps of each sign change of |f|
#: Batch elements per parallel task of a kernel: they share one workspace, so that the kernels
#: allocate nothing per element (the allocations cost about 5% of an exhaustive sweep).
ELEMENT_BLOCK = 32


#: A rule's arrays as the compiled kernels take them (see :attr:`ChebyshevRule.arrays`).
RuleArrays = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


@dataclass(frozen=True, eq=False)
class ChebyshevRule:
    """Lobatto nodes on [-1, 1] and the linear maps built on them.

    Attributes
    ----------
    nodes : ndarray, shape (K,)
        ``cos(pi j / (K - 1))``, from +1 down to -1.
    weights : ndarray, shape (K,)
        Clenshaw–Curtis weights on [-1, 1].
    to_coefficients : ndarray, shape (K, K)
        Node values -> Chebyshev coefficients (``coef = values @ to_coefficients``).
    fine : ndarray, shape (F,)
        Uniform points on [-1, 1], ascending.
    to_fine : ndarray, shape (K, F)
        Node values -> interpolant at ``fine`` (``values @ to_fine``).
    integrate : ndarray, shape (K, K + 1)
        Chebyshev coefficients -> coefficients of the antiderivative that vanishes at -1.
    """

    nodes: FloatArray
    weights: FloatArray
    to_coefficients: FloatArray
    fine: FloatArray
    to_fine: FloatArray
    integrate: FloatArray

    @property
    def arrays(self) -> RuleArrays:
        """What the compiled kernels take: weights, to_fine, fine, to_coefficients, integrate."""
        return (self.weights, self.to_fine, self.fine, self.to_coefficients, self.integrate)


@cache
def chebyshev_rule(n_nodes: int, fine_points: int = FINE_POINTS) -> ChebyshevRule:
    """The rule with ``n_nodes`` Lobatto nodes (cached: it depends on the counts only)."""
    if n_nodes < 3:
        raise ValueError("at least 3 Chebyshev nodes are needed")
    n = n_nodes - 1
    j = np.arange(n_nodes)
    nodes = np.cos(np.pi * j / n)
    # T_k(x_j) = cos(pi j k / n); the discrete cosine transform inverts it with halved end terms
    vander = np.cos(np.pi * np.outer(j, j) / n)  # [j, k]
    end = np.ones(n_nodes)
    end[[0, -1]] = 0.5
    to_coefficients = (vander * end[:, None]).T * (2.0 / n)
    to_coefficients[0] *= 0.5
    to_coefficients[-1] *= 0.5
    to_coefficients = to_coefficients.T  # values @ M -> coefficients
    # integral of T_k over [-1, 1]: 2 / (1 - k^2) for even k, 0 for odd
    k = np.arange(n_nodes)
    moments = np.where(k % 2 == 0, 2.0 / np.where(k == 1, 1, 1 - k**2), 0.0)
    weights = to_coefficients @ moments
    fine = np.linspace(-1.0, 1.0, fine_points)
    to_fine = to_coefficients @ np.cos(np.outer(k, np.arccos(fine)))
    integrate = _antiderivative_map(n_nodes)
    return ChebyshevRule(nodes, weights, to_coefficients, fine, to_fine, integrate)


def _antiderivative_map(n_nodes: int) -> FloatArray:
    """Matrix taking Chebyshev coefficients c (K,) to those of the antiderivative (K+1,)."""
    out = np.zeros((n_nodes, n_nodes + 1))
    for k in range(n_nodes):
        # int T_0 = T_1; int T_1 = T_2 / 4 (+ const); int T_k = T_{k+1}/(2(k+1)) - T_{k-1}/(2(k-1))
        if k == 0:
            out[0, 1] += 1.0
        elif k == 1:
            out[1, 2] += 0.25
        else:
            out[k, k + 1] += 1.0 / (2 * (k + 1))
            out[k, k - 1] -= 1.0 / (2 * (k - 1))
    # constant so that the antiderivative vanishes at x = -1, where T_m(-1) = (-1)^m
    signs = (-1.0) ** np.arange(n_nodes + 1)
    out[:, 0] -= out @ signs
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def chebyshev_value(coefficients: FloatArray, x: float) -> float:
    """A Chebyshev series at ``x`` by Clenshaw's recurrence; ``coefficients`` (K,)."""
    b1 = 0.0
    b2 = 0.0
    for k in range(coefficients.shape[0] - 1, 0, -1):
        b1, b2 = 2.0 * x * b1 - b2 + coefficients[k], b1
    return float(x * b1 - b2 + coefficients[0])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _derivative(coefficients: FloatArray, out: FloatArray) -> None:
    """Chebyshev coefficients of the derivative, (K,) -> ``out`` (K,)."""
    k = coefficients.shape[0]
    out[:] = 0.0
    for m in range(k - 2, -1, -1):
        nxt = out[m + 2] if m + 2 < k else 0.0
        out[m] = nxt + 2.0 * (m + 1) * coefficients[m + 1]
    out[0] *= 0.5


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _times(values: FloatArray, matrix: FloatArray, out: FloatArray) -> None:
    """``out = values @ matrix`` for one row (K,) and a matrix (K, M), summed in k order."""
    out[:] = 0.0
    for k in range(matrix.shape[0]):
        v = values[k]
        for m in range(matrix.shape[1]):
            out[m] += v * matrix[k, m]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _peak(values: FloatArray, fine: FloatArray) -> float:
    """Largest |f| of a row from its node values (K,) and interpolant on the fine grid (F,): the
    largest fine sample, refined by the vertex of the parabola through it and its neighbours."""
    n = fine.shape[0]
    best = 0
    for f in range(1, n):
        if abs(fine[f]) > abs(fine[best]):
            best = f
    interior = min(max(best, 1), n - 2)
    left, mid, right = abs(fine[interior - 1]), abs(fine[interior]), abs(fine[interior + 1])
    curvature = left - 2.0 * mid + right
    refined = mid
    if best == interior and curvature < 0:
        refined = mid - (right - left) ** 2 / (8.0 * curvature)
    at_nodes = 0.0
    for k in range(values.shape[0]):
        at_nodes = max(at_nodes, abs(values[k]))
    return float(max(refined, at_nodes))


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _root(coefficients: FloatArray, slope: FloatArray, x0: float, x1: float) -> float:
    """The sign change of a series in [x0, x1]: the secant's zero, polished by Newton steps."""
    f0, f1 = chebyshev_value(coefficients, x0), chebyshev_value(coefficients, x1)
    root = x0 - f0 * (x1 - x0) / (f1 - f0) if f1 != f0 else x0
    if root != root:
        root = 0.0
    root = min(max(root, x0), x1)
    for _ in range(NEWTON_STEPS):
        step = chebyshev_value(coefficients, root) / chebyshev_value(slope, root)
        if np.isfinite(step):
            root = root - step
        root = min(max(root, x0), x1)
    return root


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _abs_integral(
    values: FloatArray,
    sign_fine: FloatArray,
    total: float,
    fine_x: FloatArray,
    to_coefficients: FloatArray,
    integrate: FloatArray,
    coefficients: FloatArray,
    slope: FloatArray,
    antiderivative: FloatArray,
) -> float:
    """Integral over [-1, 1] of |f| for one row: |integral| where f keeps its sign, else the
    antiderivative summed between the sign changes found on ``sign_fine`` (F,). The last three
    are workspace: the series of f (K,), of its slope (K,) and of its antiderivative (K + 1,)."""
    out = 0.0
    previous = 0.0  # the antiderivative vanishes at -1
    found = False
    for c in range(sign_fine.shape[0] - 1):
        if np.signbit(sign_fine[c]) == np.signbit(sign_fine[c + 1]):
            continue
        if not found:
            _times(values, to_coefficients, coefficients)
            _derivative(coefficients, slope)
            _times(coefficients, integrate, antiderivative)
            found = True
        at_root = chebyshev_value(antiderivative, _root(coefficients, slope, fine_x[c], fine_x[c + 1]))
        out += abs(at_root - previous)
        previous = at_root
    if not found:
        return abs(total)
    return out + abs(total - previous)


#: Workspace of :func:`element_criteria`, made once for many elements (:func:`criteria_workspace`):
#: a row's node values and power (K,), its fine grid (F,), and the series of its power, their
#: slope (K,) and antiderivative (K + 1,).
CriteriaWorkspace = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


@numba.njit(cache=True, nogil=True)
def criteria_workspace(rule: RuleArrays) -> CriteriaWorkspace:
    """Workspace for :func:`element_criteria` with ``rule``: allocated once and reused for every
    element, since a batch element's rows are only a few dozen floats each."""
    weights, to_fine, _, to_coefficients, integrate = rule
    k = weights.shape[0]
    return (
        np.empty(k),
        np.empty(k),
        np.empty(to_fine.shape[1]),
        np.empty(to_coefficients.shape[1]),
        np.empty(k),
        np.empty(integrate.shape[1]),
    )


@numba.njit(cache=True, nogil=True, error_model="numpy")
def element_criteria(
    tau: FloatArray,
    qd: FloatArray,
    rule: RuleArrays,
    signed: FloatArray,
    absolute: FloatArray,
    peak: FloatArray,
    workspace: CriteriaWorkspace,
) -> None:
    """For one batch element's node values ``tau[p, :, j]`` and rates ``qd`` (P, K, n): per piece
    and joint (P, n) the integrals of the power ``tau qd`` and of its absolute value, and the peak
    |tau|, over [-1, 1]. A joint whose torque is zero at every node (massless) has neither peak
    nor absolute work; a rate that keeps its sign (rest to rest) is assumed. ``workspace`` from
    :func:`criteria_workspace` of the same rule."""
    weights, to_fine, fine_x, to_coefficients, integrate = rule
    row, power, fine, coefficients, slope, antiderivative = workspace
    n_pieces, n_nodes, n_joints = tau.shape
    for p in range(n_pieces):
        for j in range(n_joints):
            total = 0.0
            loaded = False
            for k in range(n_nodes):
                row[k] = tau[p, k, j]
                power[k] = row[k] * qd[p, k, j]
                total += power[k] * weights[k]
                loaded = loaded or row[k] != 0.0  # NaN counts as loaded: it stays NaN
            signed[p, j] = total
            if not loaded:
                absolute[p, j] = 0.0
                peak[p, j] = 0.0
                continue
            _times(row, to_fine, fine)
            peak[p, j] = _peak(row, fine)
            absolute[p, j] = _abs_integral(
                power, fine, total, fine_x, to_coefficients, integrate, coefficients, slope, antiderivative
            )


def _move_criteria(
    tau: FloatArray,
    qd: FloatArray,
    rule: RuleArrays,
    signed: FloatArray,
    absolute: FloatArray,
    peak: FloatArray,
) -> None:
    """:func:`element_criteria` of every batch element of (B, P, K, n) node values, in blocks of
    :data:`ELEMENT_BLOCK` that share a workspace."""
    n_batch = tau.shape[0]
    for block in numba.prange((n_batch + ELEMENT_BLOCK - 1) // ELEMENT_BLOCK):
        workspace = criteria_workspace(rule)
        for b in range(block * ELEMENT_BLOCK, min((block + 1) * ELEMENT_BLOCK, n_batch)):
            element_criteria(tau[b], qd[b], rule, signed[b], absolute[b], peak[b], workspace)


_move_criteria_serial, _move_criteria_parallel = serial_and_parallel(
    _move_criteria, cache=True, nogil=True, error_model="numpy"
)


def move_criteria(
    tau: FloatArray, qd: FloatArray, rule: ChebyshevRule
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Integral of the power ``tau qd``, integral of its absolute value, and peak |tau|, over
    [-1, 1], for every piece and joint.

    Parameters
    ----------
    tau, qd : ndarray, shape (..., P, K, n)
        Node values of torques and rates on each of ``P`` pieces (``qd`` keeps its sign on a piece).
    rule : ChebyshevRule

    Returns
    -------
    signed, absolute, peak : ndarray, shape (..., P, n)
    """
    tau = np.asarray(tau, dtype=float)
    *batch, n_pieces, n_nodes, n_joints = tau.shape
    flat_tau = np.ascontiguousarray(tau.reshape(-1, n_pieces, n_nodes, n_joints))
    flat_qd = np.ascontiguousarray(np.asarray(qd, dtype=float).reshape(flat_tau.shape))
    out = tuple(np.empty((flat_tau.shape[0], n_pieces, n_joints)) for _ in range(3))
    rows = flat_tau.shape[0] * n_pieces * n_joints
    kernel = _move_criteria_parallel if spread(rows, PARALLEL_ROWS) else _move_criteria_serial
    kernel(flat_tau, flat_qd, rule.arrays, *out)
    signed, absolute, peak = (a.reshape(*batch, n_pieces, n_joints) for a in out)
    return signed, absolute, peak
