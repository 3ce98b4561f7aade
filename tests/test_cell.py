"""Cells: obstacles, the floor, keep-out zones and self-collision decide feasibility.

The distances themselves are checked against coal in tests/test_distance.py and
tests/test_cell_reference.py; here: what the evaluator makes of them, by properties that hold
whatever the sampling, and the task file's ``cell:``.
"""

from __future__ import annotations

import dataclasses
import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from baseplace.cell_check import CellCheck
from baseplace.cli import main
from baseplace.evaluate import evaluate
from baseplace.io.taskfile import TaskFileError, load_task_file, parse_task_text
from baseplace.kernels.reasons import Reason
from baseplace.kernels.trajectories import normalised_path
from baseplace.model.cell import Cell, Solid
from baseplace.model.collision import self_collision_pairs
from baseplace.model.registry import load_robot
from baseplace.model.task import Move, Task

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

PAPER = load_robot("paper-arm")
UR5E = load_robot("ur5e")
#: Example 3's move: the paper arm's wrist centre from P_A to P_B in 1 s.
MOVE = Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0)
TASK = Task((MOVE,))
GRID = np.array([(x, y, 0.0) for x in np.linspace(-0.8, 0.8, 9) for y in np.linspace(-0.8, 0.8, 9)])


def _wrist(robot, q):  # world position of the tool point at joint positions q (n,)
    return robot.forward_kinematics(q).tool_point


@settings(max_examples=30, suppress_health_check=[HealthCheck.filter_too_much])
@given(
    q0=st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    dq=st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    u=st.floats(0.05, 0.95),
)
def test_a_move_through_a_small_box_is_caught_whatever_the_sampling(q0, dq, u):
    """A 1 cm box where the wrist passes at some moment of the move, clear of both ends."""
    q0, dq = np.array(q0), np.array(dq)
    s = normalised_path("cubic", np.array([0.0, u, 1.0]))[0]
    ends = [_wrist(PAPER, q0 + dq * si) for si in s]
    box = Solid.box("fixture", [0.01, 0.01, 0.01], ends[1])
    assume(min(np.linalg.norm(ends[0] - ends[1]), np.linalg.norm(ends[2] - ends[1])) > 0.2)
    check = CellCheck(PAPER, Cell(obstacles=(box,), self_collision=False), "cubic", np.ones(1))
    found = check.cycles(np.zeros((1, 3)), q0[None, None], dq[None, None])
    assert found.hit[0]
    assert check.names[found.other[0]] == "fixture"
    assert found.distance_m[0] < 0


@settings(max_examples=20, suppress_health_check=[HealthCheck.filter_too_much])
@given(
    q0=st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    dq=st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    n_moves=st.integers(1, 20),
    data=st.data(),
)
def test_the_move_through_the_box_is_the_one_named_in_a_long_cycle(q0, dq, n_moves, data):
    """Moves are screened in blocks (their ends and middles first): in a cycle of up to 20 moves
    that hold the arm still, but for one through a 1 cm box, that one is named."""
    q0, dq = np.array(q0), np.array(dq)
    through = data.draw(st.integers(0, n_moves - 1))
    s = normalised_path("cubic", np.array([0.0, 0.37, 1.0]))[0]
    ends = [_wrist(PAPER, q0 + dq * si) for si in s]
    assume(min(np.linalg.norm(ends[0] - ends[1]), np.linalg.norm(ends[2] - ends[1])) > 0.2)
    box = Solid.box("fixture", [0.01, 0.01, 0.01], ends[1])
    check = CellCheck(PAPER, Cell(obstacles=(box,), self_collision=False), "cubic", np.ones(n_moves))
    still = np.zeros((1, 1, 6))
    assume(not check.cycles(np.zeros((1, 3)), q0[None, None], still).hit[0])  # the arm at rest is clear
    travel = np.zeros((1, n_moves, 6))
    travel[0, through] = dq
    found = check.cycles(np.zeros((1, 3)), np.tile(q0, (1, n_moves, 1)), travel)
    assert found.hit[0] and found.move[0] == through
    assert check.names[found.other[0]] == "fixture"


def test_a_long_cycle_collides_exactly_when_one_of_its_moves_does():
    """The moves of a cycle share the kernel's samples in blocks (every move's ends and quarter
    points first, then each move refined): checked together, 1,000 random cycles of 2-19 moves
    among three small boxes collide exactly when some move checked alone does, and the move
    named is one of those. (Were a refinement to overwrite a later move's first samples, one of
    these cycles would miss its contact.)"""
    verdicts = []
    for seed in range(1000):
        rng = np.random.default_rng(seed)
        n_moves = int(rng.integers(2, 20))
        knots = rng.uniform(-2.5, 2.5, (n_moves + 1, 6))  # a continuous cycle through random poses
        q_start, travel = knots[:-1], np.diff(knots, axis=0)
        boxes = []
        for i in range(3):  # 4 cm boxes near where the wrist passes somewhere
            m, s = rng.integers(n_moves), rng.uniform(0.1, 0.9)
            near = _wrist(PAPER, q_start[m] + s * travel[m]) + rng.normal(size=3) * 0.08
            boxes.append(Solid.box(f"box{i}", [0.02, 0.02, 0.02], near))
        cell = Cell(obstacles=tuple(boxes), self_collision=False)
        alone = CellCheck(PAPER, cell, "cubic", np.ones(1)).cycles(
            np.zeros((n_moves, 3)), q_start[:, None], travel[:, None]
        )
        together = CellCheck(PAPER, cell, "cubic", np.ones(n_moves)).cycles(
            np.zeros((1, 3)), q_start[None], travel[None]
        )
        verdicts.append(together.hit[0])
        assert together.hit[0] == alone.hit.any(), seed
        if together.hit[0]:
            assert alone.hit[together.move[0]], seed
    assert 0.5 < np.mean(verdicts) < 0.98  # both kinds of cycle are there


def test_obstacles_out_of_reach_change_no_result_bit_for_bit():
    far = Cell(
        obstacles=(Solid.box("far", [1, 1, 1], [40, 0, 0]), Solid.sphere("above", 0.5, [0, 0, 30])),
        floor_z=-20.0,
        self_collision=False,
    )
    plain = evaluate(PAPER, TASK, GRID)
    celled = evaluate(PAPER, dataclasses.replace(TASK, cell=far), GRID)
    for name in ("cost", "feasible", "reason", "configuration", "energy_j", "peak_torque_nm", "q_goal"):
        np.testing.assert_array_equal(getattr(celled, name), getattr(plain, name))
    assert plain.feasible.sum() > 10
    assert np.all(np.isnan(plain.clearance_m))  # no cell: nothing checked
    assert np.all(celled.clearance_m[celled.feasible] > 10)  # the floor, 20 m down, is nearest


def _cell_with_box(half_size: float) -> Cell:
    return Cell(obstacles=(Solid("block", "box", [half_size] * 3, [0.9, 0.2, 0.7]),), self_collision=False)


def test_a_feasible_base_stays_feasible_when_its_obstacle_shrinks():
    big = evaluate(PAPER, dataclasses.replace(TASK, cell=_cell_with_box(0.3)), GRID)
    small = evaluate(PAPER, dataclasses.replace(TASK, cell=_cell_with_box(0.15)), GRID)
    plain = evaluate(PAPER, TASK, GRID)
    assert np.all(small.feasible[big.feasible])
    assert np.all(plain.feasible[small.feasible])
    hit = big.reason == Reason.COLLISION
    assert hit.sum() > 5 and (small.feasible & hit).any()  # the box matters, and less when smaller
    # the kept configuration is the cheapest collision-free one: never cheaper than without the box
    assert np.all(big.cost[big.feasible] >= plain.cost[big.feasible])


def test_a_collision_names_the_link_the_obstacle_the_move_and_the_time():
    evaluation = evaluate(PAPER, dataclasses.replace(TASK, cell=_cell_with_box(0.3)), GRID)
    i = int(np.flatnonzero(evaluation.reason == Reason.COLLISION)[0])
    text = evaluation.reason_text(i)
    assert " hits block in move 1 at t = " in text and text.endswith(" s")
    assert text.split()[0] in PAPER.collision.body_names
    assert 0 <= evaluation.contact_time_s[i] <= 1.0
    assert evaluation.clearance_m[i] < 0
    assert np.isinf(evaluation.cost[i]) and not evaluation.feasible[i]


def test_auto_keeps_the_cheapest_collision_free_configuration():
    cell = _cell_with_box(0.3)
    with_cell = evaluate(PAPER, dataclasses.replace(TASK, cell=cell), GRID)
    plain = evaluate(PAPER, TASK, GRID)
    moved = np.flatnonzero(with_cell.feasible & (with_cell.configuration != plain.configuration))
    assert len(moved), "the box should push some base onto another configuration"
    for i in moved[:3]:
        label = with_cell.labels[with_cell.configuration[i]]
        fixed = dataclasses.replace(TASK, configuration=label, cell=cell)
        again = evaluate(PAPER, fixed, GRID[i : i + 1])
        assert again.feasible[0] and again.cost[0] == with_cell.cost[i]
        cheaper = dataclasses.replace(TASK, configuration=plain.labels[plain.configuration[i]], cell=cell)
        assert evaluate(PAPER, cheaper, GRID[i : i + 1]).reason[0] == Reason.COLLISION


def test_the_floor_spares_the_base_link_and_catches_a_link_below_it():
    # the wrist centre 0.2 m above a floor at the base's height: the bars (0.05 m) pass; at 0.03 m
    # the wrist's capsules dip under it
    high = Task((Move([1.0, 0.3, 0.2], [1.0, -0.3, 0.2]),), cell=Cell(floor_z=0.0, self_collision=False))
    low = Task((Move([1.0, 0.3, 0.03], [1.0, -0.3, 0.03]),), cell=Cell(floor_z=0.0, self_collision=False))
    base = np.zeros((1, 3))
    ok, hit = evaluate(PAPER, high, base), evaluate(PAPER, low, base)
    assert ok.feasible[0], ok.reason_text(0)
    assert not hit.feasible[0] and "hits floor in move 1" in hit.reason_text(0)
    assert hit.geometry_names[hit.contact_link[0]] != "column"


def test_keep_out_zones_and_obstacles_block_the_pedestal():
    cell = Cell(
        obstacles=(Solid.box("table", [0.4, 0.4, 0.8], [0.0, 0.6, 0.4]),),
        keep_out=(Solid.box("walkway", [2.0, 0.3, 0.1], [0.0, -0.6, 0.05]),),
        floor_z=0.0,
        footprint_radius_m=0.15,
        self_collision=False,
    )
    bases = np.array([[0.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, -0.5, 0.0], [0.0, 0.3, 0.0], [0.0, 0.2, 0.0]])
    evaluation = evaluate(PAPER, dataclasses.replace(TASK, cell=cell), bases)
    assert evaluation.reason_text(1) == "the pedestal stands in table"
    assert evaluation.reason_text(2) == "the pedestal stands in walkway"
    assert evaluation.reason_text(3) == "the pedestal stands in table"  # 0.1 m away, radius 0.15
    assert evaluation.reason[4] != Reason.FOOTPRINT  # 0.2 m away
    assert np.all(np.isnan(evaluation.energy_j[1:4]))


def test_self_collision_pairs_leave_out_adjacent_always_and_never_touching_links():
    pairs = self_collision_pairs(UR5E.chain, UR5E.collision, UR5E.position_limits)
    body = UR5E.collision.body
    assert len(pairs)
    assert np.all(np.abs(body[pairs[:, 0]] - body[pairs[:, 1]]) >= 2)
    names = UR5E.collision.body_names
    kept = {frozenset((names[body[a]], names[body[b]])) for a, b in pairs}
    assert frozenset(("base_link", "forearm_link")) in kept  # a folded arm reaches its base
    ignored = self_collision_pairs(
        UR5E.chain, UR5E.collision, UR5E.position_limits, ignore=(("base_link", "forearm_link"),)
    )
    assert len(ignored) < len(pairs)
    with pytest.raises(ValueError, match="unknown link 'elbow'"):
        self_collision_pairs(
            UR5E.chain, UR5E.collision, UR5E.position_limits, check=(("elbow", "base_link"),)
        )


def test_the_arm_folded_onto_its_own_base_is_a_self_collision():
    # the paper arm's wrist centre inside its own column
    task = Task(
        (Move([0.05, 0.0, 0.5], [0.5, 0.0, 0.5]),), cell=Cell(self_collision_check=(("column", "wrist_1"),))
    )
    evaluation = evaluate(PAPER, task, np.zeros((1, 3)))
    assert evaluation.reason[0] == Reason.COLLISION
    text = evaluation.reason_text(0)
    assert "column" in text and "in move 1 at t = 0.00 s" in text


CELL_TASK = textwrap.dedent(
    """
    robot: paper-arm
    moves:
      - {start: [1.2, 0.8, 0.6], goal: [1.4, -0.6, 1.2], duration: 1.0}
    search: {x: "-0.4:0.2:0.4", y: "-0.4:0.2:0.4", z: 0}
    cell:
      floor: -0.2
      clearance: 0.01
      obstacles:
        - {name: table, box: [1.2, 0.8, 0.75], position: [0.9, 0, 0.375], rpy_deg: [0, 0, 90]}
        - {name: column, cylinder: {radius: 0.1, length: 2.0}, position: [0, 1, 1]}
        - {name: fixture, sphere: 0.15, position: [0.6, -0.4, 0.9]}
      keep_out:
        - {name: conveyor, box: [2.0, 0.4, 1.0], position: [0, 0.7, 0.5]}
      base_footprint: {radius: 0.15}
      self_collision: {ignore: [[column, wrist_3]]}
    """
)


def test_the_task_file_cell_reads_every_field():
    cell = parse_task_text(CELL_TASK).task.cell
    assert cell is not None
    table, column, fixture = cell.obstacles
    np.testing.assert_allclose(table.size, [0.6, 0.4, 0.375])
    np.testing.assert_allclose(table.rotation, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    assert (column.kind, *column.size[:2]) == ("cylinder", 0.1, 1.0)
    assert (fixture.kind, fixture.size[0]) == ("sphere", 0.15)
    assert cell.keep_out[0].name == "conveyor" and cell.floor_z == -0.2 and cell.clearance_m == 0.01
    assert cell.footprint_radius_m == 0.15
    assert cell.self_collision_ignore == (("column", "wrist_3"),)


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ("{name: cone, cone: 1, position: [0, 0, 0]}", "cell.obstacles[0]", "cone"),
        ("{name: b, box: [1, -1, 1], position: [0, 0, 0]}", "cell.obstacles[0].box", "positive"),
        ("{name: b, box: [1, 1, 1], sphere: 1, position: [0, 0, 0]}", "cell.obstacles[0]", "exactly one"),
        ("{name: b, sphere: 0, position: [0, 0, 0]}", "cell.obstacles[0].sphere", "positive"),
        ("{name: b, sphere: 1, scale: 2, position: [0, 0, 0]}", "cell.obstacles[0]", "mesh only"),
        ("{name: b, sphere: 1}", "cell.obstacles[0].position", "required"),
    ],
)
def test_a_malformed_obstacle_names_its_field(change, field, words):
    text = CELL_TASK.replace(
        "- {name: table, box: [1.2, 0.8, 0.75], position: [0.9, 0, 0.375], rpy_deg: [0, 0, 90]}",
        f"- {change}",
    )
    with pytest.raises(TaskFileError) as caught:
        parse_task_text(text)
    assert caught.value.where.startswith(field), str(caught.value)
    assert words in str(caught.value)


def test_two_solids_of_one_name_and_unknown_links_are_refused():
    with pytest.raises(TaskFileError, match="given twice"):
        parse_task_text(CELL_TASK.replace("name: fixture", "name: table"))
    with pytest.raises(TaskFileError, match=r"self_collision.ignore\[0\]: unknown link 'elbow'"):
        parse_task_text(CELL_TASK.replace("[column, wrist_3]", "[column, elbow]"))


def test_the_cli_refuses_a_bad_cell_with_one_line_and_status_2(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(CELL_TASK.replace("sphere: 0.15", "sphere: -0.15"))
    assert main(["evaluate", str(path), "--base", "0", "0", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "bad.yaml: cell.obstacles[2].sphere" in err, err


def test_shipped_examples_with_cells_load():
    for path in sorted(EXAMPLES.glob("*.yaml")):
        loaded = load_task_file(path)
        if loaded.task.cell is not None:
            assert loaded.task.cell.obstacles or loaded.task.cell.floor_z is not None, path.name


URDF = """<robot name="two">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><cylinder radius="0.04" length="0.5"/></geometry></collision>
    <collision><geometry><mesh filename="package://nowhere/arm.stl"/></geometry></collision>
    <collision><geometry><sphere radius="-1"/></geometry></collision>
  </link>
  <link name="tip">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
</robot>"""


def test_urdf_collision_elements_become_capsules_and_flaws_are_warnings(tmp_path):
    from baseplace.io.urdf.elements import RobotFileWarning
    from baseplace.io.urdf.read import load_urdf

    path = tmp_path / "two.urdf"
    path.write_text(URDF)
    with pytest.warns(RobotFileWarning) as caught:
        robot = load_urdf(path)
    messages = [str(w.message) for w in caught]
    assert any("<collision> 3 left out" in m and "positive" in m for m in messages), messages
    assert any("collision meshes left out: arm (package://nowhere/arm.stl: not found)" in m for m in messages)
    assert any("no <collision> geometry on tip" in m for m in messages)
    caps = robot.collision
    assert caps.body_names == ("base", "arm", "tip")
    arm = np.flatnonzero(caps.body == 1)
    assert len(arm) == 1  # the cylinder; the mesh and the bad sphere are left out
    ends = np.sort([caps.a[arm[0]], caps.b[arm[0]]], axis=0)
    # the cylinder's axis is its local z, 0.25 m out along the link's x
    np.testing.assert_allclose(np.sort(np.linalg.norm(ends - [0.25, 0, 0], axis=1)), [0.25, 0.25], atol=1e-12)
    assert caps.radius[arm[0]] == pytest.approx(0.04)
    base = np.flatnonzero(caps.body == 0)
    assert caps.radius[base[0]] == pytest.approx(0.5 * np.hypot(0.2, 0.1))  # holds the box's corners


def test_an_obstacle_over_every_base_is_refused_naming_it(tmp_path, capsys):
    path = tmp_path / "covered.yaml"
    path.write_text(
        CELL_TASK.replace("position: [0.9, 0, 0.375], rpy_deg: [0, 0, 90]", "position: [0, 0, 0]")
    )
    assert main(["solve", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0, err
    assert "covered.yaml: cell: no base can do this task" in err and "the pedestal stands in table" in err


def test_evaluate_prints_the_smallest_clearance_and_where(tmp_path, capsys):
    path = tmp_path / "cell.yaml"
    path.write_text(CELL_TASK.replace("position: [0.9, 0, 0.375]", "position: [0.9, 3.0, 0.375]"))
    assert main(["evaluate", str(path), "--base", "0.4", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "Base: smallest clearance " in out and " m: upper_arm to fixture in move 1 at t = 1.00 s" in out, (
        out
    )
    shown = float(out.split("Base: smallest clearance ")[1].split(" m")[0])
    # the same distance by hand: the upper arm's capsule at the goal against the fixture sphere
    loaded = parse_task_text(path.read_text())
    at_goal = evaluate(loaded.robot, loaded.task, np.array([[0.4, 0.0, 0.0]])).q_goal[0, 0]
    frames = loaded.robot.forward_kinematics(at_goal).frames
    caps = loaded.robot.collision
    (c,) = np.flatnonzero(np.array(caps.body_names)[caps.body] == "upper_arm")
    frame = frames[caps.body[c] - 1]
    a, b = (frame[:3, :3] @ end + frame[:3, 3] + [0.4, 0, 0] for end in (caps.a[c], caps.b[c]))
    centre = np.array([0.6, -0.4, 0.9])
    u = np.clip((centre - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    by_hand = np.linalg.norm(a + u * (b - a) - centre) - 0.15 - caps.radius[c]
    assert shown == pytest.approx(by_hand, abs=6e-4)  # printed to the millimetre
    assert main(["evaluate", str(path), "--base", "0.4", "-0.4", "0", "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert (
        document["feasible"] is False and document["reason"] == "column hits fixture in move 1 at t = 0.00 s"
    )
    assert document["clearance_m"] < 0.01


def _mesh_task(tmp_path: Path, mesh_line: str) -> Path:
    path = tmp_path / "meshcell.yaml"
    text = CELL_TASK.replace(
        "- {name: fixture, sphere: 0.15, position: [0.6, -0.4, 0.9]}", f"- {mesh_line}"
    ).replace("position: [0.9, 0, 0.375]", "position: [0.9, 3.0, 0.375]")
    path.write_text(text)
    return path


def test_a_mesh_obstacle_is_read_relative_to_the_task_file_and_acts_as_its_solid(tmp_path):
    import trimesh

    (tmp_path / "parts").mkdir()
    trimesh.creation.box(extents=[300.0, 300.0, 300.0]).export(tmp_path / "parts" / "block.stl")  # mm
    path = _mesh_task(
        tmp_path, "{name: block, mesh: parts/block.stl, scale: 0.001, position: [0.6, -0.4, 0.9]}"
    )
    loaded = load_task_file(path)
    (block,) = loaded.task.cell.meshes
    assert block.kind == "mesh" and len(block.triangles) == 12
    np.testing.assert_allclose(block.size, [0.15, 0.15, 0.15])
    np.testing.assert_allclose(block.position, [0.6, -0.4, 0.9])
    # the same block as a primitive gives the same verdicts and clearances
    boxed = dataclasses.replace(
        loaded.task.cell,
        obstacles=tuple(
            Solid.box("block", [0.3] * 3, [0.6, -0.4, 0.9]) if s.kind == "mesh" else s
            for s in loaded.task.cell.obstacles
        ),
    )
    bases = np.array([(x, y, 0.0) for x in (-0.4, 0.0, 0.4) for y in (-0.4, 0.0, 0.4)])
    as_mesh = evaluate(loaded.robot, loaded.task, bases)
    as_box = evaluate(loaded.robot, dataclasses.replace(loaded.task, cell=boxed), bases)
    np.testing.assert_array_equal(as_mesh.reason, as_box.reason)
    assert (as_mesh.reason == Reason.COLLISION).any() and as_mesh.feasible.any()
    # outside, within the exact band, the same distances; beyond it the mesh's is a lower bound
    clear = as_box.clearance_m >= 0  # depths inside are measured apart
    exact = clear & ~as_mesh.clearance_at_least & ~as_box.clearance_at_least
    assert exact.sum() >= 2
    np.testing.assert_allclose(as_mesh.clearance_m[exact], as_box.clearance_m[exact], atol=1e-6)
    bound = clear & as_mesh.clearance_at_least
    assert np.all(as_mesh.clearance_m[bound] <= as_box.clearance_m[bound] + 1e-9)


@pytest.mark.parametrize(
    ("setup", "words"),
    [
        ("missing", "mesh part.stl: no such file"),
        ("garbage", "part.stl: no triangles"),
        ("open", "not a closed surface"),
    ],
)
def test_a_bad_mesh_is_refused_naming_the_field(tmp_path, capsys, setup, words):
    import trimesh

    stl = tmp_path / "part.stl"
    if setup == "garbage":
        stl.write_bytes(b"solid nonsense\n this is not an stl\n")
    elif setup == "open":
        box = trimesh.creation.box(extents=[0.3, 0.3, 0.3])
        trimesh.Trimesh(box.vertices, box.faces[:-2]).export(stl)  # a face missing
    path = _mesh_task(tmp_path, "{name: part, mesh: part.stl, position: [0.6, -0.4, 0.9]}")
    assert main(["evaluate", str(path), "--base", "0", "0", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "meshcell.yaml: cell.obstacles[2]: mesh" in err and words in err, err


def test_result_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    from baseplace.study.files import atomic_write_text

    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "out.json", "{}")
    finally:
        os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644  # not mkstemp's private 0600
