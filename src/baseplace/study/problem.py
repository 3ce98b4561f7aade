"""A placement problem: the robot, its task, where its base may go, and how a base is judged."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import FieldError
from ..evaluate import evaluate
from ..evaluation import Evaluation
from ..model.robot import RobotModel
from ..model.task import Criterion, Task
from ..search import SearchSpace

FloatArray = NDArray[np.float64]
#: ``progress(done, total, note)``: how far a long step is, for a textual indicator.
Progress = Callable[[int, int, str], None]


def quiet(done: int, total: int, note: str) -> None:
    """A progress callable that shows nothing."""
    del done, total, note


#: Heights (z values of the space) tried beneath each target when z is a free coordinate.
BENEATH_HEIGHTS = 11


def beneath_targets(task: Task, space: SearchSpace, human: ArrayLike) -> FloatArray:
    """Bases directly beneath each target of ``task``: starts worth searching from.

    For an arm whose first joint turns about the vertical through its base, a base beneath a
    target puts that axis close to the target: the arm reaches it with the first joint at
    almost any angle, and the cycle need not turn that joint much for it. Such bases are often
    the cheapest, in a basin about 0.1 m across that a coarse lattice of the space misses
    (3 of the 20 random plane tasks of ``benchmarks/bench_search.py``).

    Parameters
    ----------
    task : Task
    space : SearchSpace
    human : array_like, shape (space.dims,)
        The designer's base, whose yaw the bases keep.

    Returns
    -------
    bases : ndarray, shape (k, space.dims)
        ``x, y`` of each distinct target, ``z`` at up to :data:`BENEATH_HEIGHTS` values spread
        over the space's, yaw the human's.
    """
    targets = [m.start for m in task.moves] + [m.goal for m in task.moves]
    xy = np.unique(np.round([t[:2, 3] if t.shape == (4, 4) else t[:2] for t in targets], 9), axis=0)
    heights = space.values[2]
    picks = np.unique(
        np.linspace(0, heights.size - 1, min(BENEATH_HEIGHTS, heights.size)).round().astype(int)
    )
    rows = [[x, y, z] for x, y in xy for z in heights[picks]]
    bases = np.tile(np.asarray(human, dtype=float)[: space.dims], (len(rows), 1))
    bases[:, :3] = rows
    return bases


class InputError(FieldError):
    """A problem that cannot be solved as posed, found while running: ``source: field: message``
    (``file`` may be empty; ``where`` is the field at fault, e.g. ``"search"``)."""


@dataclass(frozen=True, eq=False)
class PlacementProblem:
    """Where to put a robot's base for a task: what every study works on.

    Parameters
    ----------
    robot : RobotModel
    task : Task
    space : SearchSpace
        The candidate bases.
    criterion : Criterion
        What a base is judged by (index-ed by default).
    human : array-like, shape (3,) or (4,), optional
        The designer's base ``x, y, z`` [m] (and yaw [rad]); the space's centre when None.
    source : str
        Where the problem was read from (a task file's path), for messages.

    Examples
    --------
    >>> import baseplace as bp
    >>> from baseplace.search import SearchSpace
    >>> problem = bp.PlacementProblem(
    ...     bp.load_robot("paper-arm"),
    ...     bp.Task((bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),)),
    ...     SearchSpace.from_ranges({"x": "-1:0.1:1", "y": "-1:0.1:1", "z": 0}),
    ...     human=[0, 0, 0],
    ... )
    >>> problem.space.size
    441
    """

    robot: RobotModel
    task: Task
    space: SearchSpace
    criterion: Criterion = field(default_factory=Criterion)
    human: FloatArray | None = None
    source: str = ""

    def __post_init__(self) -> None:
        if self.human is not None:
            human = np.array(self.human, dtype=float).reshape(-1)
            if human.size not in (3, 4) or not np.all(np.isfinite(human)):
                raise ValueError(f"human base: expected 3 or 4 finite numbers, got {self.human!r}")
            human.setflags(write=False)
            object.__setattr__(self, "human", human)

    @property
    def human_given(self) -> bool:
        """Whether the designer's base was given (else the space's centre stands in for it)."""
        return self.human is not None

    def human_base(self) -> FloatArray:
        """The designer's base in the space's coordinates, shape (space.dims,): the given one
        (yaw 0 added when the space has a yaw and the base none), or the space's centre."""
        if self.human is None:
            centre = self.space.bases(self.space.centre_indices())
            human: FloatArray = centre[:3] if self.space.dims == 3 else centre
        else:
            human = self.human
        base = np.zeros(self.space.dims)
        base[: min(len(human), self.space.dims)] = human[: self.space.dims]
        return base

    def search_starts(self) -> FloatArray:
        """Bases worth searching from (k, space.dims): those beneath each target
        (:func:`beneath_targets`)."""
        return beneath_targets(self.task, self.space, self.human_base())

    def evaluate(self, bases: ArrayLike, criterion: Criterion | None = None) -> Evaluation:
        """Every criterion at bases (N, d) or one base (d,) ([m], [rad])."""
        arr = np.asarray(bases, dtype=float)
        return evaluate(self.robot, self.task, arr.reshape(-1, arr.shape[-1]), criterion or self.criterion)
