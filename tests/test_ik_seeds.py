"""The seed tables of numeric IK: starts near each target on every branch, checked against the
closed form of the UR5e (an independent solver of the same chain); the branch signs, against the
same signs taken on Pinocchio's joint frames."""

from __future__ import annotations

import dataclasses
import pickle
import warnings

import numpy as np
import pinocchio as pin
import pytest
from helpers import example_robot_data, pinocchio_model

from baseplace import RobotModel, load_robot
from baseplace.io.urdf import RobotFileWarning, load_urdf
from baseplace.kernels.chain import PRISMATIC
from baseplace.kernels.ik_levenberg import TOLERANCE, chain_reach
from baseplace.kernels.kinematics import geometric_jacobian
from baseplace.model import ik_numeric
from baseplace.model.ik_numeric import NumericIK
from baseplace.model.ik_seeds import PER_BRANCH, WARM_DISTANCE_SHARE, WARM_STRIDE, SeedTable, warm_pairs


def numeric_ur() -> tuple[RobotModel, RobotModel]:
    """The built-in UR5e (closed form) and the same arm on numeric IK."""
    ur = load_robot("ur5e")
    ik = NumericIK.for_chain(ur.chain, ur.position_limits)  # not the closed form it would get
    return ur, RobotModel(name="numeric-ur", chain=ur.chain, position_limits=ur.position_limits, ik=ik)


def ur_table(rows: int = 4096) -> tuple[RobotModel, NumericIK, SeedTable]:
    ur, numeric = numeric_ur()
    ik = numeric.ik
    assert isinstance(ik, NumericIK)
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (rows, 6))
    codes = ik.branches.code(ur.chain, q)
    reach, _ = chain_reach(ur.chain, ur.position_limits)
    return ur, ik, SeedTable.build(q, ur.forward_kinematics(q).tool, codes, 8, reach)


def test_a_tables_starts_are_on_their_branch_nearest_first() -> None:
    ur, ik, table = ur_table()
    rows = np.arange(0, 4096, 97)
    targets = ur.forward_kinematics(table.q[rows]).tool
    starts = table.starts(targets).reshape(len(rows), 8, PER_BRANCH, 6)
    assert np.isfinite(starts).all()
    codes = ik.branches.code(ur.chain, starts)  # (T, 8, PER_BRANCH)
    assert np.all(codes == np.arange(8)[None, :, None])
    # a target that is a row's own tool pose gets that row first on its branch (distance 0)
    own = ik.branches.code(ur.chain, table.q[rows])
    np.testing.assert_array_equal(starts[np.arange(len(rows)), own, 0], table.q[rows])


def test_a_branch_the_table_lacks_gets_no_start() -> None:
    ur, ik, _ = ur_table()
    q = np.random.default_rng(4).uniform(-np.pi, np.pi, (512, 6))
    codes = ik.branches.code(ur.chain, q)
    codes[codes == 5] = 4  # branch 5 left with no rows
    table = SeedTable.build(q, ur.forward_kinematics(q).tool, codes, 8, 1.0)
    starts = table.starts(ur.forward_kinematics(q[:10]).tool, per_branch=2).reshape(10, 8, 2, 6)
    assert np.isnan(starts[:, 5]).all()
    assert np.isfinite(np.delete(starts, 5, axis=1)).all()


def test_numeric_ik_from_the_tables_finds_the_closed_forms_configurations() -> None:
    ur, numeric = numeric_ur()
    targets = ur.forward_kinematics(np.random.default_rng(12).uniform(-2.5, 2.5, (200, 6))).tool
    closed, found = ur.inverse_kinematics(targets), numeric.inverse_kinematics(targets)
    assert numeric.ik.labels == ur.ik.labels
    # every numeric solution is the closed form's on the same label, modulo turns, to what the
    # solver's tolerance allows: a tool error of TOLERANCE moves the joints by up to TOLERANCE over
    # the Jacobian's smallest singular value (1e-4 with the elbow nearly straight)
    both = closed.feasible & found.feasible
    gap = np.abs((closed.q[both] - found.q[both] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
    jacobian, _ = geometric_jacobian(ur.chain, closed.q[both])
    smallest = np.linalg.svd(jacobian, compute_uv=False)[:, -1]
    allowed = np.maximum(1e-8, 100 * TOLERANCE / smallest)
    assert (gap < allowed).all(), f"gaps {gap[gap >= allowed]} over {allowed[gap >= allowed]}"
    assert not (found.feasible & ~closed.feasible).any()
    # measured: 99.1% (tables with 8 random starts: 98.8%; 64 random starts before the tables: 96.2%)
    share = both.sum() / closed.feasible.sum()
    assert share >= 0.975, f"{share:.3f} of the closed form's configurations found"


def test_a_pickled_solver_leaves_its_tables_behind_and_solves_alike() -> None:
    ur, numeric = numeric_ur()
    targets = ur.forward_kinematics(np.random.default_rng(13).uniform(-2.5, 2.5, (20, 6))).tool
    first = numeric.inverse_kinematics(targets)
    ik = numeric.ik
    assert isinstance(ik, NumericIK) and ik._tables
    copy = pickle.loads(pickle.dumps(ik))
    assert copy._tables == {}
    again = dataclasses.replace(numeric, ik=copy).inverse_kinematics(targets)
    np.testing.assert_array_equal(again.q, first.q)
    np.testing.assert_array_equal(again.feasible, first.feasible)


def test_a_solver_with_another_seed_builds_its_own_tables() -> None:
    ur, numeric = numeric_ur()
    targets = ur.forward_kinematics(np.random.default_rng(14).uniform(-2.5, 2.5, (5, 6))).tool
    numeric.inverse_kinematics(targets)
    ik = numeric.ik
    assert isinstance(ik, NumericIK)
    other = dataclasses.replace(ik, seed=1)
    assert other._tables == {} and ik._tables
    dataclasses.replace(numeric, ik=other).inverse_kinematics(targets)
    key = next(iter(ik._tables))
    assert not np.array_equal(other._tables[key].q, ik._tables[key].q)


def _reference_codes(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """The branch signs of the numeric IK's definitions, from Pinocchio's joint frames (``oMi``)
    and its tool frame, in plain numpy: an implementation independent of baseplace's kernels."""
    ik = robot.ik
    assert isinstance(ik, NumericIK)
    chain, branches = robot.chain, ik.branches
    model = pinocchio_model(chain)
    tool = pin.SE3(np.array(chain.tool_rotation), np.array(chain.tool_translation))
    data = model.createData()
    codes = []
    for row in q + chain.joint_offset:
        pin.forwardKinematics(model, data, row)
        frames = [data.oMi[j + 1] for j in branches.joints]
        z = [f.rotation[:, 2] for f in frames]
        o = [f.translation for f in frames]
        wrist = o[4] if len(o) >= 5 else (data.oMi[chain.n_joints] * tool).translation
        code = 0
        if branches.shoulder:
            code = 2 * code + int(np.dot(wrist - o[0], np.cross(z[0], z[1])) < 0)
        if branches.elbow:
            line = (o[3] if branches.planar_arm else wrist) - o[1]
            elbow = o[2] - o[1]
            line, elbow = line - line @ z[1] * z[1], elbow - elbow @ z[1] * z[1]
            code = 2 * code + int((elbow - (elbow @ line) / (line @ line) * line) @ z[0] < 0)
        if branches.wrist:
            code = 2 * code + int(np.cross(z[3], z[5]) @ z[4] < 0)
        codes.append(code)
    return np.array(codes)


@pytest.mark.parametrize(
    "urdf, tip",
    [
        ("panda_description/urdf/panda.urdf", "panda_link8"),
        ("so_arm_description/urdf/so100.urdf", None),
        ("z1_description/urdf/z1.urdf", "link06"),
        ("xarm_description/urdf/xarm7.urdf", None),
    ],
)
def test_the_compiled_branch_signs_are_pinocchios(urdf: str, tip: str | None) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotFileWarning)
        robot = load_urdf(example_robot_data(urdf), tip=tip)
    assert isinstance(robot.ik, NumericIK)
    low, high = robot.position_limits.T
    q = np.random.default_rng(5).uniform(
        np.maximum(low, -np.pi), np.minimum(high, np.pi), (300, robot.n_joints)
    )
    codes = robot.ik.branches.code(robot.chain, q)
    np.testing.assert_array_equal(codes, _reference_codes(robot, q))
    assert len(np.unique(codes)) > 1  # the arm has branches, and the draws visit several
    # leading batch axes are kept
    np.testing.assert_array_equal(
        robot.ik.branches.code(robot.chain, q.reshape(3, 100, -1)), codes.reshape(3, 100)
    )


def test_the_numeric_ur5es_branch_signs_are_pinocchios() -> None:
    _, numeric = numeric_ur()
    q = np.random.default_rng(6).uniform(-np.pi, np.pi, (300, 6))
    codes = numeric.ik.branches.code(numeric.chain, q)
    np.testing.assert_array_equal(codes, _reference_codes(numeric, q))
    assert set(codes) == set(range(8))  # shoulder, elbow (of a planar arm) and wrist all used


def test_branch_signs_where_a_prismatic_joint_carries_the_wrist_point() -> None:
    """The so100 with its joint 5 made prismatic: the wrist point (that joint's origin) moves
    along its axis, as in Pinocchio's frames."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotFileWarning)
        so100 = load_urdf(example_robot_data("so_arm_description/urdf/so100.urdf"))
    joint_type = so100.chain.joint_type.copy()
    joint_type[4] = PRISMATIC
    robot = dataclasses.replace(so100, chain=dataclasses.replace(so100.chain, joint_type=joint_type))
    q = np.random.default_rng(7).uniform(-1.5, 1.5, (300, robot.n_joints))
    np.testing.assert_array_equal(robot.ik.branches.code(robot.chain, q), _reference_codes(robot, q))


def test_a_degenerate_elbow_gets_a_branch_not_an_error() -> None:
    """With every placement at the base's origin the elbow's line has no length: the sign is NaN,
    which is not negative, as in numpy."""
    _, numeric = numeric_ur()
    chain = dataclasses.replace(
        numeric.chain,
        joint_translation=np.zeros_like(numeric.chain.joint_translation),
        tool_translation=np.zeros(3),
    )
    codes = numeric.ik.branches.code(chain, np.zeros((3, 6)))
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(
            codes, _reference_codes(dataclasses.replace(numeric, chain=chain), np.zeros((3, 6)))
        )


def test_branch_signs_refuse_joints_the_chain_lacks() -> None:
    _, numeric = numeric_ur()
    ik = numeric.ik
    assert isinstance(ik, NumericIK)
    with pytest.raises(ValueError, match="joints"):
        dataclasses.replace(ik.branches, joints=(0, 1, 9)).code(numeric.chain, np.zeros((2, 6)))
    with pytest.raises(ValueError, match="joints"):
        dataclasses.replace(ik.branches, joints=(0, 1, 2)).code(numeric.chain, np.zeros((2, 6)))
    with pytest.raises(ValueError, match="q: expected"):
        ik.branches.code(numeric.chain, np.zeros((2, 7)))


def bases_along_a_line(ur: RobotModel, count: int, step_m: float) -> np.ndarray:
    """One tool pose seen from ``count`` bases ``step_m`` apart along x: targets (count, 4, 4)."""
    world = ur.forward_kinematics(np.array([0.3, -1.9, 1.9, -1.6, -1.2, 0.4])).tool
    shift = np.zeros((count, 4, 4))
    shift[:, 0, 3] = -step_m * np.arange(count)  # the base moves +x: the target moves -x in it
    return world + shift


def test_warm_pairs_join_a_target_to_the_anchor_before_it_only_when_near() -> None:
    ur, _ = numeric_ur()
    reach, _ = chain_reach(ur.chain, ur.position_limits)
    near = bases_along_a_line(ur, 10, 0.01)
    cold, warm, anchor = warm_pairs(near, reach)
    np.testing.assert_array_equal(cold, np.arange(0, 10, WARM_STRIDE))
    np.testing.assert_array_equal(anchor, warm - warm % WARM_STRIDE)
    assert len(cold) + len(warm) == 10
    far = bases_along_a_line(ur, 10, 1.5 * WARM_DISTANCE_SHARE * reach)  # steps past the distance
    cold, warm, _ = warm_pairs(far, reach)
    np.testing.assert_array_equal(cold, np.arange(10))
    assert len(warm) == 0


def test_warm_starts_give_the_closed_forms_solutions_with_less_work(monkeypatch: pytest.MonkeyPatch) -> None:
    ur, numeric = numeric_ur()
    # one pose from 48 bases 5 mm apart, from where 4 branches reach it to where all 8 do: the
    # targets after the last 4-branch anchor must find the other 4 from the table
    world = ur.forward_kinematics(np.array([0.3, -1.2, 1.5, -1.8, -1.6, 0.4])).tool
    targets = np.repeat(world[None], 48, axis=0)
    targets[:, 0, 3] -= 0.255 - 0.005 * np.arange(48)
    reach, _ = chain_reach(ur.chain, ur.position_limits)
    assert len(warm_pairs(targets, reach)[1]) == 36  # three of every four start warm
    ik = numeric.ik
    assert isinstance(ik, NumericIK) and ik.warm_starts
    cold_model = dataclasses.replace(numeric, ik=dataclasses.replace(ik, warm_starts=False))
    refined = []
    solve = ik_numeric.solve_from_starts

    def counting(chain, targets, starts, *args, **kwargs):  # type: ignore[no-untyped-def]
        refined[-1] += int(np.isfinite(starts).all(axis=-1).sum())
        return solve(chain, targets, starts, *args, **kwargs)

    monkeypatch.setattr(ik_numeric, "solve_from_starts", counting)
    closed = ur.inverse_kinematics(targets)
    refined.append(0)
    warm = numeric.inverse_kinematics(targets)
    refined.append(0)
    cold = cold_model.inverse_kinematics(targets)
    assert closed.feasible.sum(axis=1)[[40, 41]].tolist() == [4, 8]
    np.testing.assert_array_equal(warm.feasible, closed.feasible)
    np.testing.assert_array_equal(cold.feasible, closed.feasible)
    both = closed.feasible
    for found in (warm, cold):
        gap = np.abs((closed.q[both] - found.q[both] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
        assert gap.max() < 1e-7, gap.max()
    # the anchors are searched as without warm starts, bit for bit; the others refine fewer starts
    np.testing.assert_array_equal(warm.q[::WARM_STRIDE], cold.q[::WARM_STRIDE])
    assert refined[0] < 0.8 * refined[1], refined


def test_a_target_with_a_self_motion_starts_cold() -> None:
    # the so100 ended at its gripper has 5 joints: a point leaves it a self-motion, along which a
    # neighbour's solution would pull the warm start away from the cold search's solution
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotFileWarning)
        arm = load_urdf(example_robot_data("so_arm_description/urdf/so100.urdf"), tip="gripper")
    assert arm.n_joints == 5 and isinstance(arm.ik, NumericIK)
    point = arm.forward_kinematics(np.array([0.3, 1.2, -1.0, 0.6, 0.2])).tool[:3, 3]
    targets = point + np.array([0.002, 0.0, 0.0]) * np.arange(12)[:, None]
    reach, _ = chain_reach(arm.chain, arm.position_limits)
    assert len(warm_pairs(targets, reach)[1]) == 9  # near enough to start warm, were it allowed
    warm = arm.ik.solve(arm.chain, targets)
    cold = dataclasses.replace(arm.ik, warm_starts=False).solve(arm.chain, targets)
    assert (warm[1] == 0).any(axis=1).all()
    np.testing.assert_array_equal(warm[0], cold[0])
    np.testing.assert_array_equal(warm[1], cold[1])
