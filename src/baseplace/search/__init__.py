"""Searching a discrete grid of base placements: PACS, exhaustive search and baselines.

Every method is ``run(objective, space, *, budget, seed, callback=None, **params)`` returning a
:class:`SearchResult`; :data:`METHODS` is the table of methods and :func:`run_search` runs one by
name. Modules: :mod:`.space` (the grid), :mod:`.objective` (objective and budget cache),
:mod:`.result` (the result and its one builder), :mod:`.strategy` (the ask/tell base and driver),
:mod:`.continuous` (what CMA-ES and DE share), one module per method, :mod:`.registry` (the table).
"""

from .objective import CachedObjective, Objective, sanitize_costs
from .pacs import global_pheromone_update, local_pheromone_update, select_value
from .registry import METHODS, Method, method, run_search
from .result import Callback, ParameterError, SearchResult
from .space import SWEEP_CHUNK, SearchSpace, parse_range
from .strategy import AUTO_DEFAULT_BUDGETS, DEFAULT_BUDGET, Strategy

__all__ = [
    "AUTO_DEFAULT_BUDGETS",
    "DEFAULT_BUDGET",
    "METHODS",
    "SWEEP_CHUNK",
    "CachedObjective",
    "Callback",
    "Method",
    "Objective",
    "ParameterError",
    "SearchResult",
    "SearchSpace",
    "Strategy",
    "global_pheromone_update",
    "local_pheromone_update",
    "method",
    "parse_range",
    "run_search",
    "sanitize_costs",
    "select_value",
]
