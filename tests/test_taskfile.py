"""Task files: the minimal file, defaults, every shipped example, and one message per mistake."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from helpers import MINIMAL_TASK
from numpy.testing import assert_allclose

from baseplace.io.taskfile import TaskFileError, load_task_file, parse_task_text
from baseplace.model.registry import load_robot

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

MINIMAL = MINIMAL_TASK


def parse(text: str) -> object:
    return parse_task_text(text, name="task.yaml")


def test_minimal_file_and_defaults() -> None:
    tf = parse_task_text(MINIMAL, name="task.yaml")
    assert tf.robot.name == "paper-arm"
    assert tf.space.shape == (201, 201, 1)
    assert tf.space.size == 40_401
    assert tf.criterion.kind == "index-ed"
    assert (tf.method.name, tf.method.seed, tf.method.budget, tf.method.params) == ("auto", 0, None, {})
    assert (tf.task.profile, tf.task.configuration, tf.task.payload_kg) == ("cubic", "auto", 0.0)
    assert_allclose(tf.human_base(), [0.0, 0.0, 0.0])
    assert_allclose(tf.task.moves[0].start, [1.2, 0.8, 0.6])
    assert tf.task.moves[0].duration_s == 1.0


def test_full_fields_are_converted() -> None:
    text = MINIMAL.replace("human: [0, 0, 0]", "human: [0.1, 0.2, 0, 90]") + (
        "profile: quintic\npayload: 2.5\nconfiguration: front-up\n"
        "criterion: {name: pacs-t, gamma: 2, energy: absolute, joints: [1, 2], critic_joint: 3}\n"
        "method: {name: pacs-t, seed: 7, budget: 50, max_iterations: 10, ants: 4,"
        " q0: 0.5, rho: 0.1, xi: 0.2}\n"
    )
    text = text.replace("  z: 0\n", '  z: 0\n  yaw: "0:90:180"\n')
    tf = parse_task_text(text, name="task.yaml")
    assert tf.task.profile == "quintic" and tf.task.payload_kg == 2.5 and tf.task.configuration == "front-up"
    c = tf.criterion
    assert (c.kind, c.gamma, c.energy, c.energy_joints, c.critic_joint) == (
        "pacs-t",
        2.0,
        "absolute",
        (0, 1),
        2,
    )
    assert tf.method.name == "pacs-t" and tf.method.seed == 7 and tf.method.budget == 50
    assert tf.method.params == {"max_iterations": 10, "n_ants": 4, "q0": 0.5, "rho": 0.1, "xi": 0.2}
    assert tf.space.names == ("x", "y", "z", "yaw")
    assert_allclose(tf.space.values[3], np.deg2rad([0, 90, 180]))
    assert_allclose(tf.human_base(), [0.1, 0.2, 0.0, np.pi / 2])


def test_pose_targets_use_degrees() -> None:
    text = (
        MINIMAL.replace("robot: paper-arm", "robot: ur5e")
        .replace("start: [1.2, 0.8, 0.6]", "start: {position: [0.4, 0.1, 0.3], rpy_deg: [180, 0, 90]}")
        .replace("goal: [1.4, -0.6, 1.2]", "goal: {position: [0.3, -0.2, 0.4], rpy_deg: [180, 0, 0]}")
    )
    tf = parse_task_text(text, name="task.yaml")
    start = tf.task.moves[0].start
    assert start.shape == (4, 4)
    assert_allclose(start[:3, 3], [0.4, 0.1, 0.3])
    # roll 180 deg then yaw 90 deg: x_tool -> world y, z_tool -> world -z
    assert_allclose(start[:3, 0], [0, 1, 0], atol=1e-12)
    assert_allclose(start[:3, 2], [0, 0, -1], atol=1e-12)


def test_inline_dh_robot_matches_the_builtin_paper_arm() -> None:
    robot_yaml = """\
robot:
  name: my-arm
  convention: modified
  angle_unit: deg
  rows: [[0, 0, 1, 0], [0, 90, 0, 0], [1, 0, 0, 0], [0, 90, 1, 0], [0, -90, 0, 0], [0, 90, 0, 0]]
  mass: [10, 10, 10, 0, 0, 0]
  com: [[0, 0, -0.5], [0.5, 0, 0], [0, -0.5, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]
  inertia: [[0.8333333333333334, 0.8333333333333334, 0], [0, 0.8333333333333334, 0.8333333333333334],
            [0.8333333333333334, 0, 0.8333333333333334], [0, 0, 0], [0, 0, 0], [0, 0, 0]]
  energy_joints: [1, 2, 3]
  critic_joint: 2
  limits: {velocity: [180, 180, 180, 360, 360, 360]}
"""
    tf = parse_task_text(MINIMAL.replace("robot: paper-arm\n", robot_yaml), name="task.yaml")
    arm = load_robot("paper-arm")
    assert tf.robot.name == "my-arm" and tf.robot.energy_joints == (0, 1, 2) and tf.robot.critic_joint == 1
    assert_allclose(tf.robot.velocity_limits[:3], np.pi)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-2, 2, (5, 6)) for _ in range(3))
    assert_allclose(tf.robot.inverse_dynamics(q, qd, qdd), arm.inverse_dynamics(q, qd, qdd), atol=1e-9)
    # a DH table must say whether its angles are degrees or radians
    with pytest.raises(TaskFileError, match=r"task.yaml: robot.angle_unit"):
        parse_task_text(
            MINIMAL.replace("robot: paper-arm\n", robot_yaml.replace("  angle_unit: deg\n", "")),
            name="task.yaml",
        )


@pytest.mark.parametrize("name", [f"example{i}.yaml" for i in range(1, 6)])
def test_shipped_examples_load_and_are_packaged(name: str) -> None:
    tf = load_task_file(EXAMPLES / name)
    assert tf.robot.name == "paper-arm" and tf.human_given
    packaged = resources.files("baseplace").joinpath("examples", name).read_text(encoding="utf-8")
    assert packaged == (EXAMPLES / name).read_text(encoding="utf-8"), "src/baseplace/examples is out of date"


def test_example_spaces_follow_the_paper() -> None:
    shapes = {i: load_task_file(EXAMPLES / f"example{i}.yaml").space.shape for i in range(1, 6)}
    assert shapes == {
        1: (101, 101, 101),
        2: (101, 101, 101),
        3: (201, 201, 1),
        4: (201, 201, 1),
        5: (201, 201, 1),
    }
    ex5 = load_task_file(EXAMPLES / "example5.yaml")
    assert_allclose(ex5.human_base(), [-0.5, -0.5, 0.0])  # Table 3's, see docs/conventions.md


def _edit(old: str, new: str) -> str:
    assert old in MINIMAL
    return MINIMAL.replace(old, new)


BROKEN = {
    "malformed YAML": ("robot: paper-arm\nmoves: [\n", "line 3", "malformed YAML"),
    "short point": (
        _edit("goal: [1.4, -0.6, 1.2]", "goal: [1.4, -0.6]"),
        "moves[0].goal",
        "expected 3 numbers, got 2",
    ),
    "missing field": (_edit("    duration: 1.0\n", ""), "moves[0].duration", "required"),
    "missing search": (MINIMAL.split("search:")[0], "search", "required"),
    "unknown field": (MINIMAL + "colour: red\n", "colour", "unknown field"),
    "misspelt field": (_edit("duration:", "duraton:"), "moves[0].duraton", "did you mean 'duration'"),
    "unknown robot": (_edit("paper-arm", "paper-armm"), "robot", "unknown robot 'paper-armm'"),
    "NaN duration": (_edit("duration: 1.0", "duration: .nan"), "moves[0].duration", "finite"),
    "NaN point": (_edit("[1.2, 0.8, 0.6]", "[1.2, .nan, 0.6]"), "moves[0].start", "finite"),
    "zero duration": (_edit("duration: 1.0", "duration: 0"), "moves[0].duration", "0.001 to 100000 s"),
    "negative duration": (_edit("duration: 1.0", "duration: -2"), "moves[0].duration", "0.001 to 100000 s"),
    "zero grid step": (_edit('x: "-1:0.01:1"', 'x: "-1:0:1"'), "search.x", "step must not be zero"),
    "step away": (_edit('x: "-1:0.01:1"', 'x: "1:0.01:-1"'), "search.x", "empty"),
    "range too large": (_edit('x: "-1:0.01:1"', 'x: "-1:1e-9:1"'), "search.x", "values"),
    "unknown coordinate": (_edit("  z: 0\n", "  z: 0\n  w: 1\n"), "search.w", "unknown field"),
    "unknown criterion": (MINIMAL + "criterion: energyy\n", "criterion", "unknown criterion"),
    "unknown criterion field": (
        MINIMAL + "criterion: {name: pacs-t, gama: 2}\n",
        "criterion.gama",
        "unknown",
    ),
    "criterion joint": (
        MINIMAL + "criterion: {name: energy, joints: [1, 9]}\n",
        "criterion.joints",
        "joint 9",
    ),
    "unknown method": (MINIMAL + "method: annealing\n", "method", "unknown method"),
    "PACS param elsewhere": (MINIMAL + "method: {name: grid, ants: 3}\n", "method", "pacs"),
    "unknown profile": (MINIMAL + "profile: linear\n", "profile", "unknown profile"),
    "negative payload": (MINIMAL + "payload: -1\n", "payload", "expected 0 to 100000 kg"),
    "configuration": (MINIMAL + "configuration: sideways\n", "configuration", "front-up"),
    "pose on paper arm": (
        _edit("start: [1.2, 0.8, 0.6]", "start: {position: [1.2, 0.8, 0.6], rpy_deg: [0, 0, 0]}"),
        "moves[0].start",
        "points",
    ),
    "pose misspelt": (
        _edit("goal: [1.4, -0.6, 1.2]", "goal: {position: [1, 2, 3], rpy: [0, 0, 0]}"),
        "goal.rpy",
        "unknown",
    ),
    "duplicate key": (MINIMAL + "robot: ur5e\n", "line", "given twice"),
    "human length": (_edit("human: [0, 0, 0]", "human: [0, 0]"), "human", "expected 3 or 4 numbers"),
    "not a mapping": ("- 1\n- 2\n", "", "expected a mapping"),
    "empty": ("", "", "empty"),
    "no moves": (
        _edit(MINIMAL[MINIMAL.index("moves:") : MINIMAL.index("human")], "moves: []\n"),
        "moves",
        "at least 1",
    ),
    "missing urdf": (_edit("robot: paper-arm", "robot: nowhere.urdf"), "robot", "no such URDF file"),
}


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_broken_files_name_file_and_field(case: str) -> None:
    text, field, message = BROKEN[case]
    with pytest.raises(TaskFileError) as info:
        parse_task_text(text, name="task.yaml")
    err = info.value
    assert str(err).startswith("task.yaml: ")
    assert field in err.where or field in str(err), str(err)
    assert message in err.message, str(err)
    assert "\n" not in str(err)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(TaskFileError, match="no such file"):
        load_task_file(tmp_path / "absent.yaml")
    with pytest.raises(TaskFileError, match="folder"):
        load_task_file(tmp_path)


def test_urdf_robot_path_is_relative_to_the_task_file(tmp_path: Path) -> None:
    from baseplace.cli import main

    cell = tmp_path / "cell"
    cell.mkdir()
    assert main(["export-urdf", "ur5e", "-o", str(cell / "arm.urdf")]) == 0
    text = MINIMAL.replace("robot: paper-arm", "robot: arm.urdf")
    tf = parse_task_text(text, name=str(cell / "task.yaml"), folder=cell)
    assert tf.robot.n_joints == 6 and tf.robot_label == "arm.urdf"
    with pytest.raises(TaskFileError, match="robot.urdf: cannot load arm.urdf: .*tip 'nowhere'"):
        parse_task_text(
            text.replace("robot: arm.urdf", "robot: {urdf: arm.urdf, tip: nowhere}"),
            name="t.yaml",
            folder=cell,
        )


def test_tool_offset_and_per_move_payload() -> None:
    text = """
robot: ur5e
tool: {position: [0, 0, 0.12], rpy_deg: [0, 0, 0]}
payload: 3.0
moves:
  - start: {position: [0.5, -0.3, 0.3], rpy_deg: [180, 0, 0]}
    goal: {position: [0.3, 0.4, 0.4], rpy_deg: [180, 0, 90]}
    duration: 1.5
  - start: {position: [0.3, 0.4, 0.4], rpy_deg: [180, 0, 90]}
    goal: {position: [0.5, -0.3, 0.3], rpy_deg: [180, 0, 0]}
    duration: 1.5
    payload: 0
search: {x: 0, y: 0, z: 0}
"""
    tf = parse_task_text(text, name="cell.yaml")
    np.testing.assert_allclose(
        tf.robot.chain.tool_translation, load_robot("ur5e").chain.tool_translation + [0, 0, 0.12]
    )
    assert tf.task.moves[0].payload_kg is None and tf.task.moves[1].payload_kg == 0.0
    paper = """
robot: paper-arm
tool: {position: [0, 0, 0.1]}
moves: [{start: [1, 0, 1], goal: [1, 0.2, 1], duration: 1}]
search: {x: 0, y: 0, z: 0}
"""
    with pytest.raises(TaskFileError, match=r"cell.yaml: tool: paper-arm places its wrist centre"):
        parse_task_text(paper, name="cell.yaml")
    with pytest.raises(TaskFileError, match=r"moves\[1\]\.payload"):
        parse_task_text(text.replace("payload: 0", "payload: -2"), name="cell.yaml")
