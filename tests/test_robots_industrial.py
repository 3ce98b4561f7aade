"""Built-in industrial arms: parameters, published gravity torques and closed-form IK checked by FK."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from baseplace.kernels.chain import replace_arrays
from baseplace.kernels.ik_spherical import LABELS_8, spherical_wrist
from baseplace.kernels.reasons import Reason
from baseplace.kernels.spatial import rot_x, rot_z, rpy_to_matrix
from baseplace.model.ik_closed import TOOL_DOWN
from baseplace.model.industrial import puma560, ur5e, ur10e
from baseplace.model.registry import BUILTIN_ROBOTS, load_robot

INDUSTRIAL = {"puma560": puma560, "ur5e": ur5e, "ur10e": ur10e}
MODELS = {name: factory() for name, factory in INDUSTRIAL.items()}

# FK of an IK solution must return the target: 1e-9 m / 1e-9 (rotation entries) is far below any
# physical tolerance and far above double rounding through six joints.
POSE_ATOL = 1e-9

angles = st.lists(st.floats(-np.pi, np.pi, allow_nan=False), min_size=6, max_size=6)


def _pose_error(model, q, target):
    tool = model.forward_kinematics(q).tool
    return np.abs(tool - target).max(axis=(-1, -2))


# --- parameters and registry --------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(BUILTIN_ROBOTS))
def test_every_builtin_builds_with_finite_parameters(name):
    model = load_robot(name)
    chain = model.chain
    for array in (
        chain.joint_rotation,
        chain.joint_translation,
        chain.mass,
        chain.com,
        chain.inertia,
        chain.tool_rotation,
        chain.tool_translation,
    ):
        assert np.all(np.isfinite(array))
    assert np.all(chain.mass >= 0)
    # inertia tensors are symmetric positive semi-definite and satisfy the triangle inequality
    assert_allclose(chain.inertia, np.swapaxes(chain.inertia, -1, -2))
    principal = np.linalg.eigvalsh(chain.inertia)
    assert np.all(principal >= -1e-12)
    # The Puma's published inertias are not all physical: link 1 is a massless effective inertia
    # about joint 1 alone, and link 3's (0.066, 0.086, 0.0125) breaks the triangle inequality.
    if name != "puma560":
        for moments in principal:
            assert moments[0] + moments[1] >= moments[2] - 1e-12
    result = model.inverse_kinematics(model.forward_kinematics(np.zeros(model.n_joints)).tool_point)
    assert result.q.shape == (len(model.ik.labels), model.n_joints)
    assert BUILTIN_ROBOTS[name][1]


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
def test_industrial_arms_are_registered_with_sources(name):
    assert name in BUILTIN_ROBOTS
    model = MODELS[name]
    assert model.source
    assert model.energy_joints == tuple(range(6))
    assert model.critic_joint == 1
    assert np.all(np.isfinite(model.position_limits))
    assert model.ik.labels == LABELS_8


def test_universal_robot_ratings():
    # UR's ROS 2 description, config/<arm>/joint_limits.yaml (tests/test_ur_description.py checks
    # every limit against a URDF built from those files): +-360 deg, the elbow +-180 deg
    assert_allclose(MODELS["ur5e"].torque_limits, [150, 150, 150, 28, 28, 28])
    assert_allclose(MODELS["ur10e"].torque_limits, [330, 330, 150, 56, 56, 56])
    ranges = np.deg2rad([360, 360, 180, 360, 360, 360])
    for name in ("ur5e", "ur10e"):
        assert_allclose(MODELS[name].position_limits, np.stack([-ranges, ranges], axis=-1))
    assert_allclose(np.rad2deg(MODELS["ur5e"].velocity_limits), [180] * 6)
    assert_allclose(np.rad2deg(MODELS["ur10e"].velocity_limits), [120, 120, 180, 180, 180, 180])


def test_ur_inertias_are_the_descriptions_not_cylinders():
    # physical_parameters.yaml 'tensor' (in the DH frames, see the industrial module docstring):
    # the long links' moments across their length, the UR10e upper arm's 0.771 kg m^2 where a
    # solid cylinder of its mass and length (r = 75 mm, 613 mm) gives 0.427
    assert_allclose(np.diag(MODELS["ur10e"].chain.inertia[1]), [0.02814, 0.77068, 0.76943])
    assert_allclose(np.diag(MODELS["ur5e"].chain.inertia[1]), [0.01505885, 0.33388086, 0.33247207])
    assert_allclose(MODELS["ur10e"].chain.inertia[1][0, 2], -0.01561)


def test_ur_masses_sum_to_the_datasheet_weight():
    # e-Series datasheets: UR5e 20.6 kg, UR10e 33.5 kg including the base (not in the chain)
    assert 16.0 < MODELS["ur5e"].chain.mass.sum() < 20.6
    assert 29.0 < MODELS["ur10e"].chain.mass.sum() < 33.5


def test_ur5e_reach_matches_the_datasheet():
    # stretched out horizontally (q2 = 0, q3 = 0): |a2| + |a3| from the shoulder axis
    tool = MODELS["ur5e"].forward_kinematics(np.zeros(6)).tool
    assert_allclose(-tool[0, 3], 0.425 + 0.3922)


# --- published gravity torques ------------------------------------------------------------------

# Robotics Toolbox for MATLAB, unit_test/SerialLinkTest.m, gravload_test (petercorke/
# robotics-toolbox-matlab), for mdl_puma560 - the same link parameters as ours (its d1 = 0
# does not change gravity torques). The figures are printed to 4 decimals, so they carry up to
# 5e-5 N m of rounding; the tolerance is that half unit of the last digit.
GRAVLOAD_REFERENCE = [
    ([0, np.pi / 4, -np.pi, 1, np.pi / 4, 0], [-0.0000, 31.6334, 6.0286, -0.0119, 0.0218, 0.0]),
    ([0, np.pi / 2, -np.pi, 1, np.pi / 2, 0], [0.0000, 7.7198, 8.7439, -0.0238, -0.0000, 0.0]),
]


@pytest.mark.parametrize(("q", "expected"), GRAVLOAD_REFERENCE)
def test_puma560_gravity_torques_match_the_toolbox(q, expected):
    tau = MODELS["puma560"].inverse_dynamics(q, np.zeros(6), np.zeros(6))
    assert_allclose(tau, expected, atol=5e-5)


# Same file, inertia_test: the joint-space inertia at qn, with each motor's armature G^2 Jm on the
# diagonal as the toolbox adds it. Printed to 4 decimals: tolerance half a unit of the last digit.
PUMA_INERTIA_QN = [
    [3.6591, -0.4042, 0.1013, -0.0021, -0.0015, -0.0000],
    [-0.4042, 4.4128, 0.3504, -0.0008, 0.0017, 0.0000],
    [0.1013, 0.3504, 0.9377, -0.0008, 0.0008, 0.0000],
    [-0.0021, -0.0008, -0.0008, 0.1925, 0.0000, 0.0000],
    [-0.0015, 0.0017, 0.0008, 0.0000, 0.1713, 0.0000],
    [-0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
]


def test_puma560_inertia_matrix_matches_the_toolbox():
    model = MODELS["puma560"]
    q = np.array([0, np.pi / 4, -np.pi, 1, np.pi / 4, 0])
    zero = np.zeros(6)
    gravity = model.inverse_dynamics(q, zero, zero)
    columns = [model.inverse_dynamics(q, zero, unit) - gravity for unit in np.eye(6)]
    inertia = np.stack(columns, axis=-1)
    assert_allclose(inertia, PUMA_INERTIA_QN, atol=5e-5)


# --- closed-form IK -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
@settings(max_examples=60)
@given(q=angles)
def test_every_ik_solution_reaches_the_target(name, q):
    model = MODELS[name]
    target = model.forward_kinematics(np.array(q)).tool
    solutions, reason = model.ik.solve(model.chain, target)
    assert solutions.shape == (8, 6) and reason.shape == (8,)
    found = reason == Reason.FEASIBLE
    assert found.sum() >= 1
    assert np.all(np.isnan(solutions[~found]))
    assert np.all(_pose_error(model, solutions[found], target) < POSE_ATOL)


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
@settings(max_examples=40)
@given(q=angles, wrist=st.sampled_from([0.0, np.pi, -np.pi]), elbow=st.booleans())
def test_ik_at_singular_wrist_and_stretched_elbow(name, q, wrist, elbow):
    """q5 = 0 or pi (axes 4 and 6 aligned) and, optionally, the arm stretched out."""
    q = np.array(q)
    q[4] = wrist
    if elbow:
        q[2] = 0.0 if name != "puma560" else -np.arctan2(0.4318, 0.0203)
    model = MODELS[name]
    target = model.forward_kinematics(q).tool
    solutions, reason = model.ik.solve(model.chain, target)
    found = reason == Reason.FEASIBLE
    assert found.sum() >= 1
    assert np.all(_pose_error(model, solutions[found], target) < POSE_ATOL)


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
def test_ik_finds_the_generating_configuration(name):
    model = MODELS[name]
    q = np.random.default_rng(11).uniform(-np.pi, np.pi, (300, 6))
    target = model.forward_kinematics(q).tool
    solutions, reason = model.ik.solve(model.chain, target)
    distance = np.abs((solutions - q[:, None, :] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
    assert np.all(np.nanmin(distance, axis=-1) < 1e-7)
    # batched over a leading shape, and equal to solving one target at a time
    grid, grid_reason = model.ik.solve(model.chain, target[:12].reshape(3, 4, 4, 4))
    assert grid.shape == (3, 4, 8, 6)
    for k in range(12):
        single, single_reason = model.ik.solve(model.chain, target[k])
        assert_allclose(grid.reshape(12, 8, 6)[k], single, atol=0, equal_nan=True)
        assert np.array_equal(grid_reason.reshape(12, 8)[k], single_reason)


def test_puma560_has_eight_distinct_solutions_at_a_generic_pose():
    model = MODELS["puma560"]
    target = model.forward_kinematics([0.3, 0.5, -2.0, 0.4, 0.7, -0.2]).tool
    solutions, reason = model.ik.solve(model.chain, target)
    assert np.all(reason == Reason.FEASIBLE)
    assert len({tuple(np.round(s, 6)) for s in solutions}) == 8


def test_labels_describe_the_branches():
    """front: the wrist ahead of joint 1's heading; noflip: sin(q5) >= 0; up: elbow above."""
    for name, model in MODELS.items():
        target = model.forward_kinematics([0.3, -0.9, 1.2, 0.4, 0.7, -0.2]).tool
        solutions, reason = model.ik.solve(model.chain, target)
        assert np.all(reason == Reason.FEASIBLE), name
        for label, q in zip(LABELS_8, solutions, strict=True):
            shoulder, elbow, wrist = label.split("-")
            frames = model.forward_kinematics(q).frames
            heading = frames[0, :3, 0]  # body 1's x axis, horizontal
            wrist_centre = frames[4, :3, 3]
            assert (wrist_centre[:2] @ heading[:2] > 0) == (shoulder == "front"), (name, label)
            assert (np.sin(q[4]) >= 0) == (wrist == "noflip"), (name, label)
            # elbow above the shoulder-wrist line, in the vertical plane of the arm
            # shoulder on joint 2's axis, elbow on joint 3's, the arm's end on joint 4's (UR) or
            # at the wrist centre (Puma): body origins 2, 3 and 4, seen in the arm's plane
            shoulder_pt, elbow_pt, arm_end = frames[1, :3, 3], frames[2, :3, 3], frames[3, :3, 3]
            reach = (arm_end - shoulder_pt)[:2] @ heading[:2]
            rise = (arm_end - shoulder_pt)[2]
            e_reach = (elbow_pt - shoulder_pt)[:2] @ heading[:2]
            e_rise = (elbow_pt - shoulder_pt)[2]
            line_height = rise * e_reach / reach
            assert (e_rise > line_height) == (elbow == "up"), (name, label)


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
def test_far_targets_are_unreachable(name):
    model = MODELS[name]
    target = np.eye(4)
    target[:3, 3] = (5.0, 1.0, 0.5)
    solutions, reason = model.ik.solve(model.chain, target)
    assert np.all(reason == Reason.UNREACHABLE)
    assert np.all(np.isnan(solutions))


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
def test_ik_respects_joint_offsets_and_the_tool(name):
    model = MODELS[name]
    rng = np.random.default_rng(12)
    chain = replace_arrays(
        model.chain,
        joint_offset=rng.uniform(-1, 1, 6),
        tool_rotation=rpy_to_matrix([0.3, -0.2, 0.5]),
        tool_translation=np.array([0.02, -0.01, 0.15]),
    )
    shifted = replace(model, chain=chain)
    q = rng.uniform(-np.pi, np.pi, (50, 6))
    target = shifted.forward_kinematics(q).tool
    solutions, reason = shifted.ik.solve(chain, target)
    found = reason == Reason.FEASIBLE
    assert np.all(found.any(axis=-1))
    assert np.all(_pose_error(shifted, solutions[found], np.repeat(target[:, None], 8, 1)[found]) < POSE_ATOL)


@pytest.mark.parametrize("name", sorted(INDUSTRIAL))
def test_point_targets_get_the_tool_pointing_down(name):
    model = MODELS[name]
    point = np.array([0.4, 0.2, 0.3])
    result = model.inverse_kinematics(point)
    assert result.labels == LABELS_8
    assert result.feasible.any()
    tool = model.forward_kinematics(result.q[result.feasible]).tool
    assert_allclose(tool[:, :3, 3], np.broadcast_to(point, (len(tool), 3)), atol=POSE_ATOL)
    assert_allclose(tool[:, :3, :3], np.broadcast_to(TOOL_DOWN, (len(tool), 3, 3)), atol=POSE_ATOL)


def test_model_ik_applies_position_limits():
    model = MODELS["puma560"]
    target = model.forward_kinematics([0.2, 0.6, -2.5, 0.3, 0.8, 0.1]).tool
    result = model.inverse_kinematics(target)
    low, high = model.position_limits.T
    inside = np.all((result.q >= low - 1e-9) & (result.q <= high + 1e-9), axis=-1)
    assert np.all(inside[result.feasible])
    assert np.all(result.reason[~inside] == Reason.POSITION_LIMIT)
    assert result.feasible.any()
    assert np.all(_pose_error(model, result.q[result.feasible], target) < POSE_ATOL)


def test_spherical_wrist_decomposition_round_trips():
    rng = np.random.default_rng(13)
    x = rng.uniform(-np.pi, np.pi, (100, 3))
    for alpha, beta in [(np.pi / 2, -np.pi / 2), (-np.pi / 2, np.pi / 2), (np.pi / 2, np.pi / 2)]:
        rotation = rot_z(x[:, 0]) @ rot_x(alpha) @ rot_z(x[:, 1]) @ rot_x(beta) @ rot_z(x[:, 2])
        x4, x5, x6 = spherical_wrist(rotation, alpha, beta)
        for w in range(2):
            rebuilt = rot_z(x4[:, w]) @ rot_x(alpha) @ rot_z(x5[:, w]) @ rot_x(beta) @ rot_z(x6[:, w])
            assert_allclose(rebuilt, rotation, atol=1e-12)
    # the singular wrist (x5 = 0) still gives an exact solution
    rotation = rot_z(0.4) @ rot_x(np.pi / 2) @ rot_x(-np.pi / 2) @ rot_z(0.3)
    x4, x5, x6 = spherical_wrist(rotation[None], np.pi / 2, -np.pi / 2)
    rebuilt = rot_z(x4[0, 0]) @ rot_x(np.pi / 2) @ rot_z(x5[0, 0]) @ rot_x(-np.pi / 2) @ rot_z(x6[0, 0])
    assert_allclose(rebuilt, rotation, atol=1e-12)


@pytest.mark.parametrize("name", ["ur5e", "ur10e"])
@pytest.mark.parametrize("wrist", [1e-12, 3e-11, 1e-10, 1e-9, 1e-7, 1e-5])
@pytest.mark.parametrize("elbow", [0.0, 1e-9, np.pi])
def test_ur_ik_near_a_wrist_singularity_with_the_arm_stretched(name, wrist, elbow):
    """Found by hypothesis: q5 = 1e-12 with the elbow straight lost every solution."""
    model = MODELS[name]
    q = np.array([0.3, -0.2, elbow, -2.625, wrist, 0.7])
    target = model.forward_kinematics(q).tool
    solutions, reason = model.ik.solve(model.chain, target)
    found = reason == Reason.FEASIBLE
    assert found.sum() >= 1
    assert np.all(_pose_error(model, solutions[found], target) < POSE_ATOL)
