"""The shipped examples for the real arms (UR5e palletizing, UR10e machine tending, Puma 560
pick-and-place): they load, their packaged copies match, the designer's base can do the task, a
coarse search beats it, and the arms' rated speeds and torques make bases infeasible with the joint
named. In-process ``main(argv)`` calls (no interpreter start-up) keep the file to a few seconds."""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from baseplace.cli import main
from baseplace.evaluate import evaluate
from baseplace.io.taskfile import load_task_file, parse_task_text

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
REAL = {
    "ur5e_palletizing.yaml": "ur5e",
    "ur10e_machine_tending.yaml": "ur10e",
    "puma560_pick_place.yaml": "puma560",
}


def run_json(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    status = main([*args, "--json", "--quiet"])
    out, err = capsys.readouterr()
    assert status == 0, err
    return json.loads(out)


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_example_loads_and_is_packaged(name: str) -> None:
    tf = load_task_file(EXAMPLES / name)
    assert tf.robot.name == REAL[name] and tf.human_given
    assert all(m.is_pose for m in tf.task.moves), "the tool's orientation is part of a real cell"
    assert tf.task.payload_kg > 0
    assert tf.criterion.kind == "energy" and tf.criterion.energy == "absolute"
    assert tf.space.dims == 4 and tf.space.size <= 8000, "the exhaustive search must stay quick"
    packaged = resources.files("baseplace").joinpath("examples", name).read_text(encoding="utf-8")
    assert packaged == (EXAMPLES / name).read_text(encoding="utf-8"), "src/baseplace/examples is out of date"


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_example_human_base_is_feasible(name: str) -> None:
    tf = load_task_file(EXAMPLES / name)
    ev = evaluate(tf.robot, tf.task, tf.human_base()[None], tf.criterion)
    assert ev.feasible[0], ev.reason_text(0, tf.robot.joint_names)
    assert math.isfinite(ev.cost[0]) and ev.cost[0] > 0


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_example_coarse_search_beats_the_human_base(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = run_json(capsys, "solve", str(EXAMPLES / name), "--method", "random", "--budget", "30")
    assert doc["method"] == "random" and doc["evaluations"] <= 30
    assert math.isfinite(doc["best_cost"]) and doc["best"]["feasible"] is True
    assert doc["human"]["feasible"] is True
    assert doc["best_cost"] <= doc["human"]["cost"]


def test_ur5e_rated_speed_makes_a_base_on_the_pick_place_line_infeasible(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # 6 cm from the human base, towards the line from the pick to the pallet: the transfer move
    # turns the shoulder by nearly 180 deg in 1.4 s, more than the UR5e's 180 deg/s. The same at
    # every base yaw: joint 1 (+-360 deg) moves the short way, so the yaw changes nothing physical.
    path = str(EXAMPLES / "ur5e_palletizing.yaml")
    for yaw in ("0", "90"):
        doc = run_json(capsys, "evaluate", path, "--base", "0.06", "0", "0.5", yaw)
        assert doc["feasible"] is False
        assert doc["reason"].startswith("shoulder_pan would need") and "rated speed" in doc["reason"]
        assert doc["cost"] is None  # +inf: no cost for a base that cannot do the task
    human = run_json(capsys, "evaluate", path, "--base", "0", "0", "0.5", "0")
    assert human["feasible"] is True and human["reason"] == "feasible"


def test_ur10e_rated_torque_binds_above_its_rated_payload() -> None:
    # The tending cell carries 10 kg (8 kg part, 2 kg gripper) on its loaded moves and 2 kg on the
    # empty ones; only the task's (loaded) payload is changed here. At the UR10e's rated 12.5 kg the
    # designer's base still works; at 20 kg a joint's torque rating is exceeded.
    text = (EXAMPLES / "ur10e_machine_tending.yaml").read_text(encoding="utf-8")
    assert "payload: 10.0" in text
    reasons = {}
    for payload in (12.5, 20.0):
        tf = parse_task_text(text.replace("payload: 10.0", f"payload: {payload}"), name="tending.yaml")
        ev = evaluate(tf.robot, tf.task, tf.human_base()[None], tf.criterion)
        reasons[payload] = (bool(ev.feasible[0]), ev.reason_text(0, tf.robot.joint_names))
        if ev.feasible[0]:
            assert np.all(ev.peak_torque_nm[0] <= tf.robot.torque_limits)
    assert reasons[12.5] == (True, "feasible")
    assert reasons[20.0][0] is False
    assert "would need" in reasons[20.0][1] and "rated torque" in reasons[20.0][1]
