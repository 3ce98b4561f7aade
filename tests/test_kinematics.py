"""Forward kinematics against textbook DH products; inverse kinematics checked by forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import dh_modified, dh_standard
from hypothesis import given, settings
from hypothesis import strategies as st
from test_dynamics import asymmetric_arm

from baseplace import RobotModel, load_robot
from baseplace.kernels.kinematics import forward_kinematics, geometric_jacobian
from baseplace.kernels.reasons import Reason
from baseplace.model.ik_numeric import NumericIK


@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_forward_kinematics_is_the_product_of_dh_transforms(convention: str) -> None:
    rng = np.random.default_rng(3)
    table = rng.uniform(-0.6, 0.6, size=(6, 4))
    from baseplace.kernels.dh import chain_from_dh

    chain = chain_from_dh(
        table,
        convention=convention,
        mass=np.ones(6),
        com=np.zeros((6, 3)),
        inertia=np.zeros((6, 3, 3)),
        tool_translation=[0.1, 0.2, 0.3],
    )
    q = rng.uniform(-3, 3, size=(10, 6))
    kin = forward_kinematics(chain, q)
    for k in range(10):
        pose = np.eye(4)
        for i in range(6):
            if convention == "modified":
                a, alpha, d, theta = table[i]
                pose = pose @ dh_modified(a, alpha, d, theta + q[k, i])
            else:
                d, theta, a, alpha = table[i]
                pose = pose @ dh_standard(d, theta + q[k, i], a, alpha)
        tool = pose.copy()
        tool[:3, 3] += pose[:3, :3] @ [0.1, 0.2, 0.3]
        np.testing.assert_allclose(kin.tool[k], tool, atol=1e-12)
        if convention == "modified":
            np.testing.assert_allclose(kin.frames[k, -1], pose, atol=1e-12)


def test_paper_arm_geometry() -> None:
    arm = load_robot("paper-arm")
    kin = arm.forward_kinematics(np.zeros(6))
    # column 1 m, upper arm along x2 (horizontal at q2 = 0), forearm along -y3 (down at q3 = 0)
    np.testing.assert_allclose(kin.frames[0, :3, 3], [0, 0, 1])
    np.testing.assert_allclose(kin.frames[2, :3, 3], [1, 0, 1], atol=1e-15)
    np.testing.assert_allclose(kin.tool_point, [1, 0, 0], atol=1e-15)
    stretched = arm.forward_kinematics([0, 0, np.pi / 2, 0, 0, 0]).tool_point
    np.testing.assert_allclose(stretched, [2, 0, 1], atol=1e-15)


reachable_points = st.tuples(
    st.floats(0.05, 1.95), st.floats(-np.pi, np.pi), st.floats(-np.pi / 2, np.pi / 2)
).map(
    lambda s: np.array(
        [s[0] * np.cos(s[2]) * np.cos(s[1]), s[0] * np.cos(s[2]) * np.sin(s[1]), 1 + s[0] * np.sin(s[2])]
    )
)


@settings(max_examples=200)
@given(reachable_points)
def test_every_paper_arm_branch_reaches_the_target(point: np.ndarray) -> None:
    arm = load_robot("paper-arm")
    result = arm.inverse_kinematics(point)
    assert result.labels == ("front-up", "front-down", "back-up", "back-down")
    assert result.feasible.all()
    reached = arm.forward_kinematics(result.q).tool_point
    np.testing.assert_allclose(reached, np.broadcast_to(point, reached.shape), atol=1e-9)


def test_elbow_labels_mean_what_they_say() -> None:
    arm = load_robot("paper-arm")
    point = np.array([1.2, 0.4, 1.3])
    result = arm.inverse_kinematics(point)
    frames = arm.forward_kinematics(result.q).frames
    elbows = frames[..., 2, :3, 3]  # frame 3's origin is the elbow
    headings = frames[..., 0, :3, 0]  # frame 1's x axis: where joint 1 points the arm's plane
    shoulder = np.array([0.0, 0.0, 1.0])
    for label, elbow, heading in zip(result.labels, elbows, headings, strict=True):
        # height of the elbow above the straight shoulder–wrist line, at the elbow's reach
        reach = lambda p: np.hypot(p[0], p[1]) * np.sign(p[:2] @ point[:2])  # noqa: E731
        line_height = shoulder[2] + (point[2] - shoulder[2]) * reach(elbow) / reach(point)
        above = elbow[2] > line_height
        assert above == label.endswith("up"), label
        heading_front = heading[:2] @ point[:2] > 0
        assert heading_front == label.startswith("front"), label


def test_unreachable_and_nan_targets_are_flagged_not_zero() -> None:
    arm = load_robot("paper-arm")
    result = arm.inverse_kinematics(np.array([[3.0, 0.0, 1.0], [np.nan, 0.0, 0.0], [1.0, 0.0, 1.0]]))
    assert (result.reason[0] == Reason.UNREACHABLE).all()
    assert (result.reason[1] == Reason.NOT_FINITE).all()
    assert result.feasible[2].all()
    assert np.isnan(result.q[0]).all()


def test_position_limits_make_branches_infeasible() -> None:
    base = load_robot("paper-arm")
    limits = np.tile([-np.pi, np.pi], (6, 1))
    limits[2] = [-0.1, np.pi / 2]  # the elbow may not fold past the straight arm on one side
    arm = RobotModel(name="limited", chain=base.chain, position_limits=limits, ik=base.ik)
    result = arm.inverse_kinematics(np.array([1.5, 0.3, 1.5]))
    q3 = result.q[..., 2]
    assert ((result.reason == Reason.POSITION_LIMIT) == ~((q3 >= -0.1) & (q3 <= np.pi / 2))).all()
    assert (result.reason == Reason.POSITION_LIMIT).any() and result.feasible.any()


def test_numeric_ik_finds_the_branch_of_the_pose_it_came_from() -> None:
    chain = asymmetric_arm("standard")
    robot = RobotModel(name="numeric", chain=chain)
    # axes 1 and 2 (and 2 and 3) are neither perpendicular nor parallel: only the wrist has a sign
    assert robot.ik.labels == ("noflip", "flip")
    rng = np.random.default_rng(5)
    q_true = rng.uniform(-2, 2, size=(20, 6))
    targets = robot.forward_kinematics(q_true).tool
    result = robot.inverse_kinematics(targets)
    reached = robot.forward_kinematics(np.where(result.feasible[..., None], result.q, 0.0)).tool
    err = np.abs(reached - targets[:, None]).max(axis=(-1, -2))
    assert (err[result.feasible] < 1e-9).all()
    # the pose's own joint vector is on one branch: that configuration finds it (or its twin)
    branch = robot.ik.branches.code(chain, q_true)
    assert result.feasible[np.arange(20), branch].mean() >= 0.95
    # every solution is on the branch its label names
    codes = robot.ik.branches.code(chain, np.nan_to_num(result.q))
    assert (codes[result.feasible] == np.nonzero(result.feasible)[1]).all()


def test_a_chain_with_a_closed_form_gets_it_by_default() -> None:
    ur = load_robot("ur5e")
    assert type(RobotModel(name="again", chain=ur.chain).ik).__name__ == "RecognisedIK"


def test_numeric_ik_of_a_ur_finds_the_closed_forms_solutions() -> None:
    ur = load_robot("ur5e")
    ik = NumericIK.for_chain(ur.chain, ur.position_limits)  # not the closed form it would get
    numeric = RobotModel(name="numeric-ur", chain=ur.chain, position_limits=ur.position_limits, ik=ik)
    assert len(set(numeric.ik.labels)) == 8  # shoulder, elbow and wrist signs
    rng = np.random.default_rng(11)
    targets = ur.forward_kinematics(rng.uniform(-2.5, 2.5, size=(30, 6))).tool
    closed, found = ur.inverse_kinematics(targets), numeric.inverse_kinematics(targets)
    for t in range(30):
        expected = closed.q[t][closed.feasible[t]]
        got = found.q[t][found.feasible[t]]
        assert len(got) >= len(expected) - 1  # a branch may be missed, rarely
        for q in got:  # each numeric solution is one of the closed form's eight (modulo turns)
            gap = np.abs((expected - q + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
            assert gap.min() < 1e-6


def test_jacobian_matches_finite_differences() -> None:
    chain = asymmetric_arm("modified", prismatic=True)
    q = np.random.default_rng(9).uniform(-2, 2, 6)
    jac, kin = geometric_jacobian(chain, q)
    eps = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = eps
        plus, minus = forward_kinematics(chain, q + dq).tool, forward_kinematics(chain, q - dq).tool
        np.testing.assert_allclose(jac[:3, i], (plus[:3, 3] - minus[:3, 3]) / (2 * eps), atol=1e-7)
        skew = (plus[:3, :3] - minus[:3, :3]) / (2 * eps) @ kin.tool[:3, :3].T
        np.testing.assert_allclose(jac[3:, i], [skew[2, 1], skew[0, 2], skew[1, 0]], atol=1e-7)


def test_a_three_joint_arm_has_both_elbows() -> None:
    """On an arm with no wrist the elbow is judged against the tool point, and both elbows of a
    point are found (judged against joint 3's own origin, every solution read as elbow up)."""
    from baseplace.kernels.dh import chain_from_dh

    rows = [[0.0, 0.0, 0.5, 0.0], [0.0, np.pi / 2, 0.0, 0.0], [0.6, 0.0, 0.0, 0.0]]  # modified DH
    chain = chain_from_dh(
        rows,
        convention="modified",
        mass=[1.0, 1.0, 1.0],
        com=np.zeros((3, 3)),
        inertia=np.zeros((3, 3, 3)),
        tool_translation=[0.5, 0.0, 0.0],
    )
    arm = RobotModel(name="3r", chain=chain)
    assert arm.ik.labels == ("front-up", "front-down", "back-up", "back-down")
    rng = np.random.default_rng(4)
    q = rng.uniform(-2.5, 2.5, size=(100, 3))
    points = arm.forward_kinematics(q).tool_point
    codes = arm.ik.branches.code(chain, q)
    assert set(codes.tolist()) == {0, 1, 2, 3}
    result = arm.inverse_kinematics(points)
    assert result.feasible.all(axis=-1).mean() > 0.95  # every branch of (nearly) every point
    reached = arm.forward_kinematics(result.q[result.feasible]).tool_point
    expected = np.broadcast_to(points[:, None], result.q.shape)[result.feasible]
    np.testing.assert_allclose(reached, expected, atol=1e-9)
