"""Why each configuration fails, and which one each base keeps, compiled: one pass over the
(base, configuration) table each, where numpy took three to ten (a search step of a few bases
noticed every one of them). The codes and their order are :class:`~.reasons.Reason`'s."""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import FloatArray
from .reasons import Reason

_FEASIBLE = int(Reason.FEASIBLE)
_VELOCITY_LIMIT = int(Reason.VELOCITY_LIMIT)
_TORQUE_LIMIT = int(Reason.TORQUE_LIMIT)
_NOT_FINITE = int(Reason.NOT_FINITE)
_NO_FAILURE = np.iinfo(np.int64).max
_LARGEST_FLOAT = float(np.finfo(np.float64).max)


@numba.njit(cache=True, nogil=True)
def most_basic_failures(point_reasons: NDArray[np.int64], out: NDArray[np.int64]) -> None:
    """Per (base, configuration) the most basic failure over the cycle's points, into ``out``
    (N, k), from the reasons (N, P, k) of every point: a point out of reach is reported as such
    even if another point only breaks a joint's range; feasible if every point is."""
    n_bases, n_points, k = point_reasons.shape
    for b in range(n_bases):
        for c in range(k):
            first = _NO_FAILURE
            for p in range(n_points):
                code = point_reasons[b, p, c]
                if code != _FEASIBLE and code < first:
                    first = code
            out[b, c] = _FEASIBLE if first == _NO_FAILURE else first


@numba.njit(cache=True, nogil=True)
def rated_limit_reason(
    code: int, speed_excess: float, torque_excess: float, cost: float, index_ed: float, pacs_t: float
) -> int:
    """One configuration's reason after the checks that follow reach and position ranges, in
    their order: one still feasible whose largest speed or torque ratio exceeds 1 gets that
    limit's reason, then one with any criterion not finite (every criterion, not only the one
    searched: feasibility must not depend on it) gets ``NOT_FINITE``."""
    if code == _FEASIBLE and speed_excess > 1.0:
        code = _VELOCITY_LIMIT
    if code == _FEASIBLE and torque_excess > 1.0:
        code = _TORQUE_LIMIT
    finite = math.isfinite(cost) and math.isfinite(index_ed) and math.isfinite(pacs_t)
    if code == _FEASIBLE and not finite:
        code = _NOT_FINITE
    return code


@numba.njit(cache=True, nogil=True)
def _first_smallest(values: FloatArray) -> int:
    """``np.argmin`` of a row: the first smallest value, or the first NaN if there is one."""
    best = 0
    for c in range(values.shape[0]):
        if math.isnan(values[c]):
            return c
        if values[c] < values[best]:
            best = c
    return best


@numba.njit(cache=True, nogil=True)
def _closest_to_feasible(
    reason: NDArray[np.int64], speed_excess: FloatArray, torque_excess: FloatArray, key: FloatArray
) -> int:
    """Of one base's configurations, the one that got furthest through the checks (``NOT_FINITE``
    counts as the least far) and, among those stopped by a rated limit, misses it by the least;
    a NaN excess ranks last, an infinite one just before it (as ``np.nan_to_num(excess,
    nan=inf)`` ranks them). ``key`` (k,) is workspace."""
    k = reason.shape[0]
    furthest = -1
    for c in range(k):
        stage = -1 if reason[c] == _NOT_FINITE else reason[c]
        furthest = max(furthest, stage)
    for c in range(k):
        stage = -1 if reason[c] == _NOT_FINITE else reason[c]
        excess = 0.0
        if reason[c] == _VELOCITY_LIMIT:
            excess = speed_excess[c]
        elif reason[c] == _TORQUE_LIMIT:
            excess = torque_excess[c]
        if stage != furthest or math.isnan(excess):
            key[c] = math.inf
        else:
            key[c] = max(min(excess, _LARGEST_FLOAT), -_LARGEST_FLOAT)
    return _first_smallest(key)


@numba.njit(cache=True, nogil=True)
def choose_configuration(
    masked_cost: FloatArray,
    reason: NDArray[np.int64],
    speed_excess: FloatArray,
    torque_excess: FloatArray,
    key: FloatArray,
) -> tuple[int, bool]:
    """:func:`choose_configurations` of one base, from its configurations' rows (k,); ``key``
    (k,) is workspace. Returns the configuration kept and whether any is feasible."""
    for c in range(masked_cost.shape[0]):
        if reason[c] == _FEASIBLE:
            return _first_smallest(masked_cost), True
    return _closest_to_feasible(reason, speed_excess, torque_excess, key), False


@numba.njit(cache=True, nogil=True)
def choose_configurations(
    masked_cost: FloatArray,
    reason: NDArray[np.int64],
    speed_excess: FloatArray,
    torque_excess: FloatArray,
    choice: NDArray[np.intp],
    any_feasible: NDArray[np.bool_],
) -> None:
    """The configuration kept at each base, into ``choice`` (N,), and whether any is feasible,
    into ``any_feasible`` (N,), from the masked costs (``inf`` unless feasible), the reasons and
    the largest speed and torque ratios over the joints, (N, k) each.

    A feasible base keeps its cheapest feasible configuration (the first of equal ones). An
    infeasible one keeps :func:`_closest_to_feasible`'s.
    """
    key = np.empty(masked_cost.shape[1])
    for b in range(masked_cost.shape[0]):
        choice[b], any_feasible[b] = choose_configuration(
            masked_cost[b], reason[b], speed_excess[b], torque_excess[b], key
        )
