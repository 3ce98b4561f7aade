"""The batched evaluator: invariances, batching, configuration choice and feasibility."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from baseplace import Criterion, Move, RobotModel, Task, load_robot
from baseplace.evaluate import evaluate, make_objective
from baseplace.kernels.reasons import Reason
from baseplace.kernels.spatial import rot_z

EXAMPLE3 = Task(moves=(Move(start=[1.2, 0.8, 0.6], goal=[1.4, -0.6, 1.2], duration_s=1.0),))
FIELDS = ["cost", "energy_j", "index_ed", "absolute_work_j", "critic_torque_nm", "pacs_t"]


def grid(step: float = 0.25) -> np.ndarray:
    x = np.arange(-1, 1 + 1e-9, step)
    xx, yy = np.meshgrid(x, x, indexing="ij")
    return np.stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)], axis=-1)


@pytest.mark.parametrize("angle", [0.7, -2.1, np.pi])
def test_criteria_are_invariant_when_the_cell_rotates_about_the_vertical(angle: float) -> None:
    arm = load_robot("paper-arm")
    rot = rot_z(angle)
    rotated = Task(moves=tuple(Move(rot @ m.start, rot @ m.goal, m.duration_s) for m in EXAMPLE3.moves))
    bases = grid()
    a = evaluate(arm, EXAMPLE3, bases)
    b = evaluate(arm, rotated, bases @ rot.T)
    np.testing.assert_array_equal(a.feasible, b.feasible)
    for name in FIELDS:
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-9, atol=1e-9)


def test_base_yaw_is_the_same_as_rotating_the_cell_the_other_way() -> None:
    arm = load_robot("paper-arm")
    yaw = 0.4
    bases = grid(0.5)
    with_yaw = np.column_stack([bases, np.full(len(bases), yaw)])
    rot = rot_z(-yaw)
    # the world seen from a yawed base at O is the world rotated by -yaw about O
    a = evaluate(arm, EXAMPLE3, with_yaw)
    for i in np.nonzero(a.feasible)[0][:5]:
        o = bases[i]
        moved = Task(tuple(Move(o + rot @ (m.start - o), o + rot @ (m.goal - o)) for m in EXAMPLE3.moves))
        b = evaluate(arm, moved, bases[i : i + 1])
        np.testing.assert_allclose(a.index_ed[i], b.index_ed[0], rtol=1e-9)


def test_batched_evaluation_equals_a_loop_and_ignores_chunking() -> None:
    arm = load_robot("paper-arm")
    bases = grid(0.4)
    batched = evaluate(arm, EXAMPLE3, bases, chunk_size=7)
    whole = evaluate(arm, EXAMPLE3, bases)
    for i, base in enumerate(bases):
        single = evaluate(arm, EXAMPLE3, base[None])
        for name in FIELDS:
            np.testing.assert_allclose(getattr(single, name)[0], getattr(batched, name)[i], rtol=1e-12)
        assert single.reason[0] == batched.reason[i]
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(whole, name), getattr(batched, name))


@pytest.mark.parametrize("kind", ["index-ed", "energy", "pacs-t", "absolute-work", "peak-torque"])
def test_auto_keeps_the_cheapest_feasible_configuration(kind: str) -> None:
    arm = load_robot("paper-arm")
    bases = grid(0.5)
    criterion = Criterion(kind, gamma=2.0)
    auto = evaluate(arm, EXAMPLE3, bases, criterion)
    fixed = np.stack(
        [
            evaluate(
                arm,
                Task(EXAMPLE3.moves, configuration=label),
                bases,
                criterion,
            ).cost
            for label in arm.ik.labels
        ]
    )
    np.testing.assert_allclose(auto.cost, fixed.min(axis=0), rtol=1e-12)
    assert np.all(auto.feasible == np.isfinite(fixed).any(axis=0))
    chosen = np.array(arm.ik.labels)[auto.configuration[auto.feasible]]
    assert set(chosen) <= set(arm.ik.labels)


def test_unreachable_bases_are_infeasible_never_zero() -> None:
    arm = load_robot("paper-arm")
    ev = evaluate(arm, EXAMPLE3, np.array([[-1.0, -1.0, 0.0], [0.0, 0.0, 0.0]]))
    assert not ev.feasible[0] and ev.feasible[1]
    assert ev.cost[0] == np.inf and np.isnan(ev.energy_j[0])
    assert ev.reason[0] == Reason.UNREACHABLE
    assert "out of reach" in ev.reason_text(0)
    assert ev.cost[1] > 0


def test_torque_and_speed_limits_make_a_base_infeasible_with_the_joint_named() -> None:
    base = load_robot("paper-arm")
    reference = evaluate(base, EXAMPLE3, np.zeros((1, 3)))
    peak = reference.peak_torque_nm[0]
    torque_limits = np.full(6, np.inf)
    torque_limits[1] = 0.9 * peak[1]  # the shoulder is rated a little under what the move needs
    weak = RobotModel("weak", base.chain, torque_limits=torque_limits, ik=base.ik, energy_joints=(0, 1, 2))
    ev = evaluate(
        weak, Task(EXAMPLE3.moves, configuration=base.ik.labels[reference.configuration[0]]), np.zeros((1, 3))
    )
    assert ev.reason[0] == Reason.TORQUE_LIMIT and ev.limit_joint[0] == 1
    np.testing.assert_allclose(ev.limit_ratio[0], 1 / 0.9, rtol=1e-9)
    assert "joint 2" in ev.reason_text(0) and "torque" in ev.reason_text(0)

    speed_limits = np.full(6, 0.1)  # rad/s: far too slow for a 1 s move
    slow = RobotModel("slow", base.chain, velocity_limits=speed_limits, ik=base.ik)
    ev = evaluate(slow, EXAMPLE3, np.zeros((1, 3)))
    assert ev.reason[0] == Reason.VELOCITY_LIMIT and not ev.feasible[0]


def test_payload_raises_the_energy_of_a_lifting_move() -> None:
    arm = load_robot("paper-arm")
    bare = evaluate(arm, EXAMPLE3, np.zeros((1, 3)))
    label = arm.ik.labels[bare.configuration[0]]  # the same branch, so the arm moves the same way
    loaded = evaluate(arm, Task(EXAMPLE3.moves, payload_kg=5.0, configuration=label), np.zeros((1, 3)))
    # the payload rises by 0.6 m: at least m g dh more signed work in total
    extra = loaded.move_work_j[0].sum() - bare.move_work_j[0].sum()
    np.testing.assert_allclose(extra, 5.0 * 9.81 * 0.6, rtol=1e-8)


def test_objective_is_the_evaluators_cost() -> None:
    arm = load_robot("paper-arm")
    objective = make_objective(arm, EXAMPLE3, Criterion("pacs-t", gamma=1.0))
    bases = grid(0.5)
    np.testing.assert_array_equal(
        objective(bases), evaluate(arm, EXAMPLE3, bases, Criterion("pacs-t", gamma=1.0)).cost
    )


@pytest.mark.parametrize("example", ["ur5e_palletizing.yaml", "ur10e_machine_tending.yaml"])
def test_objective_is_the_evaluators_cost_in_a_cell_with_yaws(example: str) -> None:
    """The searches' cost-only pass keeps the evaluator's cell checks, yaw symmetry and
    configuration choice: every cost equal, on bases feasible, stopped by the cell and out of
    reach."""
    from baseplace.io.taskfile import load_task_file

    problem = load_task_file(Path(__file__).resolve().parents[1] / "examples" / example).problem
    rng = np.random.default_rng(3)
    bases = problem.space.bases(rng.integers(0, problem.space.shape, (400, problem.space.dims)))
    objective = make_objective(problem.robot, problem.task, problem.criterion)
    full = evaluate(problem.robot, problem.task, bases, problem.criterion)
    reasons = set(full.reason.tolist())
    cell = {int(Reason.COLLISION), int(Reason.FOOTPRINT)}
    assert int(Reason.FEASIBLE) in reasons and reasons & cell and len(reasons) >= 3
    np.testing.assert_array_equal(objective(bases), full.cost)


def test_a_cycle_sums_its_moves() -> None:
    arm = load_robot("paper-arm")
    a, b = [1.2, 0.8, 0.6], [1.4, -0.6, 1.2]
    there = Task((Move(a, b),))
    back = Task((Move(b, a),))
    cycle = Task((Move(a, b), Move(b, a)))
    bases = grid(0.5)
    e1, e2, ec = (evaluate(arm, t, bases, Criterion("energy")) for t in (there, back, cycle))
    both = e1.feasible & e2.feasible
    np.testing.assert_allclose(ec.energy_j[both], e1.energy_j[both] + e2.energy_j[both], rtol=1e-10)
    np.testing.assert_allclose(
        ec.critic_torque_nm[both], np.maximum(e1.critic_torque_nm, e2.critic_torque_nm)[both], rtol=1e-12
    )


def test_empty_and_non_finite_bases() -> None:
    arm = load_robot("paper-arm")
    empty = evaluate(arm, EXAMPLE3, np.zeros((0, 3)))
    assert len(empty) == 0 and empty.peak_torque_nm.shape == (0, 6)
    ev = evaluate(arm, EXAMPLE3, np.array([[np.nan, 0.0, 0.0], [0.0, np.inf, 0.0], [0.0, 0.0, 0.0]]))
    assert list(ev.feasible) == [False, False, True]
    assert (ev.reason[:2] == Reason.NOT_FINITE).all() and np.isinf(ev.cost[:2]).all()
    with pytest.raises(ValueError, match="bases"):
        evaluate(arm, EXAMPLE3, np.zeros((3, 2)))


def _unlimited(robot: RobotModel) -> RobotModel:
    from dataclasses import replace

    return replace(robot, position_limits=np.tile([-np.inf, np.inf], (robot.n_joints, 1)))


def test_joints_with_a_range_wider_than_a_turn_still_go_the_short_way() -> None:
    """A UR's +-360 deg joints: angles straddling +-180 deg must not make a joint turn the long way
    (found on the UR10e example: 268 deg instead of 92 deg, and a base wrongly over its speed)."""
    ur = load_robot("ur10e")
    free = _unlimited(ur)
    down = np.diag([1.0, -1.0, -1.0])  # tool pointing down
    pick, place = np.eye(4), np.eye(4)
    pick[:3, :3] = place[:3, :3] = down
    pick[:3, 3], place[:3, 3] = [-0.7, 0.15, 0.3], [-0.6, -0.45, 0.5]  # around the +-180 deg heading
    task = Task((Move(pick, place, 1.5), Move(place, pick, 1.5)), payload_kg=2.0)
    rng = np.random.default_rng(4)
    bases = np.column_stack([rng.uniform(-0.3, 0.3, (40, 2)), np.zeros(40)])
    limited = evaluate(ur, task, bases, Criterion("energy", energy="absolute"))
    unlimited = evaluate(free, task, bases, Criterion("energy", energy="absolute"))
    assert limited.feasible.any()
    np.testing.assert_array_equal(limited.feasible, unlimited.feasible)
    np.testing.assert_allclose(limited.cost, unlimited.cost, rtol=1e-12)
    assert np.nanmax(np.abs(limited.q_goal - limited.q_start)) <= np.pi + 1e-9


def test_a_range_that_forbids_the_short_way_makes_the_joint_go_round() -> None:
    base = load_robot("paper-arm")
    limits = np.tile([-np.inf, np.inf], (6, 1))
    limits[0] = [-np.pi, np.pi]  # joint 1 may not pass through 180 deg
    fenced = RobotModel("fenced", base.chain, position_limits=limits, ik=base.ik, energy_joints=(0, 1, 2))
    task = Task((Move([-1.0, -0.6, 1.0], [-1.0, 0.6, 1.0]),))  # headings -149 deg -> +149 deg
    free = evaluate(base, task, np.zeros((1, 3)), Criterion("energy"), n_nodes=33)
    fenced_ev = evaluate(
        fenced, Task(task.moves, configuration=base.ik.labels[free.configuration[0]]), np.zeros((1, 3))
    )
    turn_free = free.q_goal[0, 0, 0] - free.q_start[0, 0, 0]
    turn_fenced = fenced_ev.q_goal[0, 0, 0] - fenced_ev.q_start[0, 0, 0]
    assert abs(turn_free) < np.pi and abs(turn_fenced) > np.pi  # the long way round, through 0
    np.testing.assert_allclose(abs(turn_free) + abs(turn_fenced), 2 * np.pi, rtol=1e-9)


def test_reasons_name_the_most_basic_failure_and_the_joint() -> None:
    base = load_robot("paper-arm")
    limits = np.tile([-np.inf, np.inf], (6, 1))
    limits[2] = [-0.2, 0.2]  # the elbow barely moves
    stiff = RobotModel("stiff", base.chain, position_limits=limits, ik=base.ik, energy_joints=(0, 1, 2))
    # P_A is out of reach from the base, P_B is reachable but breaks the elbow's range
    task = Task((Move([3.0, 0.0, 1.0], [1.0, 0.3, 1.5]),))
    ev = evaluate(stiff, task, np.zeros((1, 3)))
    assert ev.reason[0] == Reason.UNREACHABLE
    task = Task((Move([1.0, -0.3, 1.5], [1.0, 0.3, 1.5]),))
    ev = evaluate(stiff, task, np.zeros((1, 3)))
    assert ev.reason[0] == Reason.POSITION_LIMIT and ev.limit_joint[0] == 2
    assert ev.reason_text(0, stiff.joint_names) == "joint3 would leave its position range"


def test_a_move_can_carry_its_own_payload() -> None:
    """Pick (loaded) and return (empty): each move's energy follows its own payload."""
    arm = load_robot("paper-arm")
    a, b = [1.2, 0.8, 0.6], [1.4, -0.6, 1.2]
    bases = grid(0.5)
    label = "front-up"
    per_move = Task(
        (Move(a, b, payload_kg=4.0), Move(b, a, payload_kg=0.0)), payload_kg=9.0, configuration=label
    )
    there = Task((Move(a, b),), payload_kg=4.0, configuration=label)
    back = Task((Move(b, a),), configuration=label)
    cycle = evaluate(arm, per_move, bases, Criterion("energy"))
    e1 = evaluate(arm, there, bases, Criterion("energy"))
    e2 = evaluate(arm, back, bases, Criterion("energy"))
    ok = cycle.feasible
    assert ok.any()
    np.testing.assert_allclose(cycle.energy_j[ok], e1.energy_j[ok] + e2.energy_j[ok], rtol=1e-10)
    with pytest.raises(ValueError, match="payload"):
        Move(a, b, payload_kg=-1.0)


def test_a_tool_offset_moves_the_point_the_task_places() -> None:
    ur = load_robot("ur5e")
    tcp = ur.with_tool(np.eye(3), [0.0, 0.0, 0.15])  # a 15 cm gripper along the flange's z
    q = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
    flange = ur.forward_kinematics(q).tool
    tip = tcp.forward_kinematics(q).tool
    np.testing.assert_allclose(tip[:3, 3], flange[:3, 3] + 0.15 * flange[:3, 2], atol=1e-12)
    solutions = tcp.inverse_kinematics(tip)
    reached = tcp.forward_kinematics(solutions.q[solutions.feasible]).tool
    np.testing.assert_allclose(reached, np.broadcast_to(tip, reached.shape), atol=1e-9)
    with pytest.raises(ValueError, match="wrist centre"):
        load_robot("paper-arm").with_tool(np.eye(3), [0, 0, 0.1])


def test_a_urdf_robot_with_numeric_ik_finds_what_the_closed_form_finds(tmp_path) -> None:
    """The UR5e exported to URDF and loaded back has no closed form: damped least squares from
    several starts, continued from point to point, must reach the same cheapest placement."""
    from baseplace.io.urdf import save_urdf

    ur = load_robot("ur5e")
    save_urdf(ur, tmp_path / "ur5e.urdf")
    numeric = load_robot(tmp_path / "ur5e.urdf")
    pick, place = np.eye(4), np.eye(4)
    pick[:3, :3] = np.diag([1.0, -1.0, -1.0])
    place[:3, :3] = rot_z(np.pi / 2) @ pick[:3, :3]
    pick[:3, 3], place[:3, 3] = [0.4, -0.3, 0.2], [0.3, 0.4, 0.3]
    task = Task((Move(pick, place, 1.5),), payload_kg=2.0)
    bases = grid(0.5) * 0.2  # 25 bases, x and y in [-0.2, 0.2]
    criterion = Criterion("energy", energy="absolute")
    closed = evaluate(ur, task, bases, criterion)
    found = evaluate(numeric, task, bases, criterion)
    assert closed.feasible.all() and found.feasible.all()
    assert np.argmin(found.cost) == np.argmin(closed.cost)
    np.testing.assert_allclose(found.cost.min(), closed.cost.min(), rtol=1e-6)


def test_a_closed_cycle_brings_limited_joints_back_to_where_they_started() -> None:
    """A cycle that ends where it starts must end on the same turn of every limited joint, or the
    costed cycle is not the one that repeats (found on the Puma example: joint 6 ended 360 deg off)."""
    base = load_robot("paper-arm")
    limits = np.tile([-np.inf, np.inf], (6, 1))
    limits[0] = [-np.pi, 3 * np.pi]  # joint 1 has two turns of room
    roomy = RobotModel("roomy", base.chain, position_limits=limits, ik=base.ik, energy_joints=(0, 1, 2))
    a, b, c = [1.0, 0.0, 1.2], [-0.5, 0.9, 1.2], [-0.5, -0.9, 1.2]  # headings 0, 119, -119 deg
    cycle = Task((Move(a, b), Move(b, c), Move(c, a)), configuration="front-up")
    ev = evaluate(roomy, cycle, np.zeros((1, 3)))
    assert ev.feasible[0]
    np.testing.assert_allclose(ev.q_goal[0, -1], ev.q_start[0, 0], atol=1e-12)
    # it keeps turning the same way on the way round, then unwinds on the last move
    turns = ev.q_goal[0, :, 0] - ev.q_start[0, :, 0]
    np.testing.assert_allclose(turns.sum(), 0.0, atol=1e-12)
