"""The fused move kernel (path -> RNEA -> criteria per base) equals the separate kernels composed,
each of which is checked against its own reference (Pinocchio, dense quadrature)."""

from __future__ import annotations

import numpy as np
import pytest

import baseplace as bp
from baseplace.kernels.criteria import joint_criteria, over_the_move, piece_times
from baseplace.kernels.move import move_criteria_of_paths, path_samples
from baseplace.kernels.quadrature import chebyshev_rule
from baseplace.kernels.trajectories import QUADRATURE_NODES, breakpoints, sample_pieces


@pytest.mark.parametrize("name", ["paper-arm", "puma560", "ur5e"])
@pytest.mark.parametrize("profile", ["cubic", "quintic", "trapezoidal"])
def test_fused_move_equals_the_kernels_composed(name: str, profile: str) -> None:
    robot = bp.load_robot(name).with_payload(2.5)  # the Puma carries motor armature
    rng = np.random.default_rng(7)
    q_start = rng.uniform(-2, 2, size=(300, robot.n_joints))  # 300 x 33 samples: the parallel kernel
    q_goal = q_start + rng.uniform(-2.5, 2.5, size=q_start.shape)
    duration = 0.8
    rule = chebyshev_rule(QUADRATURE_NODES[profile])
    cuts = breakpoints(profile) * duration
    times = piece_times(cuts, rule)
    q, qd, qdd = sample_pieces(profile, q_start, q_goal, duration, times)
    tau = robot.inverse_dynamics(q, qd, qdd)
    shape = (len(q_start), *times.shape, robot.n_joints)
    composed = joint_criteria(tau.reshape(shape), qd.reshape(shape), np.diff(cuts), rule)
    path = path_samples(profile, duration, times)
    for rows in (slice(None), slice(0, 2)):  # the parallel and the serial kernel
        fused = over_the_move(
            *move_criteria_of_paths(robot.chain, q_start[rows], q_goal[rows], path, rule),
            np.diff(cuts),
        )
        for got, expected in zip(fused, composed, strict=True):
            np.testing.assert_allclose(got, expected[rows], rtol=1e-12, atol=1e-10)


def test_an_element_with_a_nan_end_gets_nan_criteria_and_leaves_the_others_alone() -> None:
    # the evaluator marks configurations with no IK solution by NaN ends and relies on the
    # kernel to skip them; the others must come out as they do in a batch of their own
    robot = bp.load_robot("ur5e")
    rng = np.random.default_rng(3)
    q_start = rng.uniform(-2, 2, size=(300, robot.n_joints))  # 300 x 33 samples: the parallel kernel
    q_goal = q_start + rng.uniform(-1.5, 1.5, size=q_start.shape)
    rule = chebyshev_rule(QUADRATURE_NODES["cubic"])
    path = path_samples("cubic", 0.9, piece_times(breakpoints("cubic") * 0.9, rule))
    missing = np.zeros(len(q_start), dtype=bool)
    missing[[0, 7, 8, 299]] = True
    q_start[0, 2] = np.nan  # a start
    q_goal[[7, 8, 299], 4] = np.nan  # goals of the others
    for rows in (slice(None), slice(0, 10)):  # the parallel and the serial kernel
        start, goal, skip = q_start[rows], q_goal[rows], missing[rows]
        together = move_criteria_of_paths(robot.chain, start, goal, path, rule)
        alone = move_criteria_of_paths(robot.chain, start[~skip], goal[~skip], path, rule)
        for got, expected in zip(together, alone, strict=True):
            assert np.isnan(got[skip]).all()
            np.testing.assert_array_equal(got[~skip], expected)
