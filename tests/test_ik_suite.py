"""One IK test suite that every solver passes: closed forms (built-in and recognised from a URDF),
numeric six-joint and redundant seven-joint arms, longer chains (a torso joint before an arm, a
humanoid's arm from its waist) and short ones, on the serial arms of ``example-robot-data``.

For random joint positions inside the limits, the tool pose is computed by Pinocchio from the
URDF itself (``pin.buildModelFromUrdf``: an implementation nobody here wrote) or, for the
built-ins, from Pinocchio's model of the chain. Every solution returned must reproduce that pose
(Pinocchio's forward kinematics again), stay inside the joint limits, and nearly every pose must be
solved (at least 99.5% of them).
"""

from __future__ import annotations

import warnings
import zlib

import numpy as np
import pinocchio as pin
import pytest
from helpers import PinUrdf, example_robot_data, pinocchio_model

from baseplace import RobotModel, load_robot
from baseplace.io.urdf import RobotFileWarning, load_urdf

#: (URDF of example-robot-data, tip link, the solver it is expected to get)
URDF_ARMS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", "RecognisedIK"),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "tool0", "RecognisedIK"),
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", "RecognisedIK"),
    "so100": ("so_arm_description/urdf/so100.urdf", None, "NumericIK"),
    "z1": ("z1_description/urdf/z1.urdf", "link06", "NumericIK"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8", "HeldWristIK"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None, "HeldWristIK"),
    "tiago": ("tiago_description/robots/tiago_no_hand.urdf", "arm_tool_link", "NumericIK"),
    "tiago_pro": ("tiago_pro_description/robots/tiago_pro.urdf", "arm_right_tool_link", "NumericIK"),
    "pr2": ("pr2_description/urdf/pr2.urdf", "r_gripper_tool_frame", "NumericIK"),
    "baxter": ("baxter_description/urdf/baxter.urdf", "right_gripper", "NumericIK"),
    "talos": ("talos_data/robots/talos_left_arm.urdf", "gripper_left_base_link", "NumericIK"),
    "icub_arm": ("icub_description/robots/icub_reduced.urdf", "r_hand_dh_frame", "NumericIK"),
    "romeo_arm": ("romeo_description/urdf/romeo_small.urdf", "r_wrist", "NumericIK"),
    "finger_edu": ("finger_edu_description/robots/finger_edu.urdf", None, "NumericIK"),
    "double_pendulum": ("double_pendulum_description/urdf/double_pendulum.urdf", None, "NumericIK"),
}
POSES = 200


class PinChain:
    """Pinocchio's forward kinematics of a built-in's chain and tool."""

    def __init__(self, robot: RobotModel) -> None:
        self.chain = robot.chain
        self.model = pinocchio_model(robot.chain)
        self.data = self.model.createData()
        self.tool_frame = pin.SE3(np.array(robot.chain.tool_rotation), np.array(robot.chain.tool_translation))

    def tool(self, q: np.ndarray) -> np.ndarray:
        out = np.full((*q.shape[:-1], 4, 4), np.nan)
        for index in np.ndindex(q.shape[:-1]):
            if np.all(np.isfinite(q[index])):
                pin.forwardKinematics(self.model, self.data, q[index] + self.chain.joint_offset)
                out[index] = (self.data.oMi[self.chain.n_joints] * self.tool_frame).homogeneous
        return out


def robots() -> list[tuple[str, RobotModel, object, str]]:
    out: list[tuple[str, RobotModel, object, str]] = []
    for name in ("ur5e", "ur10e", "puma560"):
        robot = load_robot(name)
        out.append((name, robot, PinChain(robot), type(robot.ik).__name__))
    for name, (relative, tip, solver) in URDF_ARMS.items():
        path = example_robot_data(relative)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RobotFileWarning)  # their joints without <limit>
            robot = load_urdf(path, tip=tip)
        tip_link = tip or _leaf(path)
        out.append((name, robot, PinUrdf(str(path), tip_link, robot.joint_names), solver))
    return out


def _leaf(path: object) -> str:
    model = pin.buildModelFromUrdf(str(path))
    return str(model.frames[len(model.frames) - 1].name)


ROBOTS = robots()


@pytest.mark.parametrize(("name", "robot", "reference", "solver"), ROBOTS, ids=[r[0] for r in ROBOTS])
def test_every_solution_reaches_the_pose_inside_the_limits(
    name: str, robot: RobotModel, reference: PinUrdf | PinChain, solver: str
) -> None:
    assert type(robot.ik).__name__ == solver
    low, high = robot.position_limits.T
    rng = np.random.default_rng(zlib.crc32(name.encode()))  # the same poses in every run
    q_true = rng.uniform(np.maximum(low, -np.pi), np.minimum(high, np.pi), size=(POSES, robot.n_joints))
    targets = reference.tool(q_true)
    # baseplace's own kinematics agrees with Pinocchio's on the URDF before anything is solved
    np.testing.assert_allclose(robot.forward_kinematics(q_true).tool, targets, atol=1e-10)
    result = robot.inverse_kinematics(targets)
    solved = result.feasible.any(axis=-1)
    assert solved.mean() >= 0.995, f"{name}: {solved.mean():.3f} of reachable poses solved"
    q = result.q[result.feasible]
    reached = reference.tool(q)
    expected = np.broadcast_to(targets[:, None], (*result.q.shape[:-1], 4, 4))[result.feasible]
    assert np.abs(reached - expected).max() < 1e-9
    assert np.all((q >= low - 1e-9) & (q <= high + 1e-9))
    assert len(set(robot.ik.labels)) == len(robot.ik.labels)


def test_a_redundant_arms_configurations_are_the_same_at_neighbouring_bases() -> None:
    """A configuration is a branch and a held self-motion angle, found at every base where it
    exists: its energy along a line of bases 1 cm apart changes smoothly (with solutions kept in
    the order the numeric solver happened to find them, neighbours' costs jumped by 20%), and the
    whole line is covered."""
    import baseplace as bp
    from baseplace import study
    from baseplace.kernels.spatial import homogeneous, rpy_to_matrix
    from baseplace.search import SearchSpace

    panda = next(r for name, r, _, _ in ROBOTS if name == "panda")

    def pose(x: float, y: float, z: float, yaw_deg: float) -> np.ndarray:
        return homogeneous(rpy_to_matrix(np.radians([180.0, 0.0, yaw_deg])), np.array([x, y, z]))

    task = bp.Task(
        (
            bp.Move(pose(0.45, 0.15, 0.20, 0), pose(0.40, -0.20, 0.30, 90), duration_s=2.0),
            bp.Move(pose(0.40, -0.20, 0.30, 90), pose(0.45, 0.15, 0.20, 0), duration_s=2.0),
        ),
        payload_kg=1.0,
    )
    space = SearchSpace.from_ranges({"x": "0.02:0.01:0.14", "y": 0.0, "z": 0.0})
    maps = study.cost_maps(study.PlacementProblem(panda, task, space, bp.Criterion("energy")))
    # the held angles' configurations; the set with joint 3 free is the fallback for poses no
    # held angle reaches, and its self-motion drifts from base to base (the README says so)
    held = [c for c, label in enumerate(panda.ik.labels) if "free" not in label]
    energy = maps.energy_j[held, :, 0, 0]  # (configurations, bases)
    assert maps.feasible.any(axis=0).all()
    step = np.abs(np.diff(energy, axis=1)) / np.minimum(energy[:, 1:], energy[:, :-1])
    neighbours = np.isfinite(step)
    assert neighbours.sum() >= 20  # several configurations along most of the line
    assert step[neighbours].max() < 0.05


def test_a_held_joint_and_the_bounds_do_not_stall_the_numeric_solver() -> None:
    """The Panda with joint 3 held at 0 (a redundant arm's held self-motion), from random starts
    inside the limits: a step that gave the held joint (or a joint at its bound) motion and then
    clipped it would stall most starts (3.5% converged within 40 iterations that way); the
    solver leaves such joints out of the step. Every converged start reaches the pose by
    Pinocchio's kinematics, inside the limits, with joint 3 still at 0."""
    from baseplace.kernels.ik_levenberg import solve_from_starts

    _, panda, reference, _ = next(r for r in ROBOTS if r[0] == "panda")
    held = panda.position_limits.copy()
    held[2] = 0.0
    rng = np.random.default_rng(3)
    q_true = rng.uniform(held[:, 0], held[:, 1], size=(100, 7))
    targets = reference.tool(q_true)
    starts = rng.uniform(held[:, 0], held[:, 1], size=(100, 32, 7))
    q, converged = solve_from_starts(panda.chain, targets, starts, held, max_iterations=40)
    assert converged.mean() > 0.15, f"{converged.mean():.3f} of the starts converged"
    assert converged.any(axis=1).mean() >= 0.95
    solutions = q[converged]
    expected = np.broadcast_to(targets[:, None], (100, 32, 4, 4))[converged]
    assert np.abs(reference.tool(solutions) - expected).max() < 1e-9
    assert np.all(solutions[:, 2] == 0.0)
    assert np.all((solutions >= held[:, 0]) & (solutions <= held[:, 1]))


def test_a_redundant_arm_without_held_starts_still_solves() -> None:
    """No starts of their own (random or from the table) for the held angles that lose their
    branch along a cycle is a valid setting: the held sets then rely on their neighbours'
    solutions alone."""
    import dataclasses

    _, panda, reference, _ = next(r for r in ROBOTS if r[0] == "panda")
    alone = dataclasses.replace(panda.ik, held_starts=0, held_per_branch=0)
    robot = dataclasses.replace(panda, ik=alone)
    low, high = robot.position_limits.T
    q_true = np.random.default_rng(5).uniform(low, high, size=(20, 7))
    targets = reference.tool(q_true)
    first = robot.inverse_kinematics(targets)
    moved = reference.tool(q_true + 0.05 * np.clip(high - q_true, 0, 1))  # a second point nearby
    second = robot.inverse_kinematics(moved, near=first.q)
    assert second.feasible.any(axis=-1).mean() >= 0.9
    q = second.q[second.feasible]
    expected = np.broadcast_to(moved[:, None], (*second.q.shape[:-1], 4, 4))[second.feasible]
    assert np.abs(reference.tool(q) - expected).max() < 1e-9
