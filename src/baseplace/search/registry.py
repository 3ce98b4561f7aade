"""The table of search methods: names, labels, parameters and defaults, and :func:`run_search`.

This is the one list of methods: the task-file schema, the command line and the studies read it.
A method's module is imported only when the method runs (CMA-ES pulls in scipy.stats).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .objective import Objective
from .pacs import DEFAULTS as PACS_DEFAULTS
from .result import Callback, SearchResult
from .space import SearchSpace


@dataclass(frozen=True)
class Method:
    """One search method.

    Attributes
    ----------
    name : str
        What a task file and ``--method`` call it.
    label : str
        What a table or a figure calls it.
    module : str
        The module of ``baseplace.search`` whose ``function`` runs it.
    function : str
        ``function(objective, space, *, budget, seed, callback, initial, **parameters)``.
    parameters : mapping of str to float or None
        The parameters a task file may set for this method (beyond seed and budget), with their
        defaults (None: the method chooses at run time).
    exhaustive : bool
        Evaluates every base of the space (no budget).
    """

    name: str
    label: str
    module: str
    function: str = "run"
    parameters: Mapping[str, float | None] = field(default_factory=dict)
    exhaustive: bool = False

    def run(self, objective: Objective, space: SearchSpace, **kwargs: Any) -> SearchResult:
        """Run the method (see :func:`run_search`)."""
        module = importlib.import_module(f"{__package__}.{self.module}")
        result: SearchResult = getattr(module, self.function)(objective, space, **kwargs)
        return result


_PACS_PARAMETERS = dict(PACS_DEFAULTS)

#: name -> :class:`Method`, in the order tables list them. ``"pacs-t"`` is PACS under its PACS-T
#: name: the caller supplies the PACS-T objective.
METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("pacs", "PACS", "pacs", parameters=_PACS_PARAMETERS),
        Method("pacs-t", "PACS-T", "pacs", "run_pacs_t", parameters=_PACS_PARAMETERS),
        Method("grid", "Grid", "grid", exhaustive=True),
        Method("random", "Random", "random_search"),
        Method("de", "DE", "de"),
        Method("cmaes", "CMA-ES", "cma"),
        Method("coarse-to-fine", "Coarse-to-fine", "coarse_to_fine"),
        Method("auto", "Auto", "auto", parameters={"max_exhaustive": None}),
    )
}


def method(name: str) -> Method:
    """The method called ``name``; ValueError naming the known ones otherwise."""
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"unknown search method {name!r}: expected one of {', '.join(METHODS)}") from None


def run_search(
    name: str,
    objective: Objective,
    space: SearchSpace,
    budget: int | None = None,
    seed: int | None = 0,
    callback: Callback | None = None,
    **params: Any,
) -> SearchResult:
    """Run a search method by name.

    Parameters
    ----------
    name : str
        A key of :data:`METHODS`.
    objective : callable
        ``objective(bases (N, d)) -> costs (N,)``, ``inf`` for infeasible.
    space : SearchSpace
    budget : int, optional
        Distinct evaluations; each method's default when None
        (:data:`~baseplace.search.strategy.DEFAULT_BUDGET`, PACS ``MaxIt * n_ants``). The
        exhaustive ``"grid"`` needs None (or a budget that covers the grid).
    seed : int, optional
        Seed of the run's ``np.random.default_rng``.
    callback : callable, optional
        ``callback(intermediate_result)`` after every iteration; True or StopIteration stops.
    **params
        Method parameters (e.g. ``initial``, ``n_ants``, ``q0``); a misspelt one raises
        TypeError.
    """
    return method(name).run(objective, space, budget=budget, seed=seed, callback=callback, **params)
