"""Exact yaw symmetry and skipped branches: the shortcuts of the evaluator give what evaluating
every base on its own gives (brute force: one base per call, where nothing can be shared)."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

import baseplace as bp
from baseplace.evaluate import evaluate
from baseplace.evaluation import Evaluation
from baseplace.kernels.chain import replace_arrays
from baseplace.kernels.symmetry import turns_about_base_vertical
from baseplace.search import SearchSpace


def brute_force(
    robot: bp.RobotModel, task: bp.Task, bases: np.ndarray, criterion: bp.Criterion
) -> Evaluation:
    return Evaluation.concatenate([evaluate(robot, task, b[None], criterion) for b in bases])


def assert_same(got: Evaluation, expected: Evaluation) -> None:
    np.testing.assert_allclose(got.cost, expected.cost, rtol=1e-12)
    # where two configurations cost the same to the last bits, either may be kept (a tie)
    kept = got.configuration == expected.configuration
    assert kept.mean() > 0.5
    for f in fields(Evaluation):
        a, b = getattr(got, f.name), getattr(expected, f.name)
        if isinstance(a, np.ndarray) and a.ndim and len(a) == len(kept):
            a, b = a[kept], b[kept]
        if isinstance(a, np.ndarray) and a.dtype.kind == "f":
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9, err_msg=f.name)
        elif isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)


PALLETIZING = bp.Task(
    moves=(
        bp.Move([0.6, -0.3, 0.2], [0.0, 0.7, 0.4], duration_s=1.2, payload_kg=3.0),
        bp.Move([0.0, 0.7, 0.4], [0.6, -0.3, 0.2], duration_s=1.0, payload_kg=0.0),
    )
)


@pytest.mark.parametrize("name", ["ur5e", "puma560", "paper-arm"])
def test_yaws_share_dynamics_exactly(name: str) -> None:
    robot = bp.load_robot(name)
    assert turns_about_base_vertical(robot.chain)
    task = PALLETIZING if name != "paper-arm" else bp.Task((bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2]),))
    space = SearchSpace.from_ranges({"x": "-0.4:0.2:0.4", "y": "-0.4:0.4:0.4", "z": 0, "yaw": "-180:45:135"})
    bases = space.bases(space.unravel(np.arange(space.size)))
    for criterion in (
        bp.Criterion("index-ed"),
        bp.Criterion("pacs-t", gamma=2.0),
        bp.Criterion("absolute-work"),
    ):
        fast = evaluate(robot, task, bases, criterion)
        assert_same(fast, brute_force(robot, task, bases, criterion))
    assert fast.feasible.any() and not fast.feasible.all() or name == "paper-arm"


def test_a_joint_1_off_the_vertical_gets_no_shortcut() -> None:
    ur = bp.load_robot("ur5e")
    shifted = replace_arrays(
        ur.chain, joint_translation=ur.chain.joint_translation + np.array([0.05, 0.0, 0.0])
    )
    tilted_rotation = ur.chain.joint_rotation.copy()
    c, s = np.cos(0.1), np.sin(0.1)
    tilted_rotation[0] = tilted_rotation[0] @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    tilted = replace_arrays(ur.chain, joint_rotation=tilted_rotation)
    assert not turns_about_base_vertical(shifted) and not turns_about_base_vertical(tilted)
    # the closed form no longer fits the shifted chain: numeric IK, and every yaw on its own
    off = bp.RobotModel(name="shifted-ur", chain=shifted)
    space = SearchSpace.from_ranges({"x": 0.0, "y": 0.0, "z": 0.0, "yaw": "0:90:270"})
    bases = space.bases(space.unravel(np.arange(space.size)))
    fast = evaluate(off, PALLETIZING, bases, bp.Criterion("energy"))
    assert_same(fast, brute_force(off, PALLETIZING, bases, bp.Criterion("energy")))


def test_configurations_without_a_solution_are_skipped_as_nan() -> None:
    # most bases of this grid reach the points on some configurations only
    robot = bp.load_robot("ur10e")
    space = SearchSpace.from_ranges({"x": "-1.2:0.3:1.2", "y": "-1.2:0.6:1.2", "z": 0})
    bases = space.bases(space.unravel(np.arange(space.size)))
    fast = evaluate(robot, PALLETIZING, bases, bp.Criterion("energy"))
    assert_same(fast, brute_force(robot, PALLETIZING, bases, bp.Criterion("energy")))
    assert 0 < fast.feasible.sum() < len(bases)
