"""Which figure each criterion's cost is, and the PACS-T cost (definitions in docs/conventions.md):
plain numpy, with nothing to compile, so that the task model loads without numba. The evaluator
computes a configuration's figures in compiled code (:mod:`baseplace.kernels.scores`), from the
same table and with the same bits."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .chain import FloatArray

#: Which figure of a configuration each criterion's cost is, by its position in
#: (index-ed, energy, peak critic torque, PACS-T cost): the one table :meth:`Criterion.cost
#: <baseplace.model.task.Criterion.cost>` and the compiled cycle kernel both read.
COST_FIGURE = {"index-ed": 0, "energy": 1, "pacs-t": 3, "absolute-work": 1, "peak-torque": 2}
PACS_T_FIGURE = 3


def pacs_t_cost(energy_j: ArrayLike, critic_torque_nm: ArrayLike, gamma: float) -> FloatArray:
    """The PACS-T cost ``E_t * max|tau_critic| ** gamma``."""
    return np.asarray(energy_j, dtype=float) * np.asarray(critic_torque_nm, dtype=float) ** gamma
