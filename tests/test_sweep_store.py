"""Sweeps streamed to disk: stopped at any moment (an exception, SIGTERM, SIGKILL) and run again,
they resume and end with the maps of an uninterrupted run; another problem's folder is refused."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import MINIMAL_TASK

import baseplace as bp
from baseplace import study
from baseplace.cli import main
from baseplace.search import SearchSpace
from baseplace.study.store import ARRAYS

ARM = bp.load_robot("paper-arm")
TASK = bp.Task((bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),))
# 201 x 101 bases: a step of 16,384 (8 chunks of 2,048) and a tail
PROBLEM = bp.PlacementProblem(
    ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.01:1", "y": "-1:0.02:1", "z": 0})
)


def assert_same_maps(a: study.CostMaps, b: study.CostMaps) -> None:
    for name in ARRAYS:
        np.testing.assert_array_equal(
            np.asarray(getattr(a, name)), np.asarray(getattr(b, name)), err_msg=name
        )


def test_a_stored_sweep_equals_one_in_memory(tmp_path: Path) -> None:
    assert_same_maps(study.cost_maps(PROBLEM, store=tmp_path / "sweep"), study.cost_maps(PROBLEM))
    assert (tmp_path / "sweep" / "manifest.json").is_file()


def test_a_stopped_sweep_resumes_where_it_stopped(tmp_path: Path) -> None:
    steps: list[int] = []

    def stop_after_the_first_step(done: int, total: int, note: str) -> None:
        steps.append(done)
        if len(steps) == 4:  # one step of 4 configurations
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        study.cost_maps(PROBLEM, progress=stop_after_the_first_step, store=tmp_path / "sweep")
    notes: list[str] = []
    resumed = study.cost_maps(PROBLEM, progress=lambda d, t, n: notes.append(n), store=tmp_path / "sweep")
    assert notes.count("bases evaluated (resumed)") == 0  # the first step was not finished: redone
    assert_same_maps(resumed, study.cost_maps(PROBLEM))


def test_a_sweep_with_finished_steps_skips_them(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # one step per pass over the threads (not READ_AHEAD_STEPS), so that the stop below lands in
    # the second pass, after the first is on disk
    monkeypatch.setattr(sys.modules["baseplace.study.cost_maps"], "READ_AHEAD_STEPS", 1)
    calls: list[str] = []

    def stop_in_the_second_step(done: int, total: int, note: str) -> None:
        calls.append(note)
        if len(calls) == 6:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        study.cost_maps(PROBLEM, progress=stop_in_the_second_step, store=tmp_path / "sweep")
    notes: list[str] = []
    resumed = study.cost_maps(PROBLEM, progress=lambda d, t, n: notes.append(n), store=tmp_path / "sweep")
    assert notes.count("bases evaluated (resumed)") == 1
    assert_same_maps(resumed, study.cost_maps(PROBLEM))


def test_a_stopped_exhaustive_search_resumes_with_the_result_in_memory(tmp_path: Path) -> None:
    def stop_after_the_first_step(done: int, total: int, note: str) -> None:
        raise KeyboardInterrupt

    criterion = bp.Criterion("pacs-t", gamma=2.0)
    with pytest.raises(KeyboardInterrupt):
        study.run_method(PROBLEM, "grid", criterion, progress=stop_after_the_first_step, store=tmp_path / "s")
    done = np.load(tmp_path / "s" / "done.npy")
    assert done.tolist() == [True, False]  # two steps: the first one is on disk
    resumed_run = study.run_method(PROBLEM, "grid", criterion, store=tmp_path / "s")
    whole_run = study.run_method(PROBLEM, "grid", criterion)
    resumed, whole = resumed_run.result, whole_run.result
    np.testing.assert_array_equal(resumed.history, whole.history)
    np.testing.assert_array_equal(resumed_run.best_path, whole_run.best_path)
    np.testing.assert_array_equal(resumed.best_indices, whole.best_indices)
    assert resumed.best_cost == whole.best_cost and np.isfinite(whole.best_cost)
    assert resumed.evaluations == whole.evaluations == PROBLEM.space.size
    assert resumed.cost_map is not None and whole.cost_map is not None
    np.testing.assert_array_equal(resumed.cost_map, whole.cost_map)


@pytest.mark.parametrize("command", [["solve", "--method", "grid"], ["compare"]])
def test_solve_and_compare_stream_their_sweep_and_clean_up(tmp_path: Path, command: list[str]) -> None:
    task = tmp_path / "task.yaml"
    task.write_text(MINIMAL_TASK)
    assert main([command[0], str(task), *command[1:], "--quiet", "--out", str(tmp_path / "out")]) == 0
    left = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert not [name for name in left if name.endswith((".sweep", ".tmp"))], left
    assert f"{command[0]}.json" in left


def test_another_problems_folder_is_refused(tmp_path: Path) -> None:
    study.cost_maps(PROBLEM, store=tmp_path / "sweep")
    before = {p.name: p.read_bytes() for p in (tmp_path / "sweep").iterdir()}
    other = bp.PlacementProblem(ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.5:1", "y": 0, "z": 0}))
    with pytest.raises(study.InputError, match="holds a sweep of another problem"):
        study.cost_maps(other, store=tmp_path / "sweep")
    assert {p.name: p.read_bytes() for p in (tmp_path / "sweep").iterdir()} == before


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_map_killed_and_run_again_gives_the_uninterrupted_map(tmp_path: Path, sig: int) -> None:
    task = tmp_path / "task.yaml"
    # 201 x 601 bases: eight steps in two passes of four (a pass marks its steps done together,
    # so a map of one pass would be complete by the first mark)
    task.write_text(MINIMAL_TASK.replace('y: "-1:0.01:1"', 'y: "-1.5:0.005:1.5"'))
    command = [sys.executable, "-m", "baseplace.cli", "map", str(task), "--quiet"]
    whole = subprocess.run([*command, "--out", str(tmp_path / "whole")], capture_output=True, timeout=300)
    assert whole.returncode == 0, whole.stderr
    out = tmp_path / "killed"
    run = subprocess.Popen([*command, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    done = out / "map.sweep" / "done.npy"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and run.poll() is None:
        marks = np.load(done, mmap_mode="r") if done.exists() else np.zeros(1, dtype=bool)
        if marks.any():
            assert not marks.all(), "the first pass ended the sweep: the test needs a larger map"
            os.kill(run.pid, sig)
            break
        time.sleep(0.02)
    run.wait(timeout=60)
    assert run.returncode != 0, "the run ended before it could be stopped"
    assert not (out / "map.npz").exists()
    again = subprocess.run([*command, "--out", str(out)], capture_output=True, timeout=300)
    assert again.returncode == 0, again.stderr
    a, b = np.load(tmp_path / "whole" / "map.npz"), np.load(out / "map.npz")
    assert a.files == b.files
    for name in a.files:
        np.testing.assert_array_equal(b[name], a[name], err_msg=name)
    assert not (out / "map.sweep").exists()
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_a_grid_too_large_is_refused_with_its_expected_time(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    task = tmp_path / "task.yaml"
    task.write_text(MINIMAL_TASK)
    assert main(["map", str(task), "--max-grid", "1000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "40,401 bases" in err[0] and "us per base measured here that is about" in err[0]


def test_a_long_cycle_takes_fewer_steps_per_pass() -> None:
    """A pass of the cost maps holds its results in memory (three arrays per move), so a cycle of
    many moves is evaluated a step at a time, a short one several steps at a time."""
    from baseplace.study.cost_maps import PASS_BYTES, _steps_per_pass
    from baseplace.study.remote import READ_AHEAD_STEPS, sweep_chunk

    a, b = [1.2, 0.8, 0.6], [1.4, -0.6, 1.2]
    long_task = bp.Task(tuple(bp.Move(a, b) if m % 2 == 0 else bp.Move(b, a) for m in range(300)))
    long_problem = bp.PlacementProblem(ARM, long_task, PROBLEM.space)
    step = sweep_chunk(ARM, TASK)
    assert _steps_per_pass(PROBLEM, step) == READ_AHEAD_STEPS
    assert _steps_per_pass(long_problem, step) == 1
    # what a pass of the long cycle holds: one step's arrays already pass the bound
    assert step * 8 * ARM.n_joints * 3 * len(long_task.moves) > PASS_BYTES
