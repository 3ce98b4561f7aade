"""The designer's base against a searched one: the saving, in the units of the criterion."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..evaluation import Evaluation
from ..model.task import Criterion


def cost_under(criterion: Criterion, ev: Evaluation, i: int = 0) -> float:
    """Base ``i``'s cost under ``criterion``, from the criteria ``ev`` holds (``inf`` where it is
    infeasible), whatever criterion ``ev`` was evaluated by."""
    if not ev.feasible[i]:
        return math.inf
    return float(criterion.cost(ev.index_ed[i], ev.energy_j[i], ev.critic_torque_nm[i]))


@dataclass(frozen=True)
class Improvement:
    """How much a base saves against the designer's, under one criterion.

    Attributes
    ----------
    criterion : Criterion
    human_cost, best_cost : float
        ``inf`` for an infeasible base.
    """

    criterion: Criterion
    human_cost: float
    best_cost: float

    @property
    def saving(self) -> float:
        """``human_cost - best_cost`` in the criterion's unit; NaN unless both are feasible."""
        if math.isfinite(self.human_cost) and math.isfinite(self.best_cost):
            return self.human_cost - self.best_cost
        return math.nan

    @property
    def saving_percent(self) -> float | None:
        """The saving as a percentage of the human cost; None when that is infeasible or zero
        (a zero-cost human base has nothing to save in proportion)."""
        if not math.isfinite(self.saving) or self.human_cost == 0:
            return None
        return 100.0 * self.saving / self.human_cost

    @property
    def beats_human(self) -> bool:
        """Strictly cheaper than the human base (True as well when only it is feasible)."""
        return self.best_cost < self.human_cost


def improvement(criterion: Criterion, human: Evaluation, best: Evaluation) -> Improvement:
    """The first base of ``best`` against the first of ``human``, under ``criterion``."""
    return Improvement(criterion, cost_under(criterion, human), cost_under(criterion, best))
