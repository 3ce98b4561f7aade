"""Closed forms recognised from a chain's geometry: URDFs of the built-ins, ROS's UR URDFs, chains in
random frames, and arms that must not match. Forward kinematics for checking is Pinocchio's."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from helpers import example_robot_data, pinocchio_model
from numpy.testing import assert_allclose

from baseplace.io.urdf import load_urdf, parse_urdf, save_urdf, urdf_from_model
from baseplace.kernels.chain import PRISMATIC, Chain, replace_arrays
from baseplace.kernels.ik_spherical import LABELS_8
from baseplace.kernels.reasons import Reason
from baseplace.kernels.spatial import homogeneous, rot_x, rot_z, rpy_to_matrix
from baseplace.model.ik_closed import TOOL_DOWN
from baseplace.model.ik_recognise import RecognisedIK, recognise_closed_form
from baseplace.model.registry import load_robot
from baseplace.model.robot import RobotModel

# FK of a solution must give the target to this [m, and rotation entries]: far below any physical
# tolerance, far above rounding through six joints (and the 5e-12 rad of ROS's rounded pi/2).
POSE_ATOL = 1e-9
GEOMETRY = {"ur5e": "ur", "ur10e": "ur", "puma560": "puma"}
ROS_URS = ("ur3", "ur5", "ur10")


def _angle_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


def _random_joints(model: RobotModel, rng: np.random.Generator, count: int) -> np.ndarray:
    low, high = model.position_limits.T
    return rng.uniform(np.maximum(low, -np.pi), np.minimum(high, np.pi), (count, model.n_joints))


def _pin_tool(chain: Chain, q: np.ndarray) -> np.ndarray:
    """Tool poses (..., 4, 4) by Pinocchio from the chain's placements (joint offsets added)."""
    model = pinocchio_model(chain)
    data = model.createData()
    tool = pin.SE3(np.array(chain.tool_rotation), np.array(chain.tool_translation))
    flat = (q + chain.joint_offset).reshape(-1, chain.n_joints)
    out = np.full((len(flat), 4, 4), np.nan)
    for k, qk in enumerate(flat):
        if np.all(np.isfinite(qk)):
            pin.forwardKinematics(model, data, qk)
            out[k] = (data.oMi[chain.n_joints] * tool).homogeneous
    return out.reshape(*q.shape[:-1], 4, 4)


def _exported(name: str) -> RobotModel:
    return parse_urdf(urdf_from_model(load_robot(name)), source=f"{name}.urdf")


# --- URDFs of the built-ins ---------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(GEOMETRY))
def test_exported_builtin_is_recognised_and_solves_like_the_builtin(name, tmp_path):
    builtin = load_robot(name)
    save_urdf(builtin, tmp_path / f"{name}.urdf")
    model = load_urdf(tmp_path / f"{name}.urdf")
    solver = recognise_closed_form(model.chain)
    assert isinstance(solver, RecognisedIK)
    assert solver.geometry == GEOMETRY[name]
    assert solver.labels == LABELS_8 == builtin.ik.labels
    rng = np.random.default_rng(1)
    q = _random_joints(builtin, rng, 300)
    poses = _pin_tool(builtin.chain, q)
    points = poses[:100, :3, 3]
    for targets in (poses, points):
        expected, expected_reason = builtin.ik.solve(builtin.chain, targets)
        found, reason = solver.solve(model.chain, targets)
        assert found.shape == expected.shape
        assert np.array_equal(reason, expected_reason)
        feasible = reason == Reason.FEASIBLE
        assert feasible.sum() > 0.5 * feasible.size
        assert np.all(np.isnan(found[~feasible]))
        assert _angle_difference(found[feasible], expected[feasible]).max() < 1e-9
    # point targets get the tool pointing down, in the chain's base frame
    tool = _pin_tool(model.chain, found[feasible])
    assert_allclose(tool[:, :3, :3], np.broadcast_to(TOOL_DOWN, tool[:, :3, :3].shape), atol=POSE_ATOL)


@pytest.mark.parametrize("name", sorted(GEOMETRY))
def test_the_tool_and_payload_are_read_at_solve_time(name):
    """The solver is recognised once; a tool mounted later (and a payload) must be honoured."""
    builtin = load_robot(name)
    exported = _exported(name)
    model = replace(exported, ik=recognise_closed_form(exported.chain))
    rotation, translation = rpy_to_matrix([0.4, -0.3, 1.1]), np.array([0.03, -0.02, 0.21])
    builtin = builtin.with_tool(rotation, translation).with_payload(2.0)
    model = model.with_tool(rotation, translation).with_payload(2.0)
    q = _random_joints(builtin, np.random.default_rng(2), 100)
    targets = _pin_tool(builtin.chain, q)
    expected = builtin.inverse_kinematics(targets)
    found = model.inverse_kinematics(targets)
    assert found.labels == expected.labels
    assert np.array_equal(found.reason, expected.reason)
    ok = found.feasible
    assert _angle_difference(found.q[ok], expected.q[ok]).max() < 1e-9
    assert (
        np.abs(_pin_tool(model.chain, found.q[ok]) - np.repeat(targets[:, None], 8, 1)[ok]).max() < POSE_ATOL
    )


def test_a_chain_with_other_placements_is_refused():
    model = _exported("ur5e")
    solver = recognise_closed_form(model.chain)
    assert solver is not None
    moved = replace_arrays(model.chain, joint_translation=model.chain.joint_translation + 0.01)
    with pytest.raises(ValueError, match="placements"):
        solver.solve(moved, np.array([0.3, 0.2, 0.1]))


# --- URDFs nobody here wrote: ROS's Universal Robots ------------------------------------------


def _ros_ur(name: str) -> tuple[RobotModel, pin.Model, int]:
    path = example_robot_data(f"ur_description/urdf/{name}_robot.urdf")
    model = load_urdf(path, tip="tool0")
    reference = pin.buildModelFromUrdf(str(path))
    assert tuple(reference.names[1:]) == model.joint_names
    return model, reference, reference.getFrameId("tool0")


def _pin_urdf_tool(reference: pin.Model, frame: int, q: np.ndarray) -> np.ndarray:
    data = reference.createData()
    out = np.zeros((*q.shape[:-1], 4, 4))
    for index in np.ndindex(q.shape[:-1]):
        pin.framesForwardKinematics(reference, data, q[index])
        out[index] = data.oMf[frame].homogeneous
    return out


@pytest.mark.parametrize("name", ROS_URS)
def test_ros_universal_robots_are_recognised_and_solved_exactly(name):
    model, reference, tool0 = _ros_ur(name)
    solver = recognise_closed_form(model.chain)
    assert solver is not None and solver.geometry == "ur"
    rng = np.random.default_rng(3)
    q = _random_joints(model, rng, 400)
    targets = _pin_urdf_tool(reference, tool0, q)
    solutions, reason = solver.solve(model.chain, targets)
    feasible = reason == Reason.FEASIBLE
    assert np.all(feasible.any(axis=-1))
    reached = _pin_urdf_tool(reference, tool0, np.where(feasible[..., None], solutions, 0.0))
    error = np.abs(reached - targets[:, None]).max(axis=(-1, -2))
    assert error[feasible].max() < POSE_ATOL
    # the generating joints are among the solutions, away from singularities (the Jacobian's
    # smallest singular value, by Pinocchio, over 1e-3)
    data = reference.createData()
    regular = np.array(
        [
            np.linalg.svd(pin.computeFrameJacobian(reference, data, qk, tool0), compute_uv=False)[-1] > 1e-3
            for qk in q
        ]
    )
    assert regular.sum() > 300
    distance = _angle_difference(solutions, q[:, None]).max(axis=-1)
    found = np.nanmin(distance, axis=-1) < 1e-7
    assert found[regular].mean() >= 0.99


@pytest.mark.parametrize("name", ROS_URS)
def test_ros_universal_robots_at_a_singular_wrist(name):
    model, reference, tool0 = _ros_ur(name)
    solver = recognise_closed_form(model.chain)
    assert solver is not None
    q = _random_joints(model, np.random.default_rng(4), 60)
    q[:, 4] = np.where(np.arange(60) % 2, 0.0, np.pi)  # axes 4 and 6 aligned
    q[::3, 2] = 0.0  # and the elbow stretched
    targets = _pin_urdf_tool(reference, tool0, q)
    solutions, reason = solver.solve(model.chain, targets)
    feasible = reason == Reason.FEASIBLE
    assert np.all(feasible.any(axis=-1))
    reached = _pin_urdf_tool(reference, tool0, np.where(feasible[..., None], solutions, 0.0))
    assert np.abs(reached - targets[:, None]).max(axis=(-1, -2))[feasible].max() < POSE_ATOL


def _geometric_labels(chain: Chain, q: np.ndarray, geometry: str) -> list[str]:
    """The labels' stated meaning, from the joint axes of Pinocchio's frames at ``q``."""
    model = pinocchio_model(chain)
    data = model.createData()
    pin.forwardKinematics(model, data, q + chain.joint_offset)
    u = [data.oMi[i + 1].rotation[:, 2] for i in range(6)]
    p = [data.oMi[i + 1].translation for i in range(6)]
    heading = np.cross(u[0], u[1])
    # where axes 4 and 5 meet (the Puma's wrist centre) and where 5 and 6 meet (a UR's wrist)
    t = np.linalg.lstsq(np.stack([u[3], -u[4]], axis=-1), p[4] - p[3], rcond=None)[0]
    centre = p[3] + t[0] * u[3]
    t = np.linalg.lstsq(np.stack([u[4], -u[5]], axis=-1), p[5] - p[4], rcond=None)[0]
    wrist_point = p[4] + t[0] * u[4] if geometry == "ur" else centre
    # the arm's end, seen across the parallel axes 2 and 3: any point of axis 4 for a UR
    arm_end = p[3] if geometry == "ur" else centre
    shoulder, elbow = p[1], p[2]
    front = (wrist_point - shoulder) @ heading > 0
    reach = (arm_end - shoulder) @ heading
    side = np.cross(arm_end - shoulder, elbow - shoulder) @ u[1] * np.sign(reach)
    # joint 4's axis, turned to run with joint 2's for a UR (where it is parallel to it)
    wrist = u[1] if geometry == "ur" else u[3]
    noflip = np.cross(wrist, u[5]) @ u[4] >= 0
    return [
        "-".join(
            ("front" if front else "back", "up" if side >= 0 else "down", "noflip" if noflip else "flip")
        )
    ]


@pytest.mark.parametrize("name", [*sorted(GEOMETRY), *ROS_URS])
@pytest.mark.parametrize("frames", ["own", "random"])
def test_labels_mean_what_they_say(name, frames):
    chain = load_robot(name).chain if name in GEOMETRY else _ros_ur(name)[0].chain
    rng = np.random.default_rng(5)
    if frames == "random":  # axes 1, 4 and 6 turned round: the labels follow the new directions
        chain = _re_expressed(chain, rng, (0, 3, 5))[0]
    solver = recognise_closed_form(chain)
    assert solver is not None
    q = rng.uniform(-np.pi, np.pi, (20, 6))
    solutions, reason = solver.solve(chain, _pin_tool(chain, q))
    checked = 0
    for k in range(len(q)):
        for label, qk, r in zip(solver.labels, solutions[k], reason[k], strict=True):
            # skip near-singular wrists, whose side is decided by rounding
            if r == Reason.FEASIBLE and abs(np.sin(qk[4] + chain.joint_offset[4] + solver.zero[4])) > 1e-3:
                assert _geometric_labels(chain, qk, solver.geometry) == [label], (name, k)
                checked += 1
    assert checked > 80


# --- the same arms in random frames -------------------------------------------------------------


def _re_expressed(
    chain: Chain, rng: np.random.Generator, flips: tuple[int, ...]
) -> tuple[Chain, np.ndarray, np.ndarray, np.ndarray]:
    """The chain with each body frame turned about its axis (and flipped for the zero-based joints
    in ``flips``), a random base frame, random joint offsets and a random tool.

    Returns the chain, ``m`` with ``q_new + offset_new = m * (q + offset)``, the new base frame in
    the old one and the new tool in the old tool's frame, both (4, 4).
    """
    n = chain.n_joints
    flip = np.array([i in flips for i in range(n)])
    # new body frame i = old body frame i . g[i + 1]; g[0] is the new base frame in the old one
    g = [homogeneous(rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3)), rng.uniform(-1, 1, 3))]
    for i in range(n):
        g.append(
            homogeneous(rot_z(rng.uniform(-np.pi, np.pi)) @ rot_x(np.pi if flip[i] else 0.0), np.zeros(3))
        )
    placements = [
        np.linalg.inv(g[i]) @ homogeneous(chain.joint_rotation[i], chain.joint_translation[i]) @ g[i + 1]
        for i in range(n)
    ]
    extra = homogeneous(rpy_to_matrix(rng.uniform(-1, 1, 3)), rng.uniform(-0.2, 0.2, 3))
    tool = np.linalg.inv(g[n]) @ homogeneous(chain.tool_rotation, chain.tool_translation) @ extra
    new_chain = replace_arrays(
        chain,
        joint_rotation=np.array([t[:3, :3] for t in placements]),
        joint_translation=np.array([t[:3, 3] for t in placements]),
        joint_offset=rng.uniform(-np.pi, np.pi, n),
        tool_rotation=tool[:3, :3],
        tool_translation=tool[:3, 3],
    )
    return new_chain, np.where(flip, -1.0, 1.0), g[0], extra


#: Flips of joint directions (zero-based) that keep every label: joints 3 and 4 of a UR and joint 3
#: of a Puma are turned round to run with joint 2 (see baseplace.model.ik_recognise).
SAME_LABELS = {"ur": {2, 3}, "puma": {2}}


@pytest.mark.parametrize("name", sorted(GEOMETRY))
@pytest.mark.parametrize("flips", [(), (2,), (2, 3), (0, 1, 4, 5), (0, 1, 2, 3, 4, 5)])
def test_a_chain_in_random_frames_is_recognised_and_correct(name, flips):
    builtin = load_robot(name)
    rng = np.random.default_rng(6 + len(flips))
    chain, m, base, extra = _re_expressed(builtin.chain, rng, flips)
    solver = recognise_closed_form(chain)
    assert solver is not None and solver.geometry == GEOMETRY[name]
    theta = rng.uniform(-np.pi, np.pi, (100, 6))  # kinematic angles of the built-in
    q = m * theta - chain.joint_offset
    targets = _pin_tool(chain, q)
    solutions, reason = solver.solve(chain, targets)
    feasible = reason == Reason.FEASIBLE
    assert np.all(feasible.any(axis=-1))
    reached = _pin_tool(chain, solutions)
    assert np.abs(reached - targets[:, None])[feasible].max() < POSE_ATOL
    # the built-in's solutions on its own chain, in the new chain's coordinates
    expected, expected_reason = builtin.ik.solve(builtin.chain, base @ targets @ np.linalg.inv(extra))
    mapped = m * (expected + builtin.chain.joint_offset) - chain.joint_offset
    if set(flips) <= SAME_LABELS[GEOMETRY[name]]:
        assert np.array_equal(reason, expected_reason)
        assert _angle_difference(solutions[feasible], mapped[feasible]).max() < 1e-8
    else:  # the same solutions, under other labels
        assert np.array_equal(feasible.sum(axis=-1), (expected_reason == Reason.FEASIBLE).sum(axis=-1))
        for k in range(len(q)):
            for s in solutions[k][feasible[k]]:
                assert np.nanmin(_angle_difference(mapped[k], s).max(axis=-1)) < 1e-8


# --- what must not match ------------------------------------------------------------------------


def _tilted(chain: Chain, joint: int, rng: np.random.Generator, angle: float = 1e-3) -> Chain:
    """Only ``joint``'s axis tilted by ``angle`` about a random direction across it through its
    frame's origin; what hangs from it keeps its pose while that joint is at zero."""
    direction = np.array([*rng.normal(size=2), 0.0])
    direction /= np.linalg.norm(direction)
    k = np.array(
        [[0, -direction[2], direction[1]], [direction[2], 0, -direction[0]], [-direction[1], direction[0], 0]]
    )
    tilt = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    rotations = np.array(chain.joint_rotation)
    translations = np.array(chain.joint_translation)
    tool_rotation, tool_translation = np.array(chain.tool_rotation), np.array(chain.tool_translation)
    rotations[joint] = rotations[joint] @ tilt
    if joint + 1 < chain.n_joints:
        rotations[joint + 1] = tilt.T @ rotations[joint + 1]
        translations[joint + 1] = tilt.T @ translations[joint + 1]
    else:
        tool_rotation, tool_translation = tilt.T @ tool_rotation, tilt.T @ tool_translation
    return replace_arrays(
        chain,
        joint_rotation=rotations,
        joint_translation=translations,
        tool_rotation=tool_rotation,
        tool_translation=tool_translation,
    )


@pytest.mark.parametrize("name", sorted(GEOMETRY))
@pytest.mark.parametrize("joint", range(6))
def test_a_tilted_axis_is_rejected(name, joint):
    chain = _exported(name).chain
    assert recognise_closed_form(chain) is not None
    tilted = _tilted(chain, joint, np.random.default_rng(10 + joint))
    # the tilt is real: the tool moves at some joint vector
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (5, 6))
    assert np.abs(_pin_tool(tilted, q) - _pin_tool(chain, q)).max() > 1e-5
    assert recognise_closed_form(tilted) is None


def test_a_tilt_below_the_tolerance_is_accepted():
    chain = _exported("ur5e").chain
    assert recognise_closed_form(_tilted(chain, 2, np.random.default_rng(1), angle=1e-12)) is not None
    assert recognise_closed_form(_tilted(chain, 2, np.random.default_rng(1), angle=1e-7)) is None


def test_a_candidate_that_fails_verification_is_rejected(monkeypatch):
    """The forward-kinematics check catches a wrong DH model even where the axes look right."""
    import baseplace.model.ik_recognise as recognise

    chain = _exported("ur5e").chain
    fit = recognise.fit_standard_dh

    def wrong_d4(*args, **kwargs):
        result = fit(*args, **kwargs)
        return None if result is None else result._replace(d=result.d + np.array([0, 0, 0, 1e-6, 0, 0]))

    monkeypatch.setattr(recognise, "fit_standard_dh", wrong_d4)
    assert recognise_closed_form(chain) is None


@pytest.mark.parametrize(
    ("relative", "tip"),
    [("panda_description/urdf/panda.urdf", "panda_link8"), ("so_arm_description/urdf/so100.urdf", None)],
)
def test_other_arms_have_no_closed_form_here(relative, tip):
    model = load_urdf(example_robot_data(relative), tip=tip)
    assert recognise_closed_form(model.chain) is None


def test_prismatic_joints_and_other_joint_counts_are_not_recognised():
    chain = load_robot("ur5e").chain
    assert (
        recognise_closed_form(replace_arrays(chain, joint_type=np.array([0, 0, 0, 0, 0, PRISMATIC]))) is None
    )
    five = Chain(
        joint_rotation=chain.joint_rotation[:5],
        joint_translation=chain.joint_translation[:5],
        joint_type=chain.joint_type[:5],
        mass=chain.mass[:5],
        com=chain.com[:5],
        inertia=chain.inertia[:5],
    )
    assert recognise_closed_form(five) is None
