"""What the continuous optimisers (CMA-ES, differential evolution) share: they search over
continuous grid-index coordinates of the free dimensions and round every sample onto the grid."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .space import SearchSpace

#: What a continuous optimiser is told for an infeasible base: worse than any real cost, and finite.
PENALTY = 1e100


def free_dimensions(space: SearchSpace) -> list[int]:
    """The coordinates with more than one value (the others stay at index 0)."""
    return [i for i, n in enumerate(space.shape) if n > 1]


def index_bounds(space: SearchSpace, free: list[int]) -> NDArray[np.float64]:
    """Bounds (len(free), 2) of the continuous index coordinates: ``[-0.5, n_i - 0.5]``, so that
    rounding gives every grid value the same share of the interval."""
    n = np.array(space.shape, dtype=float)[free]
    return np.stack([np.full(n.size, -0.5), n - 0.5], axis=1)


def to_indices(x: NDArray[np.float64], space: SearchSpace, free: list[int]) -> NDArray[np.intp]:
    """Round continuous index coordinates of the free dimensions onto the grid.

    Parameters
    ----------
    x : ndarray, shape (N, len(free))
        Continuous index coordinates, ``[-0.5, n_i - 0.5]`` per free dimension.
    space : SearchSpace
    free : list of int
        The coordinates with more than one value; the others stay at index 0.

    Returns
    -------
    indices : ndarray of int, shape (N, d)
    """
    idx = np.zeros((len(x), space.dims), dtype=np.intp)
    top = np.array(space.shape)[free] - 1
    idx[:, free] = np.clip(np.rint(x), 0, top).astype(np.intp)
    return idx


def penalised(costs: NDArray[np.float64]) -> NDArray[np.float64]:
    """Costs with every infeasible (``inf``) one replaced by :data:`PENALTY`."""
    return np.where(np.isfinite(costs), costs, PENALTY)
