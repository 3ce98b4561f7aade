"""The paper's qualitative claims, checked on its examples with exhaustive search on coarse grids.

docs/conventions.md: the paper's tables cannot serve as reference values, but its qualitative claims can
be checked. Claims that do not hold under our conventions are recorded here as such, so that a change
which silently flips one is noticed.
"""

from __future__ import annotations

import numpy as np
import pytest

from baseplace import Criterion, Move, Task, load_robot
from baseplace.evaluate import evaluate

ARM = load_robot("paper-arm")
EXAMPLES = {
    # name: (P_A, P_B, human base, x range, y range)
    "example3": ([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], [0, 0, 0], (-1, 1), (-1, 1)),
    "example4": ([0.8, 0, 1], [-0.8, 0, 1.15], [0, 0, 0], (-2, 2), (-2, 2)),
    "example5": ([0.5, -1, 1], [-0.5, 1, 1], [-0.5, -0.5, 0], (-1, 1), (-1, 1)),
}


def floor_grid(x: tuple[float, float], y: tuple[float, float], step: float) -> np.ndarray:
    xs = np.arange(x[0], x[1] + step / 2, step)
    ys = np.arange(y[0], y[1] + step / 2, step)
    xx, yy = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)], axis=-1)


def example(name: str) -> tuple[Task, np.ndarray, np.ndarray]:
    a, b, human, x, y = EXAMPLES[name]
    return Task((Move(a, b, 1.0),)), np.array([human], dtype=float), floor_grid(x, y, 0.05)


@pytest.mark.parametrize("name", EXAMPLES)
@pytest.mark.parametrize("kind", ["index-ed", "energy"])
def test_the_searched_base_beats_the_human_base(name: str, kind: str) -> None:
    task, human, grid = example(name)
    at_human = evaluate(ARM, task, human, Criterion(kind))
    over_grid = evaluate(ARM, task, grid, Criterion(kind))
    assert at_human.feasible[0]
    assert np.min(over_grid.cost) < at_human.cost[0]


def test_larger_gamma_trades_energy_for_a_lower_peak_critic_torque() -> None:
    task, _, grid = example("example3")
    torques, energies = [], []
    for gamma in (0.0, 1.0, 2.0, 4.0):
        ev = evaluate(ARM, task, grid, Criterion("pacs-t", gamma=gamma))
        best = int(np.argmin(ev.cost))
        torques.append(ev.critic_torque_nm[best])
        energies.append(ev.energy_j[best])
    # exact optima of E * T^gamma: T cannot rise and E cannot fall as gamma grows
    assert all(np.diff(torques) <= 1e-9) and torques[-1] < torques[0]
    assert all(np.diff(energies) >= -1e-9) and energies[-1] > energies[0]


def test_example4_midway_base_costs_more_than_moving_aside() -> None:
    task, human, grid = example("example4")
    midway = evaluate(ARM, task, human, Criterion("energy"))
    over_grid = evaluate(ARM, task, grid, Criterion("energy"))
    assert midway.energy_j[0] > 1.5 * np.min(over_grid.cost)


def test_example5_signed_energy_vanishes_on_the_bisector() -> None:
    """Not a claim of the paper but a flaw of its signed energy: P_A and P_B are at one height, so a
    base on their perpendicular bisector starts and ends the move in mirror poses, and every joint's
    net signed work is zero. The absolute work does not vanish there."""
    task, _, _ = example("example5")
    on_bisector = np.array([[-0.6, -0.3, 0.0]])  # the bisector of P_A, P_B is y = x / 2
    signed = evaluate(ARM, task, on_bisector, Criterion("index-ed"))
    absolute = evaluate(ARM, task, on_bisector, Criterion("absolute-work"))
    assert signed.feasible[0]
    assert signed.index_ed[0] < 1e-9 * absolute.absolute_work_j[0]
    assert absolute.cost[0] > 1.0
