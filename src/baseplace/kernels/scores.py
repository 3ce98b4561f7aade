"""How the cycle kernel scores a configuration once its dynamics are known: the criteria's
figures, the rated limits and the configuration each base keeps, compiled, from the same rules as
the rest (:mod:`~.costs` for the costs, :mod:`~.choice` for the reasons and the choice)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import FloatArray
from .choice import choose_configuration, rated_limit_reason
from .costs import COST_FIGURE
from .reasons import Reason

_FEASIBLE = int(Reason.FEASIBLE)

#: How a configuration is scored: the energy joints (zero-based), the critic joint, the cost's
#: figure (:data:`~.costs.COST_FIGURE`), the PACS-T exponent, and the rated speeds and torques (n,).
Scoring = tuple[NDArray[np.int64], int, int, float, FloatArray, FloatArray]

#: The figures of a configuration the kernel returns, in order, (N, k, 8); the first four are
#: in the order of the positions :data:`~.costs.COST_FIGURE` gives (the cost is one of them).
FIGURES = (
    "index_ed",
    "energy_j",
    "critic_torque_nm",
    "pacs_t",
    "cost",
    "speed_excess",
    "torque_excess",
    "masked_cost",
)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def larger(a: float, b: float) -> float:
    """``np.maximum(a, b)`` of two numbers: NaN if either is."""
    if math.isnan(a) or b < a:
        return a
    return b


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _power(x: float, exponent: float) -> float:
    """``x ** exponent`` as numpy's power of an array by a number computes it: a square, a square
    root, a reciprocal, a copy or one for the exponents 2, 0.5, -1, 1 and 0, else libm's ``pow``
    (which numpy calls too, unless it vectorises ``pow`` on the CPU: there the last bit may
    differ)."""
    if exponent == 2.0:
        return x * x
    if exponent == 0.5:
        return math.sqrt(x)
    if exponent == 1.0:
        return x
    if exponent == -1.0:
        return 1.0 / x
    if exponent == 0.0:
        return 1.0
    return float(x**exponent)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _excess(values: FloatArray, limits: FloatArray) -> float:
    """The largest ratio of ``values`` to their ``limits`` (n,): NaN if any ratio is."""
    top: float = values[0] / limits[0]
    for j in range(1, values.shape[0]):
        top = larger(top, values[j] / limits[j])
    return top


@numba.njit(cache=True, nogil=True, error_model="numpy")
def score(
    joint_energy: FloatArray,
    peak: FloatArray,
    peak_rate: FloatArray,
    reason: int,
    scoring: Scoring,
    figures: FloatArray,
) -> int:
    """One configuration's figures into ``figures`` (8,): index-ed, energy, peak critic torque,
    PACS-T cost, cost, largest speed and torque ratios and the cost where the configuration is
    feasible (``inf`` elsewhere); returns its reason after the rated limits (:data:`FIGURES`)."""
    energy_joints, critic_joint, cost_figure, gamma, velocity_limits, torque_limits = scoring
    energy = 0.0
    squares = 0.0
    for j in energy_joints:
        energy += joint_energy[j]
        squares += joint_energy[j] * joint_energy[j]
    figures[0] = math.sqrt(squares)
    figures[1] = energy
    figures[2] = peak[critic_joint]
    figures[3] = energy * _power(figures[2], gamma)  # costs.pacs_t_cost
    figures[4] = figures[cost_figure]
    figures[5] = _excess(peak_rate, velocity_limits)
    figures[6] = _excess(peak, torque_limits)
    code = rated_limit_reason(reason, figures[5], figures[6], figures[4], figures[0], figures[3])
    figures[7] = figures[4] if code == _FEASIBLE else math.inf
    return code


@numba.njit(cache=True, nogil=True, error_model="numpy")
def score_all(
    joint_energy: FloatArray,
    peak: FloatArray,
    peak_rate: FloatArray,
    scoring: Scoring,
    choose: bool,
    reason: NDArray[np.int64],
    figures: FloatArray,
    choice: NDArray[np.intp],
    any_feasible: NDArray[np.bool_],
) -> None:
    """:func:`score` of every (base, configuration), ``reason`` (N, k) in place and figures
    (N, k, 8), then (``choose``) the configuration each base keeps."""
    n_bases, k = reason.shape
    key = np.empty(k)
    for b in range(n_bases):
        for c in range(k):
            reason[b, c] = score(
                joint_energy[b, c], peak[b, c], peak_rate[b, c], reason[b, c], scoring, figures[b, c]
            )
        if choose:
            masked = figures[b, :, 7]
            choice[b], any_feasible[b] = choose_configuration(
                masked, reason[b], figures[b, :, 5], figures[b, :, 6], key
            )


def scoring(
    energy_joints: Sequence[int],
    critic_joint: int,
    criterion_kind: str,
    gamma: float,
    velocity_limits: FloatArray,
    torque_limits: FloatArray,
) -> Scoring:
    """:data:`Scoring` of a criterion (its kind one of :data:`~.costs.COST_FIGURE`'s) and a robot's
    rated speeds and torques (n,)."""
    return (
        np.asarray(energy_joints, dtype=np.int64),
        int(critic_joint),
        COST_FIGURE[criterion_kind],
        float(gamma),
        np.ascontiguousarray(velocity_limits, dtype=float),
        np.ascontiguousarray(torque_limits, dtype=float),
    )
