"""Every command with robots from URDF files: a numeric one (the so100 of example-robot-data) and
one whose closed form is recognised (the ur5e exported and loaded back), as a user runs them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from helpers import example_robot_data

import baseplace as bp
from baseplace.cli import main
from baseplace.io.urdf import load_urdf, matrix_to_rpy, save_urdf


@pytest.fixture
def so100_task(tmp_path: Path) -> Path:
    """A two-move cycle between two poses the so100 reaches (from its own joint positions), over a
    small grid of bases around its own."""
    urdf = tmp_path / "so100.urdf"
    shutil.copy(example_robot_data("so_arm_description/urdf/so100.urdf"), urdf)
    robot = load_urdf(urdf)
    a, b = robot.forward_kinematics(
        np.array([[0.3, 1.2, -1.0, 0.6, 0.2, 0.5], [-0.2, 1.4, -1.2, 0.8, 0.4, 0.7]])
    ).tool

    def pose(t: np.ndarray) -> str:
        rpy = ", ".join(f"{v:.12g}" for v in np.degrees(matrix_to_rpy(t[:3, :3])))
        xyz = ", ".join(f"{v:.12g}" for v in t[:3, 3])
        return f"{{position: [{xyz}], rpy_deg: [{rpy}]}}"

    task = tmp_path / "task.yaml"
    task.write_text(
        "robot: {urdf: so100.urdf}\n"
        "moves:\n"
        f"  - {{start: {pose(a)}, goal: {pose(b)}, duration: 3.0}}\n"
        f"  - {{start: {pose(b)}, goal: {pose(a)}, duration: 3.0}}\n"
        "payload: 0.05\n"
        "human: [0, 0, 0]\n"
        'search: {x: "-0.004:0.002:0.004", y: "-0.004:0.002:0.004", z: 0}\n'
    )
    return task


@pytest.mark.parametrize("command", ["evaluate", "solve", "map", "compare", "report"])
def test_every_command_runs_with_a_numeric_urdf_robot(
    so100_task: Path, command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = ["--base", "0", "0", "0"] if command == "evaluate" else []
    out = so100_task.parent / "out"
    status = main([command, str(so100_task), *extra, "--quiet", "--json", "--out", str(out)])
    stdout, err = capsys.readouterr()
    assert status == 0, err
    document = json.loads(stdout)
    assert document["files"]
    assert not [p for p in out.iterdir() if p.name.endswith((".sweep", ".tmp"))]


def test_a_configuration_label_continues_along_the_cycle(so100_task: Path) -> None:
    robot = load_urdf(so100_task.parent / "so100.urdf")
    labels = robot.ik.labels
    assert labels[:2] == ("front-up-noflip", "front-up-flip")
    rng = np.random.default_rng(2)
    low, high = robot.position_limits.T
    q = rng.uniform(low, high, size=(2, 20, robot.n_joints))
    first, second = robot.forward_kinematics(q).tool
    every_first = robot.inverse_kinematics(first)
    every_second = robot.inverse_kinematics(second, near=every_first.q)
    for k, label in enumerate(labels):
        # one configuration, continued from its own previous solution: the same as all of them
        one_first = robot.inverse_kinematics(first, label)
        one = robot.inverse_kinematics(second, label, near=one_first.q)
        assert one.q.shape == (20, 1, robot.n_joints) and one.labels == (label,)
        np.testing.assert_array_equal(one.reason[:, 0], every_second.reason[:, k])
        np.testing.assert_array_equal(one.q[:, 0], every_second.q[:, k])


def test_a_recognised_urdf_gives_the_builtins_results(tmp_path: Path) -> None:
    builtin = bp.load_robot("ur5e")
    save_urdf(builtin, tmp_path / "ur5e.urdf")
    text = Path(__file__).parents[1].joinpath("examples", "ur5e_palletizing.yaml").read_text()
    task = tmp_path / "task.yaml"
    task.write_text(text.replace("robot: ur5e", "robot: {urdf: ur5e.urdf}"))
    from baseplace.io.taskfile import load_task_file

    problem = load_task_file(task).problem
    original = load_task_file(Path(__file__).parents[1] / "examples" / "ur5e_palletizing.yaml").problem
    bases = problem.space.bases(problem.space.unravel(np.arange(0, problem.space.size, 7)))
    a, b = problem.evaluate(bases), original.evaluate(bases)
    np.testing.assert_array_equal(a.feasible, b.feasible)
    np.testing.assert_allclose(a.cost[a.feasible], b.cost[b.feasible], rtol=1e-9)
    assert [a.labels[c] for c in a.configuration] == [b.labels[c] for c in b.configuration]
