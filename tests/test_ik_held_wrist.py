"""The joint-7 closed form of the Panda-type seven-joint arms and the solver that sweeps it.

References: scipy's rotations for the Paden–Kahan subproblems, Pinocchio's forward kinematics of
the URDFs of ``example-robot-data`` for the closed form, and the numeric solver (another
algorithm) for how complete the sweep is. The IK suite (``test_ik_suite.py``) checks the swept
solver's solutions on both arms against Pinocchio as well.
"""

from __future__ import annotations

import dataclasses
import pickle
import warnings

import numpy as np
import pinocchio as pin
import pytest
from helpers import PinUrdf, example_robot_data, pinocchio_model
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from baseplace import RobotModel
from baseplace.io.urdf import RobotFileWarning, load_urdf
from baseplace.kernels.chain import replace_arrays
from baseplace.kernels.ik_held_wrist import subproblem_1, subproblem_2, subproblem_3, sweep_held_wrist
from baseplace.kernels.spatial import homogeneous, rigid_inverse
from baseplace.model.ik_held_wrist import HeldWristIK, recognise_held_wrist, shoulder_wrist
from baseplace.model.ik_numeric import NumericIK

#: (URDF of example-robot-data, tip link: None for the last one)
ARMS: dict[str, tuple[str, str | None]] = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None),
}

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)
angles = st.floats(-np.pi, np.pi)


def _unit(v: np.ndarray) -> np.ndarray:
    assume(np.linalg.norm(v) > 0.1)
    return v / np.linalg.norm(v)


def _turned(axis: np.ndarray, point: np.ndarray, angle: float, p: np.ndarray) -> np.ndarray:
    return point + Rotation.from_rotvec(angle * axis).apply(p - point)


def _same_angle(a: float, b: float) -> bool:
    return abs(np.angle(np.exp(1j * (a - b)))) < 1e-7


@settings(max_examples=200, deadline=None)
@given(vectors, vectors, vectors, angles)
def test_subproblem_1_finds_the_turn(
    axis: np.ndarray, point: np.ndarray, p: np.ndarray, angle: float
) -> None:
    axis = _unit(axis)
    assume(np.linalg.norm(np.cross(p - point, axis)) > 0.05)  # p away from the axis
    q = _turned(axis, point, angle, p)
    assert _same_angle(subproblem_1(axis, point, p, q), angle)


@settings(max_examples=200, deadline=None)
@given(vectors, vectors, vectors, vectors, angles, angles)
def test_subproblem_2_finds_both_turns(
    axis_1: np.ndarray, axis_2: np.ndarray, point: np.ndarray, p: np.ndarray, a1: float, a2: float
) -> None:
    axis_1, axis_2 = _unit(axis_1), _unit(axis_2)
    normal = np.cross(axis_1, axis_2)
    assume(np.linalg.norm(normal) > 0.2)
    between = _turned(axis_2, point, a2, p)
    # the point between the turns well off the plane of the axes: two distinct solutions (on it
    # they merge, and the square root there costs half the digits)
    assume(abs(np.dot(between - point, normal)) / np.linalg.norm(normal) > 0.05)
    q = _turned(axis_1, point, a1, between)
    count, *pairs = subproblem_2(axis_1, axis_2, point, p, q)
    assert count == 2
    solutions = [(pairs[0], pairs[1]), (pairs[2], pairs[3])]
    for b1, b2 in solutions:  # every pair returned solves the equation
        np.testing.assert_allclose(_turned(axis_1, point, b1, _turned(axis_2, point, b2, p)), q, atol=1e-9)
    assert any(_same_angle(b1, a1) and _same_angle(b2, a2) for b1, b2 in solutions)


@settings(max_examples=200, deadline=None)
@given(vectors, vectors, vectors, vectors, angles)
def test_subproblem_3_finds_the_turns_to_a_distance(
    axis: np.ndarray, point: np.ndarray, p: np.ndarray, q: np.ndarray, angle: float
) -> None:
    axis = _unit(axis)
    assume(np.linalg.norm(np.cross(p - point, axis)) > 0.05)
    assume(np.linalg.norm(np.cross(q - point, axis)) > 0.05)
    distance = float(np.linalg.norm(_turned(axis, point, angle, p) - q))
    # not at the nearest or farthest turn, where the two solutions merge
    slope = np.linalg.norm(_turned(axis, point, angle + 1e-3, p) - q) - np.linalg.norm(
        _turned(axis, point, angle - 1e-3, p) - q
    )
    assume(abs(slope) > 1e-4)
    count, *found = subproblem_3(axis, point, p, q, distance)
    assert count == 2
    for a in found:
        assert abs(np.linalg.norm(_turned(axis, point, a, p) - q) - distance) < 1e-9
    assert any(_same_angle(a, angle) for a in found)


def _arm(name: str) -> tuple[RobotModel, PinUrdf]:
    relative, tip = ARMS[name]
    path = example_robot_data(relative)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotFileWarning)
        robot = load_urdf(path, tip=tip)
    model = pin.buildModelFromUrdf(str(path))
    tip_link = tip or str(model.frames[len(model.frames) - 1].name)
    return robot, PinUrdf(str(path), tip_link, robot.joint_names)


@pytest.mark.parametrize("name", ARMS)
def test_the_closed_form_has_the_configuration_a_pose_was_made_from(name: str) -> None:
    """FK of random joints inside the limits (Pinocchio, from the URDF); with joint 7 held at its
    angle there, the closed form's solutions include those joints. The Panda meets its axes
    exactly, so every solution reaches the pose; the xArm7's URDF (angles written ``1.5708``)
    to about a micrometre, which near singular poses costs up to a few hundredths of a radian
    until the solutions are polished (the IK suite checks the polished ones)."""
    robot, reference = _arm(name)
    chain = robot.chain
    geometry = shoulder_wrist(chain)
    assert geometry is not None
    low, high = robot.position_limits.T
    q_true = np.random.default_rng(7).uniform(low, high, size=(300, 7))
    poses = reference.tool(q_true)
    tool = homogeneous(chain.tool_rotation, chain.tool_translation)
    flanges = poses @ rigid_inverse(tool)
    g = geometry
    q = sweep_held_wrist(
        flanges, q_true[:, 6:], chain.joint_offset, g.axes, g.points, g.home, g.shoulder, g.wrist
    )
    q = q[:, 0]  # (poses, 8 slots, 7)
    ok = np.isfinite(q[..., 0])
    miss = np.abs(np.angle(np.exp(1j * (q - q_true[:, None])))).max(axis=-1)
    exact = name == "panda"
    nearest = np.min(np.where(ok, miss, np.inf), axis=1)
    assert np.all(nearest < (1e-9 if exact else 0.05))
    if exact:
        reached = reference.tool(q[ok])
        expected = np.broadcast_to(poses[:, None], (*ok.shape, 4, 4))[ok]
        assert np.abs(reached - expected).max() < 1e-9
        assert ok.sum(axis=1).mean() > 4  # several branches for most poses


def test_joint_offsets_and_an_unlimited_joint_7() -> None:
    """The Panda's chain with random joint offsets (another zero for every joint) and with joint 7
    unlimited (swept over one closed turn): every solution reaches its pose by Pinocchio's
    kinematics of that chain, the closed form has the configuration each pose was made from,
    and nearly every pose is solved."""
    robot, _ = _arm("panda")
    rng = np.random.default_rng(5)
    chain = replace_arrays(robot.chain, joint_offset=rng.uniform(-1.0, 1.0, 7))
    limits = robot.position_limits.copy()
    limits[6] = (-np.inf, np.inf)
    solver = recognise_held_wrist(chain, limits)
    assert isinstance(solver, HeldWristIK)
    model = pinocchio_model(chain)
    data = model.createData()
    tool = pin.SE3(np.array(chain.tool_rotation), np.array(chain.tool_translation))

    def pose(q: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(model, data, q + chain.joint_offset)
        return (data.oMi[7] * tool).homogeneous

    q_true = rng.uniform(np.maximum(limits[:, 0], -np.pi), np.minimum(limits[:, 1], np.pi), size=(100, 7))
    poses = np.array([pose(q) for q in q_true])
    g = shoulder_wrist(chain)
    assert g is not None
    flanges = poses @ rigid_inverse(homogeneous(chain.tool_rotation, chain.tool_translation))
    swept = sweep_held_wrist(
        flanges, q_true[:, 6:], chain.joint_offset, g.axes, g.points, g.home, g.shoulder, g.wrist
    )
    miss = np.abs(np.angle(np.exp(1j * (swept[:, 0] - q_true[:, None])))).max(axis=-1)
    assert np.all(np.nanmin(miss, axis=1) < 1e-9)
    q, reason = solver.solve(chain, poses)
    found = reason == 0
    assert found.any(axis=1).mean() >= 0.99
    reached = np.array([pose(x) for x in q[found]])
    assert np.abs(reached - np.broadcast_to(poses[:, None], (*found.shape, 4, 4))[found]).max() < 1e-9
    assert np.all((q[found] >= limits[:, 0]) & (q[found] <= limits[:, 1]))


def test_subproblems_without_a_solution_say_so() -> None:
    """No turn reaches a distance beyond the circle's reach (subproblem 3), and two turns about
    axes 10 degrees apart keep a point on joint 1's axis within 20 degrees of it (subproblem 2)."""
    z, origin = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    count, *_ = subproblem_3(z, origin, np.array([1.0, 0.0, 0.0]), np.array([3.0, 0.0, 0.0]), 5.0)
    assert count == 0
    tilted = np.array([np.sin(np.radians(10)), 0.0, np.cos(np.radians(10))])
    count, *_ = subproblem_2(z, tilted, origin, z, np.array([1.0, 0.0, 0.0]))
    assert count == 0


def test_only_the_meeting_axes_are_recognised() -> None:
    """The Panda with joint 3's placement moved 1 mm sideways no longer has a spherical
    shoulder; moved 1e-7 m it still has one within the tolerance (and polishing absorbs it)."""
    robot, _ = _arm("panda")
    assert isinstance(robot.ik, HeldWristIK)
    for shift_m, expected in ((1e-3, False), (1e-7, True)):
        moved = np.array(robot.chain.joint_translation)
        moved[2, 0] += shift_m
        chain = dataclasses.replace(robot.chain, joint_translation=moved)
        assert (recognise_held_wrist(chain, robot.position_limits) is not None) == expected
    six = load_urdf(example_robot_data("ur_description/urdf/ur5_robot.urdf"), tip="tool0")
    assert shoulder_wrist(six.chain) is None


@pytest.mark.parametrize("name", ARMS)
def test_the_sweep_finds_what_the_numeric_search_finds(name: str) -> None:
    """More configurations than the numeric solver (another algorithm) on the same random
    reachable poses, and nearly all of those it finds (here 1.28x and 95% on the Panda, 1.19x and
    97% on the xArm7): without the starts at the ends of a slot's solutions the sweep missed
    30-56% of them, and without the neighbouring held angle's seeds 1-2% more."""
    robot, reference = _arm(name)
    low, high = robot.position_limits.T
    q_true = np.random.default_rng(11).uniform(np.maximum(low, -np.pi), np.minimum(high, np.pi), (200, 7))
    poses = reference.tool(q_true)
    numeric = NumericIK.for_chain(robot.chain, robot.position_limits)
    _, by_numeric = numeric.solve(robot.chain, poses)
    _, by_sweep = robot.ik.solve(robot.chain, poses)
    numeric_found, sweep_found = by_numeric == 0, by_sweep == 0
    assert sweep_found.sum() >= 1.1 * numeric_found.sum()
    assert (sweep_found & numeric_found).sum() >= 0.93 * numeric_found.sum()
    assert sweep_found.any(axis=1).mean() >= 0.995


def test_the_solver_pickles_and_continues_a_move() -> None:
    """Sent to a Dask worker (pickled) it solves alike; along a move (``near``) each configuration
    stays close to its previous solution."""
    robot, reference = _arm("panda")
    low, high = robot.position_limits.T
    q_true = np.random.default_rng(3).uniform(low, high, size=(40, 7))
    first = reference.tool(q_true)
    q1, r1 = robot.ik.solve(robot.chain, first)
    copy = pickle.loads(pickle.dumps(robot.ik))
    q1_copy, r1_copy = copy.solve(robot.chain, first)
    np.testing.assert_array_equal(r1_copy, r1)
    np.testing.assert_array_equal(q1_copy, q1)
    step = 0.02 * (high - low) * np.where(q_true < 0.5 * (low + high), 1, -1)
    second = reference.tool(q_true + step)
    q2, r2 = robot.ik.solve(robot.chain, second, near=q1)
    both = (r1 == 0) & (r2 == 0)
    assert both.sum() > 0.5 * (r1 == 0).sum()
    # most configurations move a little; some must jump (the numeric solver's jump as often:
    # 13 of 257 here), where the step takes the branch's nearby solution past a limit
    moved = np.abs(q2[both] - q1[both]).max(axis=-1)
    assert np.median(moved) < 0.2
    assert np.mean(moved > 0.5) < 0.1
    assert np.all(r2[r1 != 0] != 0)  # a configuration without a previous point stays off
