"""``--dask``: the exhaustive passes on a Dask cluster give what one process gives, and a
scheduler that cannot be reached is a one-line error."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from dask.distributed import Client, LocalCluster
from helpers import COARSE_TASK

from baseplace import study
from baseplace.cli import main
from baseplace.distributed import TASK_CHUNKS, evaluate_on_dask
from baseplace.evaluate import chunk_bases, evaluate, make_objective
from baseplace.io.taskfile import load_task_file
from baseplace.search import run_search
from baseplace.study import ReadAhead, Remote, sweep_chunk

COARSE = COARSE_TASK
UNREACHABLE = "tcp://127.0.0.1:1"  # loopback, a port nothing listens on


@pytest.fixture
def coarse(tmp_path: Path) -> Path:
    """Example 3 on a 0.1 m grid: 21 x 21 = 441 bases."""
    path = tmp_path / "coarse.yaml"
    path.write_text(COARSE)
    return path


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    """The address of a two-worker cluster of real processes (what ``--dask tcp://...`` meets)."""
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        yield cluster.scheduler_address


def run_json(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, Any]:
    status = main([*args, "--json", "--quiet"])
    out, err = capsys.readouterr()
    assert status == 0, err
    document: dict[str, Any] = json.loads(out)
    return document


def without(document: Any, *keys: str) -> Any:
    """The document without the given keys anywhere (wall times, file names)."""
    if isinstance(document, dict):
        return {k: without(v, *keys) for k, v in document.items() if k not in keys}
    if isinstance(document, list):
        return [without(v, *keys) for v in document]
    return document


def test_map_on_a_local_cluster_equals_the_local_map(
    coarse: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    here = run_json(capsys, "map", str(coarse), "--out", str(tmp_path / "here"))
    there = run_json(capsys, "map", str(coarse), "--out", str(tmp_path / "there"), "--dask", "local")
    assert without(there, "wall_s", "files") == without(here, "wall_s", "files")
    a, b = np.load(tmp_path / "here" / "map.npz"), np.load(tmp_path / "there" / "map.npz")
    assert a.files == b.files
    for name in a.files:
        np.testing.assert_array_equal(b[name], a[name], err_msg=name)


def test_report_on_a_scheduler_equals_the_local_report(
    coarse: Path, scheduler: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for where, extra in (("here", []), ("there", ["--dask", scheduler])):
        run_json(capsys, "report", str(coarse), "--budget", "50", "--out", str(tmp_path / where), *extra)
    here, there = (json.loads((tmp_path / w / "report.json").read_text()) for w in ("here", "there"))
    # auto's "why" quotes the rate it measured: a timing, as wall_s is
    assert without(there, "wall_s", "why", "file") == without(here, "wall_s", "why", "file")
    assert here["cost_map"] is not None


def test_grid_search_and_compare_on_a_scheduler_equal_the_local_run(
    coarse: Path, scheduler: str, capsys: pytest.CaptureFixture[str]
) -> None:
    here = run_json(capsys, "solve", str(coarse), "--method", "grid")
    there = run_json(capsys, "solve", str(coarse), "--method", "grid", "--dask", scheduler)
    # the same search: best base and cost, history per chunk, both evaluations
    assert without(there, "wall_s") == without(here, "wall_s")
    here = run_json(capsys, "compare", str(coarse), "--budget", "50")
    there = run_json(capsys, "compare", str(coarse), "--budget", "50", "--dask", scheduler)
    # auto's "why" quotes the rate it measured: a timing, as wall_s is
    assert without(there, "wall_s", "why") == without(here, "wall_s", "why")
    assert any(r["strategy"].startswith("Optimum") for r in there["rows"])


def test_repeated_sweeps_on_one_client(scheduler: str, coarse: Path) -> None:
    # every call scatters the same robot: a later call must not lose it when an earlier one's
    # copy is released
    tf = load_task_file(coarse)
    bases = tf.space.bases(tf.space.unravel(np.arange(0, tf.space.size, 7)))
    expected = evaluate(tf.robot, tf.task, bases, tf.criterion).cost
    with Client(scheduler) as client:
        for _ in range(4):
            ev = evaluate_on_dask(tf.robot, tf.task, bases, tf.criterion, client=client, chunk_size=16)
            np.testing.assert_array_equal(ev.cost, expected)


def test_task_and_round_sizes_keep_the_evaluators_chunks(coarse: Path) -> None:
    problem = load_task_file(coarse).problem
    robot, task = problem.robot, problem.task
    unit = chunk_bases(robot, task)
    for task_chunks, threads in [(1, 1), (3, 2), (TASK_CHUNKS, 7), (TASK_CHUNKS, 64)]:
        remote = Remote(client=None, address="", threads=threads, task_chunks=task_chunks)
        task_size, block = remote.task_size(robot, task), remote.block(robot, task)
        assert task_size == task_chunks * unit
        assert block % task_size == 0 and block % sweep_chunk(robot, task) == 0
        assert block >= task_size * threads
    assert TASK_CHUNKS * unit >= 20_000  # a Dask task is worth its scheduling


def test_multi_round_passes_equal_the_local_ones(scheduler: str, tmp_path: Path) -> None:
    # 20,301 bases in rounds of 16,384, tasks of 2,048: the absolute work, whose last bit depends
    # on the evaluator's chunk, must come out as in one process
    path = tmp_path / "fine.yaml"
    path.write_text(COARSE.replace("0.1:1", "0.01:1", 1).replace("0.1:1", "0.02:1"))
    problem = load_task_file(path).problem
    with Client(scheduler) as client:
        remote = Remote(client=client, address=scheduler, threads=1, task_chunks=1)
        assert problem.space.size > remote.block(problem.robot, problem.task)
        here, there = study.cost_maps(problem), study.cost_maps(problem, remote=remote)
        for name in ("feasible", "reason", "index_ed", "energy_j", "absolute_work_j", "critic_torque_nm"):
            np.testing.assert_array_equal(getattr(there, name), getattr(here, name), err_msg=name)
        a = study.run_method(problem, "grid")
        b = study.run_method(problem, "grid", remote=remote)
    np.testing.assert_array_equal(b.result.cost_map, a.result.cost_map)
    np.testing.assert_array_equal(b.result.history, a.result.history)
    np.testing.assert_array_equal(b.result.best_base, a.result.best_base)


def test_read_ahead_keeps_the_exhaustive_search_unchanged(coarse: Path) -> None:
    tf = load_task_file(coarse)
    inner = make_objective(tf.robot, tf.task, tf.criterion)
    calls: list[int] = []

    def counted(bases: np.ndarray) -> np.ndarray:
        calls.append(len(bases))
        return inner(bases)

    plain = run_search("grid", inner, tf.space, budget=None, chunk=16)
    ahead = run_search("grid", ReadAhead(counted, tf.space, block=50), tf.space, budget=None, chunk=16)
    np.testing.assert_array_equal(ahead.cost_map, plain.cost_map)
    np.testing.assert_array_equal(ahead.history, plain.history)
    np.testing.assert_array_equal(ahead.best_base, plain.best_base)
    assert sum(calls) == tf.space.size  # every base once, in blocks of about 50
    assert len(calls) <= -(-tf.space.size // 50) + 1


def test_read_ahead_from_a_resumed_step_reads_ahead_from_there(coarse: Path) -> None:
    tf = load_task_file(coarse)
    inner = make_objective(tf.robot, tf.task, tf.criterion)
    calls: list[int] = []

    def counted(bases: np.ndarray) -> np.ndarray:
        calls.append(len(bases))
        return inner(bases)

    start = 48  # the steps before it are on disk: the search asks from here on
    ahead = ReadAhead(counted, tf.space, block=50, start=start)
    every = tf.space.bases(tf.space.unravel(np.arange(tf.space.size)))
    got = np.concatenate([ahead(every[i : i + 16]) for i in range(start, tf.space.size, 16)])
    np.testing.assert_array_equal(got, inner(every[start:]))
    assert sum(calls) == tf.space.size - start  # every base asked for once, none before start
    assert len(calls) <= -(-(tf.space.size - start) // 50) + 1


def test_unreachable_scheduler_is_a_one_line_error(coarse: Path) -> None:
    t0 = time.perf_counter()
    # --quiet: a loaded machine can make the reachability check take over a second, and print
    # its progress; the error itself must still be one line
    command = ["solve", str(coarse), "--method", "grid", "--dask", UNREACHABLE, "--quiet"]
    done = subprocess.run(
        [sys.executable, "-m", "baseplace.cli", *command],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert time.perf_counter() - t0 < 20
    assert done.stdout == ""
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"baseplace: error: --dask: cannot reach {UNREACHABLE}: ")


def test_dask_needs_an_exhaustive_search(coarse: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", str(coarse), "--method", "pacs", "--dask", UNREACHABLE]) == 2
    assert "--dask: only the exhaustive search runs on Dask" in capsys.readouterr().err
    assert main(["map", str(coarse), "--dask", "no-port-here"]) == 2
    assert "is not a scheduler address" in capsys.readouterr().err
