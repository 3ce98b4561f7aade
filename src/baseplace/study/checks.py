"""The checks that refuse a run which cannot succeed, before it spends any time."""

from __future__ import annotations

import time

import numpy as np

from ..evaluation import Evaluation
from ..kernels.reasons import Reason
from ..model.task import Criterion
from ..search import SearchSpace
from ..search.grid import DEFAULT_MAX_GRID
from .problem import FloatArray, InputError, PlacementProblem

#: Bases sampled to check that some base of a large space reaches the whole task.
REACH_SAMPLE = 2_000
#: Bases of the first try of the reach check (each further try doubles it).
REACH_STEP = 16


def check_reachable(problem: PlacementProblem, criterion: Criterion | None = None) -> None:
    """Raise :class:`InputError` if no base of the search space (or of a sample of it) can do
    the task, saying why the bases fail.

    The bases are tried a few at a time, the grid point nearest the human base first, and the
    check stops at the first feasible one: on a space a robot mostly reaches it costs one small
    evaluation.
    """
    space = problem.space
    if space.size <= REACH_SAMPLE:
        bases = space.bases(space.unravel(np.arange(space.size)))
        what = f"the {space.size:,} bases of the search space"
    else:
        bases = sample_bases(space, REACH_SAMPLE)
        what = f"{len(bases)} bases spread over the search space ({space.size:,} in all)"
    near_human = space.bases(space.nearest_indices(problem.human_base()))
    bases = np.vstack([near_human[None], bases])  # the grid point nearest the human base first
    reasons: list[str] = []
    step = REACH_STEP
    start = 0
    while start < len(bases):
        ev = problem.evaluate(bases[start : start + step], criterion)
        if ev.feasible.any():
            return
        reasons += [_cause(ev, i) for i in range(len(ev))]
        start += step
        step *= 2  # few tries where most bases work, few calls where none does
    texts, counts = np.unique(reasons, return_counts=True)
    common = str(texts[np.argmax(counts)])
    in_the_cell = common.startswith(("the pedestal", "a link hits")) or " hits " in common
    raise InputError(
        problem.source,
        "cell" if in_the_cell else "search",
        f"no base can do this task: none of {what} is feasible (most often: {common}); "
        + (
            "move or shrink what it names, or the search space"
            if in_the_cell
            else "move the search space or the task points"
        ),
    )


def _cause(ev: Evaluation, i: int) -> str:
    """Why base ``i`` fails, in words that many bases share: the reason's own text, but for the
    cell, what the pedestal stands in or what a link hits."""
    reason = Reason(int(ev.reason[i]))
    if reason == Reason.FOOTPRINT:
        return ev.reason_text(i)
    if reason == Reason.COLLISION and ev.contact_with[i] >= 0:
        return f"a link hits {ev.geometry_names[ev.contact_with[i]]}"
    return reason.text


def sample_bases(space: SearchSpace, n: int) -> FloatArray:
    """About ``n`` bases: an even sub-grid (every coordinate's ends included) plus the centre."""
    shape = np.array(space.shape)
    free = shape > 1
    per_axis = max(2, int(np.floor(n ** (1.0 / max(int(free.sum()), 1)))))
    axes = []
    for size in shape:
        k = min(int(size), per_axis)
        axes.append(np.unique(np.round(np.linspace(0, size - 1, k)).astype(np.intp)))
    mesh = np.meshgrid(*axes, indexing="ij")
    idx = np.stack([m.ravel() for m in mesh], axis=-1)
    idx = np.vstack([idx, space.centre_indices()[None]])
    return space.bases(idx)


def check_grid_size(problem: PlacementProblem, max_grid: int = DEFAULT_MAX_GRID) -> None:
    """Refuse an exhaustive search over more than ``max_grid`` bases, saying how many there are
    and how long they would take at a rate measured on a sample of them."""
    n = problem.space.size
    if n > max_grid:
        rate = seconds_per_base(problem)
        raise InputError(
            problem.source,
            "search",
            f"the exhaustive search would evaluate {n:,} bases ({problem.space.describe()}), more than "
            f"the limit of {max_grid:,}; at the {1e6 * rate:.0f} us per base measured here that is about "
            f"{_duration(n * rate)}; coarsen the ranges or raise --max-grid",
        )


def seconds_per_base(problem: PlacementProblem, sample: int = 512) -> float:
    """Wall time per base of an exhaustive pass, measured on about ``sample`` bases of the space."""
    bases = sample_bases(problem.space, sample)
    problem.evaluate(bases[:2])  # compiled code loads on the first call
    start = time.perf_counter()
    problem.evaluate(bases)
    return (time.perf_counter() - start) / len(bases)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
