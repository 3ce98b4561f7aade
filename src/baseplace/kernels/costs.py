"""The criteria's costs from per-joint figures (definitions in docs/conventions.md): plain numpy,
with nothing to compile, so that the task model loads without numba."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .chain import FloatArray

#: Which figure of a configuration each criterion's cost is, by its position in
#: (index-ed, energy, peak critic torque, PACS-T cost): the one table :meth:`Criterion.cost
#: <baseplace.model.task.Criterion.cost>` and the compiled cycle kernel both read.
COST_FIGURE = {"index-ed": 0, "energy": 1, "pacs-t": 3, "absolute-work": 1, "peak-torque": 2}
PACS_T_FIGURE = 3


def energy_and_index(joint_energy_j: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``E_t = sum_i E_i`` and ``index-ed = sqrt(sum_i E_i^2)`` over the last axis (energies >= 0)."""
    e = np.asarray(joint_energy_j, dtype=float)
    return e.sum(axis=-1), np.sqrt((e**2).sum(axis=-1))


def pacs_t_cost(energy_j: ArrayLike, critic_torque_nm: ArrayLike, gamma: float) -> FloatArray:
    """The PACS-T cost ``E_t * max|tau_critic| ** gamma``."""
    return np.asarray(energy_j, dtype=float) * np.asarray(critic_torque_nm, dtype=float) ** gamma
