"""Chebyshev–Lobatto sampling of smooth functions of time: quadrature, peaks and |f| integrals.

A move's torques are smooth on each piece of its profile, so a few dozen Chebyshev–Lobatto nodes
represent them to near machine precision. From the node values alone we get the integral
(Clenshaw–Curtis), the peak (a fine uniform grid of the interpolant, refined by a parabola), and the
integral of |f| (the interpolant's antiderivative between its sign changes), without evaluating the
dynamics anywhere else.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from .chain import FloatArray

FINE_POINTS = 129  # uniform points per piece where peaks and sign changes are looked for (peak error < 1e-5)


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


def chebyshev_values(coefficients: FloatArray, x: FloatArray) -> FloatArray:
    """Evaluate Chebyshev series row-wise: ``coefficients`` (R, K) at ``x`` (R,) -> (R,)."""
    b1 = np.zeros_like(x)
    b2 = np.zeros_like(x)
    for k in range(coefficients.shape[-1] - 1, 0, -1):
        b1, b2 = 2 * x * b1 - b2 + coefficients[:, k], b1
    return x * b1 - b2 + coefficients[:, 0]


def peak_abs(values: FloatArray, rule: ChebyshevRule, fine: FloatArray | None = None) -> FloatArray:
    """Largest |f| over [-1, 1] of the interpolant through node values (..., K) -> (...).

    ``fine``, the interpolant on ``rule.fine`` (``values @ rule.to_fine``), may be passed when the
    caller already has it.
    """
    fine = np.abs(values @ rule.to_fine if fine is None else fine)
    best = np.argmax(fine, axis=-1)
    interior = np.clip(best, 1, fine.shape[-1] - 2)
    left = np.take_along_axis(fine, (interior - 1)[..., None], axis=-1)[..., 0]
    mid = np.take_along_axis(fine, interior[..., None], axis=-1)[..., 0]
    right = np.take_along_axis(fine, (interior + 1)[..., None], axis=-1)[..., 0]
    # vertex of the parabola through the three samples; only where the peak is interior
    curvature = left - 2 * mid + right
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = mid - (right - left) ** 2 / (8 * curvature)
    refined = np.where((best == interior) & (curvature < 0), vertex, mid)
    return np.asarray(np.maximum(refined, np.abs(values).max(axis=-1)), dtype=np.float64)


def integral(values: FloatArray, rule: ChebyshevRule) -> FloatArray:
    """Integral over [-1, 1] of the interpolant, (..., K) -> (...)."""
    return values @ rule.weights


def integral_abs(values: FloatArray, rule: ChebyshevRule, sign_fine: FloatArray | None = None) -> FloatArray:
    """Integral over [-1, 1] of |f| for the interpolant through node values (..., K) -> (...).

    Where f keeps its sign this is |integral|; elsewhere the interpolant's sign changes are found on
    the fine grid, polished by Newton steps, and the antiderivative is summed piece by piece.
    ``sign_fine`` (..., F), when given, is any function with the same sign changes as f on
    ``rule.fine`` (a torque, for a power whose rate keeps its sign), to save a product.
    """
    shape = values.shape[:-1]
    flat = values.reshape(-1, values.shape[-1])
    total = flat @ rule.weights
    out = np.abs(total)
    fine = (flat @ rule.to_fine) if sign_fine is None else sign_fine.reshape(len(flat), rule.fine.size)
    negative = np.signbit(fine)
    rows, cells = np.nonzero(negative[:, 1:] != negative[:, :-1])
    if rows.size == 0:
        return out.reshape(shape)
    coef = flat[rows] @ rule.to_coefficients
    x0, x1 = rule.fine[cells], rule.fine[cells + 1]
    f0, f1 = chebyshev_values(coef, x0), chebyshev_values(coef, x1)
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.where(f1 != f0, x0 - f0 * (x1 - x0) / (f1 - f0), x0)
    root = np.clip(np.nan_to_num(root, nan=0.0), x0, x1)
    deriv = _derivative(coef)
    for _ in range(3):
        slope = chebyshev_values(deriv, root)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = chebyshev_values(coef, root) / slope
        root = np.clip(np.where(np.isfinite(step), root - step, root), x0, x1)
    at_root = chebyshev_values(coef @ rule.integrate, root)
    # pieces between consecutive roots of a row; np.nonzero keeps rows grouped and cells ascending
    first = np.ones(rows.size, dtype=bool)
    first[1:] = rows[1:] != rows[:-1]
    previous = np.where(first, 0.0, np.roll(at_root, 1))
    last = np.ones(rows.size, dtype=bool)
    last[:-1] = rows[1:] != rows[:-1]
    pieces = np.abs(at_root - previous) + np.where(last, np.abs(total[rows] - at_root), 0.0)
    out[rows[first]] = 0.0
    np.add.at(out, rows, pieces)
    return out.reshape(shape)


def _derivative(coef: FloatArray) -> FloatArray:
    """Chebyshev coefficients of the derivative, row-wise (R, K) -> (R, K)."""
    k = coef.shape[-1]
    out = np.zeros_like(coef)
    for m in range(k - 2, -1, -1):
        nxt = out[:, m + 2] if m + 2 < k else 0.0
        out[:, m] = nxt + 2 * (m + 1) * coef[:, m + 1]
    out[:, 0] *= 0.5
    return out
