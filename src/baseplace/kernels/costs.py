"""The criteria's costs from per-joint figures (definitions in docs/conventions.md): plain numpy,
with nothing to compile, so that the task model loads without numba."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .chain import FloatArray


def energy_and_index(joint_energy_j: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``E_t = sum_i E_i`` and ``index-ed = sqrt(sum_i E_i^2)`` over the last axis (energies >= 0)."""
    e = np.asarray(joint_energy_j, dtype=float)
    return e.sum(axis=-1), np.sqrt((e**2).sum(axis=-1))


def pacs_t_cost(energy_j: ArrayLike, critic_torque_nm: ArrayLike, gamma: float) -> FloatArray:
    """The PACS-T cost ``E_t * max|tau_critic| ** gamma``."""
    return np.asarray(energy_j, dtype=float) * np.asarray(critic_torque_nm, dtype=float) ** gamma
