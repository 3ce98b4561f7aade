"""Hostile input, one minimal reproduction per class of failure found by a hostile user: each must
give exit status 2 and one error line (or, where the input is right, exit 0), no traceback, no
hang, no memory blow-up. The fuzz suite (test_fuzz.py) covers what these examples do not."""

from __future__ import annotations

import json
import os
import re
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import MINIMAL_TASK

from baseplace.cli import main
from baseplace.cli.commands.shared import working
from baseplace.evaluate import evaluate
from baseplace.io.taskfile import TaskFileError, parse_task_text
from baseplace.io.urdf import RobotFileError, parse_urdf
from baseplace.model.registry import load_robot
from baseplace.model.task import Criterion, Move, Task

#: The minimal task on a 5 x 5 grid: every command finishes in well under a second.
SMALL = MINIMAL_TASK.replace('"-1:0.01:1"', '"-1:0.5:1"')


def run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, *args: str
) -> tuple[int, str, list[str]]:
    """``baseplace COMMAND task.yaml ARGS`` in-process on ``text``: (status, stdout, stderr lines)."""
    path = tmp_path / "task.yaml"
    path.write_text(text, encoding="utf-8")
    command, *rest = args or ("evaluate", "--base", "0", "0", "0")
    status = main([command, str(path), *rest, "--quiet"])
    out, err = capsys.readouterr()
    return status, out, err.splitlines()


def refused(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, words: str, *args: str) -> str:
    """The one error line for ``text``, checked to hold ``words``."""
    status, _, err = run(tmp_path, capsys, text, *args)
    assert status == 2, err
    assert len(err) == 1, err
    assert err[0].startswith("baseplace: error: ") and words in err[0], err
    return err[0]


# --- 1, 2: YAML keys and nesting -------------------------------------------------------------


@pytest.mark.parametrize("key", ["[1, 2]", "{a: 1}", "1", "yes", "null"])
def test_a_key_must_be_a_name(tmp_path, capsys, key):
    refused(tmp_path, capsys, SMALL + f"{key}: 3\n", "a key must be a name")


def test_deep_nesting_is_refused_without_recursion(tmp_path, capsys):
    text = "robot: " + "[" * 10_000 + "]" * 10_000 + "\n"
    refused(tmp_path, capsys, text, "nest")  # ours (32 levels) or libyaml's own limit


# --- 3, 4, 17: numbers out of range ----------------------------------------------------------

HUGE = "1" + "0" * 400


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("duration: 1.0", f"duration: {HUGE}", "moves[0].duration"),
        ("start: [1.2, 0.8, 0.6]", f"start: [{HUGE}, 0.8, 0.6]", "moves[0].start"),
        ("human: [0, 0, 0]", f"human: [0, 0, 0, {HUGE}]", "human"),
        ('x: "-1:0.5:1"', f"x: {HUGE}", "search.x"),
        ("human: [0, 0, 0]", f"human: [0, 0, 0]\ncriterion: {{name: pacs-t, gamma: {HUGE}}}", "gamma"),
    ],
)
def test_an_integer_too_large_for_a_float_is_refused(tmp_path, capsys, old, new, field):
    line = refused(tmp_path, capsys, SMALL.replace(old, new), field)
    assert len(line) < 300


def test_an_integer_too_large_in_a_pose_or_an_inertia(tmp_path, capsys):
    pose = SMALL.replace("robot: paper-arm", "robot: ur5e").replace(
        "start: [1.2, 0.8, 0.6]", f"start: {{position: [0.3, 0.2, 0.4], rpy_deg: [{HUGE}, 0, 0]}}"
    )
    refused(tmp_path, capsys, pose, "moves[0].start")
    with pytest.raises(TaskFileError, match=r"robot.inertia\[0\].*too large"):
        parse_task_text(_inline_arm(f"[{HUGE}, 1, 1]"))


@pytest.mark.parametrize("duration", ["1.0e+200", "1.0e-300", "1.0e-100", "0.0001", "1.0e+6"])
def test_durations_outside_the_physical_bounds(tmp_path, capsys, duration):
    text = SMALL.replace("duration: 1.0", f"duration: {duration}") + "criterion: peak-torque\n"
    refused(tmp_path, capsys, text, "moves[0].duration: expected 0.001 to 100000 s")


def test_the_api_refuses_the_same_bounds():
    for bad in (1e200, 1e-300, float("nan"), 10**400):
        with pytest.raises(ValueError, match="duration"):
            Move([1, 0, 0], [0, 1, 0], duration_s=bad)
    with pytest.raises(ValueError, match="payload"):
        Task((Move([1, 0, 0], [0, 1, 0]),), payload_kg=1e9)
    with pytest.raises(ValueError, match="gamma"):
        Criterion("pacs-t", gamma=1e300)
    with pytest.raises(ValueError, match="within"):
        Move([1e5, 0, 0], [0, 1, 0])


def test_feasibility_does_not_depend_on_the_criterion():
    robot = load_robot("paper-arm")
    task = Task((Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=0.001),))
    bases = np.array([[x, y, 0.0] for x in (-0.5, 0, 0.5) for y in (-0.5, 0, 0.5)])
    feasible = {
        kind: evaluate(robot, task, bases, Criterion(kind)).feasible
        for kind in ("index-ed", "energy", "pacs-t", "absolute-work", "peak-torque")
    }
    first = feasible["index-ed"]
    assert all(np.array_equal(first, f) for f in feasible.values())


def test_a_reason_never_prints_hundreds_of_digits():
    robot = load_robot("paper-arm")
    from dataclasses import replace

    weak = replace(robot, torque_limits=np.full(6, 1e-6), ik=robot.ik)
    task = Task((Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=0.001),))
    ev = evaluate(weak, task, np.array([[0.0, 0.0, 0.0]]))
    text = ev.reason_text(0)
    assert "times its rated torque" in text and len(text) < 80, text


# --- 5, 6: ranges and the size of the space ----------------------------------------------------


@pytest.mark.parametrize("spec", ["1e999999999", "0:1e-500000:1e500000", "0:1e-999999:1", "0:1e-13:1"])
def test_ranges_with_huge_exponents_are_refused_at_once(tmp_path, capsys, spec):
    start = time.perf_counter()
    refused(tmp_path, capsys, SMALL.replace('x: "-1:0.5:1"', f'x: "{spec}"'), "out of scale")
    assert time.perf_counter() - start < 20  # a hang guard: it used to take 28 s


def test_a_space_larger_than_int64_is_refused(tmp_path, capsys):
    axes = '  x: "0:0.001:65.535"\n  y: "0:0.001:65.535"\n  z: "0:0.001:65.535"\n  yaw: "0:0.001:65.535"\n'
    text = SMALL[: SMALL.index("search:")] + "search:\n" + axes
    refused(tmp_path, capsys, text, "more than 1e+15")


# --- 7: a human base that costs nothing --------------------------------------------------------


def test_solve_when_the_human_base_costs_zero(tmp_path, capsys):
    text = SMALL + "criterion: {name: energy, joints: [4, 5, 6]}\n"
    for command in ("solve", "compare"):
        status, out, err = run(tmp_path, capsys, text, command)
        assert status == 0, err
        assert not err


# --- 8, 9: what the reader reads -------------------------------------------------------------


def test_an_alias_bomb_is_refused_before_it_expands(tmp_path, capsys):
    levels = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for i in range(1, 9):
        levels.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    text = SMALL.replace('x: "-1:0.5:1"', "x: *a8").replace("search:", "\n".join(levels) + "\nsearch:")
    refused(tmp_path, capsys, text, "aliases")


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_a_device_is_not_a_task_file(capsys, device):
    if not os.path.exists(device):
        pytest.fail(f"{device} is missing on this machine")
    assert main(["evaluate", device, "--base", "0", "0", "0"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "not a regular file" in err[0], err


def test_a_fifo_does_not_block(tmp_path, capsys):
    fifo = tmp_path / "task.yaml"
    os.mkfifo(fifo)
    done: list[int] = []
    thread = threading.Thread(
        target=lambda: done.append(main(["evaluate", str(fifo), "--base", "0", "0", "0"]))
    )
    thread.start()
    thread.join(timeout=20)
    assert done == [2], "reading a FIFO blocked"
    assert "not a regular file" in capsys.readouterr().err


def test_a_task_file_larger_than_the_limit(tmp_path, capsys):
    from baseplace.io.reading import MAX_TASK_FILE_BYTES

    refused(tmp_path, capsys, SMALL + "#" * MAX_TASK_FILE_BYTES + "\n", "bytes")


# --- 10, 11: run time bounded by the space, progress on long steps ---------------------------


@pytest.mark.parametrize("method", ["pacs", "pacs-t", "cmaes", "de", "random"])
def test_a_budget_far_above_the_space_spends_only_the_space(tmp_path, capsys, method):
    status, out, err = run(
        tmp_path, capsys, SMALL, "solve", "--method", method, "--budget", "1" + "0" * 29, "--json"
    )
    assert status == 0, err
    assert json.loads(out)["evaluations"] <= 25


def test_max_iterations_far_above_the_space_ends(tmp_path, capsys):
    text = SMALL + "method: {name: pacs, max_iterations: 1000000000}\n"
    status, out, err = run(tmp_path, capsys, text, "solve", "--json")
    assert status == 0, err
    assert json.loads(out)["evaluations"] <= 25


def test_many_moves_equal_the_sum_of_their_parts():
    """Moves that share a kernel call (equal duration and payload) give each move's own work."""
    robot = load_robot("paper-arm")
    a, b, c = [1.2, 0.8, 0.6], [1.4, -0.6, 1.2], [1.0, 0.2, 0.9]
    moves = [Move(a, b, 1.0), Move(b, c, 1.5), Move(c, a, 1.0, payload_kg=2.0), Move(a, b, 1.0)] * 50
    base = np.array([[0.0, 0.0, 0.0]])
    whole = evaluate(robot, Task(tuple(moves)), base, Criterion("energy"))
    label = whole.labels[whole.configuration[0]]
    for m in range(4):
        alone = evaluate(robot, Task((moves[m],), configuration=label), base, Criterion("energy"))
        np.testing.assert_allclose(whole.move_work_j[0, m], alone.move_work_j[0, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(whole.energy_j[0], np.abs(whole.move_work_j[0]).sum(), rtol=1e-12)


def test_a_long_step_shows_progress(capsys):
    class Args:
        quiet = False

    with working(Args(), "reading big.yaml"):  # type: ignore[arg-type]
        time.sleep(1.7)
    err = capsys.readouterr().err
    assert re.search(r"reading big\.yaml \(\d+ s\)", err) and "done in" in err, err


# --- 12, 13: what reaches the terminal -------------------------------------------------------


def test_no_numpy_warning_before_the_error(tmp_path, capsys):
    refused(tmp_path, capsys, SMALL.replace("duration: 1.0", "duration: 1.0e-300"), "duration")


def test_control_characters_from_a_file_are_escaped(tmp_path, capsys):
    line = refused(tmp_path, capsys, SMALL + '"\\e]0;PWNED\\a\\e[2J": 1\n', "unknown field")
    assert "\x1b" not in line and "\x07" not in line
    assert "\\x1b]0;PWNED\\x07" in line


# --- 15: --out before anything is computed ---------------------------------------------------


def test_out_that_is_a_file_is_refused_first(tmp_path, capsys):
    target = tmp_path / "results"
    target.write_text("keep me")
    for out in (str(target), str(target / "inside"), ""):
        line = refused(tmp_path, capsys, SMALL, "--out", "solve", "--out", out)
        assert "--out" in line
    assert target.read_text() == "keep me"


def test_out_is_checked_before_the_computation(tmp_path, capsys, monkeypatch):
    import baseplace.study as study_module

    def never(*args, **kwargs):
        raise AssertionError("the search ran before --out was checked")

    monkeypatch.setattr(study_module, "run_method", never)
    target = tmp_path / "file"
    target.write_text("")
    refused(tmp_path, capsys, SMALL, "is not a folder", "solve", "--out", str(target / "x"))


# --- 16: URDFs ---------------------------------------------------------------------------------

_LINK = (
    '<link name="{0}"><inertial><mass value="{1}"/><inertia ixx="{2}" iyy="{2}" izz="{2}"/></inertial></link>'
)


def _urdf(
    axis: str = "0 0 1", mass: str = "1", moment: str = "0.01", origin: str = "0 0 0.1", extra: str = ""
) -> str:
    return (
        '<robot name="r"><link name="base"/>'
        + _LINK.format("l1", mass, moment)
        + f'<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        f'<origin xyz="{origin}"/><axis xyz="{axis}"/>'
        '<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>' + extra + "</robot>"
    )


def test_thousands_of_fixed_links_do_not_recurse():
    chain = "".join(
        f'<link name="f{i}"/><joint name="fj{i}" type="fixed">'
        f'<parent link="{"l1" if i == 0 else f"f{i - 1}"}"/><child link="f{i}"/></joint>'
        for i in range(3000)
    )
    robot = parse_urdf(_urdf(extra=chain), tip="l1")
    assert robot.n_joints == 1


def test_a_huge_axis_keeps_its_direction():
    robot = parse_urdf(_urdf(axis="1e308 1e308 0"))
    axis = robot.chain.joint_rotation[0] @ np.array([0.0, 0.0, 1.0])  # the joint's z in its parent
    np.testing.assert_allclose(axis, [2**-0.5, 2**-0.5, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "where", "words"),
    [
        ({"mass": "1e308"}, "<mass>", "expected 0 to 100000 kg"),
        ({"moment": "-0.5"}, "<inertia>", "negative"),
        ({"moment": "1e308"}, "<inertia>", "moments up to"),
        ({"origin": "1e308 0 0"}, "<origin>", "beyond"),
    ],
)
def test_urdf_values_beyond_physical_bounds(kwargs, where, words):
    with pytest.raises(RobotFileError, match=rf"{where}.*{words}"):
        parse_urdf(_urdf(**kwargs))


def _inline_arm(inertia: str) -> str:
    return f"""robot:
  convention: modified
  angle_unit: deg
  rows: [[0, 0, 0, 0]]
  mass: [1]
  com: [[0, 0, 0]]
  inertia: [{inertia}]
  critic_joint: 1
moves:
  - start: [1, 0, 0]
    goal: [0, 1, 0]
    duration: 1.0
search: {{x: 0, y: 0, z: 0}}
"""


def test_inline_inertias_must_be_physical():
    with pytest.raises(TaskFileError, match=r"robot.inertia\[0\].*negative"):
        parse_task_text(_inline_arm("[[1, 0, 0], [0, 1, 0], [0, 0, -1]]"))
    with pytest.warns(UserWarning, match="triangle inequality"):
        parse_task_text(_inline_arm("[0.01, 0.01, 1]"))


# --- 18: doubtful values -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("human: [0, 0, 0]", "human: [0, 0, 0]\npayload: true", "payload: expected a number, got true"),
        ("human: [0, 0, 0]", 'human: [0, 0, 0]\npayload: "1e-6"', "write 1.0e-6"),
        ('x: "-1:0.5:1"', "x: [true, false]", "search.x: expected a number, got true"),
        ("human: [0, 0, 0]", "human: [0, 0, 0]\nmethod: {name: pacs, seed: true}", "method.seed"),
        ("human: [0, 0, 0]", 'human: [0, 0, 0]\nmethod: {name: random, budget: "5"}', "method.budget"),
    ],
)
def test_doubtful_values_are_refused(tmp_path, capsys, old, new, words):
    refused(tmp_path, capsys, SMALL.replace(old, new), words)
