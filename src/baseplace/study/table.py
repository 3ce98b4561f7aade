"""The paper's Table 2: the human base, PACS, PACS-T at each gamma and the exhaustive optimum."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..evaluation import Evaluation
from ..model.task import Criterion
from ..search.grid import DEFAULT_MAX_GRID
from .cost_maps import CostMaps, cost_maps
from .problem import FloatArray, PlacementProblem, Progress, quiet
from .remote import Remote
from .searches import Run, method_label, run_method

#: PACS-T exponents of the paper's Table 2.
TABLE_GAMMAS = (0.0, 1.0, 2.0, 4.0)

#: What a row of the table is.
HUMAN, SEARCH, OPTIMUM = "human", "search", "optimum"


@dataclass(frozen=True, eq=False)
class Row:
    """One line of the comparison table.

    Attributes
    ----------
    strategy : str
        The row's name, e.g. ``"PACS-T, gamma=2"`` or ``"Optimum, index-ed"``.
    kind : {"human", "search", "optimum"}
        The designer's base, a search's answer or the exhaustive optimum.
    criterion : Criterion
        What the strategy minimised.
    base : ndarray, shape (d,)
    evaluation : Evaluation or None
        At ``base`` under ``criterion``; None when no feasible base was found.
    evaluations : int
        Distinct bases the strategy evaluated (the exhaustive rows share one pass).
    wall_s : float
    note : str
    method : str or None
        The search method of a ``"search"`` row.
    """

    strategy: str
    kind: str
    criterion: Criterion
    base: FloatArray
    evaluation: Evaluation | None
    evaluations: int
    wall_s: float
    note: str = ""
    method: str | None = None

    @property
    def feasible(self) -> bool:
        return self.evaluation is not None and bool(self.evaluation.feasible[0])


@dataclass(frozen=True, eq=False)
class Comparison:
    """The rows of the paper's Table 2, the searches behind them and the exhaustive maps.

    Attributes
    ----------
    rows : list of Row
        The human base first, then one row per search, then one per exhaustive optimum.
    runs : list of Run
        The searches, in the order of their rows.
    maps : CostMaps or None
        The exhaustive pass (None when the space is larger than ``max_grid``).
    maps_note : str
        Why there is no exhaustive pass ("" when there is).
    """

    rows: list[Row]
    runs: list[Run]
    maps: CostMaps | None
    maps_note: str

    @property
    def human(self) -> Row:
        return self.rows[0]

    def search(self, method: str, criterion: Criterion) -> Run | None:
        """The run of ``method`` that minimised ``criterion`` (None if there is none)."""
        return next((r for r in self.runs if r.method == method and r.criterion == criterion), None)

    def optimum(self, criterion: Criterion) -> Row | None:
        """The exhaustive optimum's row under ``criterion`` (None without an exhaustive pass)."""
        return next((r for r in self.rows if r.kind == OPTIMUM and r.criterion == criterion), None)


def table_criteria(
    criterion: Criterion, gammas: Sequence[float] = TABLE_GAMMAS
) -> list[tuple[str, Criterion]]:
    """The (method, criterion) of every search row: PACS and ``auto`` on index-ed, PACS-T at each
    gamma, all with the joints and energy mode of ``criterion``."""
    index_ed = criterion.with_kind("index-ed")
    return [("pacs", index_ed), ("auto", index_ed)] + [
        ("pacs-t", criterion.with_kind("pacs-t", g)) for g in gammas
    ]


def compare(
    problem: PlacementProblem,
    *,
    gammas: Sequence[float] = TABLE_GAMMAS,
    seed: int | None = 0,
    budget: int | None = None,
    params: Mapping[str, float] | None = None,
    max_grid: int = DEFAULT_MAX_GRID,
    progress: Callable[[str], Progress] | None = None,
    remote: Remote | None = None,
    store: str | Path | None = None,
) -> Comparison:
    """The paper's Table 2 (the human base, PACS, PACS-T at each gamma and the exhaustive optimum
    of each of their criteria), with ``auto`` beside PACS.

    Parameters
    ----------
    problem : PlacementProblem
        Its criterion gives the joints and energy mode of every row.
    gammas : sequence of float
        PACS-T exponents, one row each.
    seed, budget, params
        As for :func:`~.searches.run_method`, the same for every search.
    max_grid : int
        The exhaustive rows are left out for a larger space (see ``maps_note``).
    progress : callable, optional
        ``progress(step_name)`` returns the progress callable of that step.
    remote : Remote, optional
        Runs the exhaustive pass on that Dask cluster (the searches run here).
    store : path, optional
        A folder the exhaustive pass streams into, which a stopped run resumes from (see
        :func:`~.cost_maps.cost_maps`); the maps then read its files.

    Returns
    -------
    Comparison

    Examples
    --------
    >>> table = compare(problem)  # doctest: +SKIP
    >>> [(r.strategy, r.evaluation.index_ed[0]) for r in table.rows]  # doctest: +SKIP
    """

    def step(name: str) -> Progress:
        return progress(name) if progress is not None else quiet

    plans = table_criteria(problem.criterion, gammas)
    index_ed = plans[0][1]
    t0 = time.perf_counter()
    human_ev = problem.evaluate(problem.human_base(), index_ed)
    human_note = "" if problem.human_given else "the search space's centre (no human base was given)"
    rows = [
        Row("Human", HUMAN, index_ed, problem.human_base(), human_ev, 1, time.perf_counter() - t0, human_note)
    ]
    runs = []
    for method, criterion in plans:
        label = method_label(method, criterion)
        run = run_method(
            problem, method, criterion, seed=seed, budget=budget, params=params, progress=step(label)
        )
        runs.append(run)
        result = run.result
        rows.append(
            Row(
                label,
                SEARCH,
                criterion,
                result.best_base,
                run.evaluation,
                result.evaluations,
                result.wall_s,
                result.message if not result.feasible else "",
                method=method,
            )
        )
    maps: CostMaps | None = None
    maps_note = ""
    if problem.space.size <= max_grid:
        maps = cost_maps(problem, problem.criterion, step("exhaustive"), remote=remote, store=store)
        for criterion in dict.fromkeys(c for _, c in plans):  # one optimum per criterion
            base, _cost = maps.best(criterion)
            ev = problem.evaluate(base, criterion) if np.all(np.isfinite(base)) else None
            label = "Optimum, " + (
                "index-ed" if criterion.kind == "index-ed" else f"gamma={criterion.gamma:g}"
            )
            rows.append(
                Row(label, OPTIMUM, criterion, base, ev, maps.evaluations, maps.wall_s, "one shared pass")
            )
    else:
        maps_note = (
            f"exhaustive optimum skipped: {problem.space.size:,} bases is more than --max-grid {max_grid:,}"
        )
    return Comparison(rows=rows, runs=runs, maps=maps, maps_note=maps_note)
