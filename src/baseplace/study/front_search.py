"""A front by search when the space is too large to evaluate whole: optuna's NSGA-II over the grid
indices and the IK configuration, a generation at a time through ask and tell, every generation's
new pairs evaluated in one batch."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from ..evaluate import configurations, evaluate
from ..model.task import Criterion
from .fronts import OBJECTIVES
from .problem import FloatArray, PlacementProblem, Progress

#: Trials per generation.
POPULATION = 50

#: What NSGA-II is told for an infeasible pair: worse than any real value on every objective.
PENALTY = 1e30


def nsga2_front(
    problem: PlacementProblem,
    names: Sequence[str],
    criterion: Criterion,
    budget: int,
    seed: int | None,
    progress: Progress,
) -> tuple[NDArray[np.intp], FloatArray, int]:
    """Run NSGA-II until ``budget`` distinct (base, configuration) pairs are evaluated (or a
    generation finds nothing new ten times in a row).

    Returns
    -------
    pairs : ndarray of int, shape (n, d + 1)
        Every distinct pair evaluated: grid indices, then the configuration's index.
    values : ndarray, shape (n, len(names))
        Their objectives; NaN where infeasible.
    evaluations : int
    """
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = problem.space
    labels = configurations(problem.robot, problem.task)
    sampler = optuna.samplers.NSGAIISampler(population_size=POPULATION, seed=seed)
    study = optuna.create_study(directions=["minimize"] * len(names), sampler=sampler)
    axes = [(i, n) for i, n in enumerate(space.shape) if n > 1]
    known: dict[tuple[int, ...], NDArray[np.float64]] = {}
    stale = 0
    while len(known) < budget and stale < 10:
        trials = [study.ask() for _ in range(POPULATION)]
        pairs = np.zeros((len(trials), space.dims + 1), dtype=np.intp)
        for row, trial in zip(pairs, trials, strict=True):
            for i, n in axes:
                row[i] = trial.suggest_int(space.names[i], 0, n - 1)
            row[-1] = trial.suggest_int("configuration", 0, len(labels) - 1)
        keys = [tuple(int(v) for v in row) for row in pairs]
        new = [k for k in dict.fromkeys(keys) if k not in known][: budget - len(known)]
        stale = stale + 1 if not new else 0
        if new:
            values = evaluate_pairs(problem, names, criterion, np.array(new, dtype=np.intp))
            known.update(zip(new, values, strict=True))
        for trial, key in zip(trials, keys, strict=True):
            value = known.get(key)
            if value is None:  # beyond the budget: not evaluated
                study.tell(trial, state=optuna.trial.TrialState.FAIL)
                continue
            told = np.where(np.isfinite(value), value, PENALTY)
            study.tell(trial, [float(v) for v in told])
        progress(len(known), budget, "pairs evaluated")
    pairs_out = np.array(list(known), dtype=np.intp).reshape(-1, space.dims + 1)
    values_out = np.array(list(known.values()), dtype=float).reshape(-1, len(names))
    return pairs_out, values_out, len(known)


def evaluate_pairs(
    problem: PlacementProblem, names: Sequence[str], criterion: Criterion, pairs: NDArray[np.intp]
) -> FloatArray:
    """Objectives (n, len(names)) of (grid indices..., configuration) pairs (n, d + 1); NaN where
    the pair is infeasible."""
    labels = configurations(problem.robot, problem.task)
    out = np.full((len(pairs), len(names)), np.nan)
    plain = criterion.with_kind("index-ed")
    for c, label in enumerate(labels):
        rows = np.flatnonzero(pairs[:, -1] == c)
        if not len(rows):
            continue
        task = replace(problem.task, configuration=label)
        ev = evaluate(problem.robot, task, problem.space.bases(pairs[rows, :-1]), plain)
        for j, name in enumerate(names):
            column = np.asarray(getattr(ev, OBJECTIVES[name][0]), dtype=float)
            out[rows, j] = np.where(ev.feasible, column, np.nan)
    return out
