"""Each batch kernel compiled serial and parallel keeps two entries in numba's on-disk cache, and
chunks of bases spread over threads give the bits of one thread.

Numba files a cached function under its Python name, not its ``parallel`` flag: when both copies
shared one name, whichever compiled first was loaded for both, and the "parallel" RNEA, criteria
and fused kernels ran on one thread after the first run.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import baseplace as bp
from baseplace import evaluate, study
from baseplace.io.taskfile import load_task_file
from baseplace.kernels import compiled, cycle, dynamics, ik_levenberg, ik_spherical, ik_ur, quadrature
from baseplace.model.ik_numeric import NumericIK

PAIRS = [
    (dynamics._rnea_serial, dynamics._rnea_parallel),
    (quadrature._move_criteria_serial, quadrature._move_criteria_parallel),
    (cycle._cycle_serial, cycle._cycle_parallel),
    (ik_levenberg._refine_serial, ik_levenberg._refine_parallel),
    (ik_ur._ur_ik_serial, ik_ur._ur_ik_parallel),
    (ik_spherical._puma_ik_serial, ik_spherical._puma_ik_parallel),
]

# inverse dynamics of a few samples (the serial kernel) or of many (the parallel one), then
# whether numba's threading layer was started
SCRIPT = """
import sys, numba, numpy as np
import baseplace as bp
robot = bp.load_robot("paper-arm")
samples = int(sys.argv[1])
robot.inverse_dynamics(np.zeros((samples, 6)), np.zeros((samples, 6)), np.zeros((samples, 6)))
try:
    numba.threading_layer()
    print("threads")
except ValueError:
    print("no threads")
"""


@pytest.mark.parametrize(("serial", "parallel"), PAIRS)
def test_serial_and_parallel_are_distinct_compiled_functions(serial: object, parallel: object) -> None:
    assert serial.py_func.__qualname__ != parallel.py_func.__qualname__  # type: ignore[attr-defined]
    assert serial.targetoptions.get("parallel", False) is False  # type: ignore[attr-defined]
    assert parallel.targetoptions["parallel"] is True  # type: ignore[attr-defined]


def test_a_cached_serial_kernel_does_not_stand_in_for_the_parallel_one(tmp_path: Path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_NUM_THREADS": "2"}

    def run(samples: int) -> str:
        done = subprocess.run(
            [sys.executable, "-c", SCRIPT, str(samples)], env=env, capture_output=True, text=True, check=True
        )
        return done.stdout.strip()

    assert run(10) == "no threads"  # compiles and caches the serial kernel only
    assert run(dynamics.PARALLEL_SAMPLES) == "threads"  # must compile its own, not load the serial one
    assert run(dynamics.PARALLEL_SAMPLES) == "threads"  # and load its own from the cache


def _count_parallel_calls(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Wrap every parallel copy of a kernel in baseplace: the names of those called, in order."""
    called: list[str] = []
    for name, module in list(sys.modules.items()):
        if not name.startswith("baseplace.kernels."):
            continue
        for attribute, value in list(vars(module).items()):
            if attribute.endswith("_parallel") and hasattr(value, "py_func"):

                def counted(*args: object, _kernel: object = value, _name: str = attribute) -> object:
                    called.append(_name)
                    return _kernel(*args)  # type: ignore[operator]

                monkeypatch.setattr(module, attribute, counted)
    return called


@pytest.mark.parametrize("example", ["example3.yaml", "ur5e_palletizing.yaml", "example1.yaml"])
def test_a_search_of_small_steps_wakes_no_threads_and_a_sweep_does(
    monkeypatch: pytest.MonkeyPatch, example: str
) -> None:
    # woken for a step of a few bases, the threads would cost more than they save and spin on
    problem = load_task_file(Path(bp.__file__).parent / "examples" / example).problem
    monkeypatch.setattr(compiled, "thread_count", lambda: 2)
    called = _count_parallel_calls(monkeypatch)
    study.run_method(problem, "pacs", seed=0, budget=60)  # steps of the paper's 5 ants
    assert called == []
    problem.evaluate(study.sample_bases(problem.space, 3000))  # the last chunk takes both threads
    assert "_cycle_parallel" in called


def test_map_on_threads_keeps_the_order_of_its_items(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compiled, "thread_count", lambda: 3)
    assert compiled.map_on_threads(lambda x: x * x, list(range(50))) == [x * x for x in range(50)]


def test_map_on_threads_inside_a_worker_runs_there(monkeypatch: pytest.MonkeyPatch) -> None:
    # a worker waiting for items queued behind itself would wait for ever once every worker did
    monkeypatch.setattr(compiled, "thread_count", lambda: 2)

    def inner(x: int) -> list[int]:
        return compiled.map_on_threads(lambda y: x * y, [1, 2, 3])

    assert compiled.map_on_threads(inner, [1, 2, 3, 4]) == [[x, 2 * x, 3 * x] for x in [1, 2, 3, 4]]


@pytest.mark.parametrize("ik", ["closed form", "numeric"])
def test_chunks_on_threads_give_the_bits_of_one_thread(monkeypatch: pytest.MonkeyPatch, ik: str) -> None:
    ur = bp.load_robot("ur5e")
    robot = (
        ur
        if ik == "closed form"
        else bp.RobotModel(
            name="n",
            chain=ur.chain,
            position_limits=ur.position_limits,
            ik=NumericIK.for_chain(ur.chain, ur.position_limits),
        )
    )
    task = bp.Task(
        (
            bp.Move([0.5, 0.2, 0.3], [0.3, -0.4, 0.5], duration_s=1.5),
            bp.Move([0.3, -0.4, 0.5], [0.5, 0.2, 0.3]),
        ),
        payload_kg=2.0,
    )
    rng = np.random.default_rng(3)
    count = 900 if ik == "closed form" else 120
    bases = np.column_stack([rng.uniform(-0.4, 0.4, (count, 2)), np.zeros(count), rng.uniform(-3, 3, count)])
    monkeypatch.setattr(compiled, "thread_count", lambda: 1)
    alone = evaluate.evaluate(robot, task, bases, chunk_size=count // 7)
    monkeypatch.setattr(compiled, "thread_count", lambda: 2)
    inside: list[bool] = []
    chunk = evaluate._Setup.chunk

    def watched(self: evaluate._Setup, bases: np.ndarray) -> dict[str, np.ndarray]:
        inside.append(compiled.spread(10**9, 1))  # would a kernel here go parallel?
        return chunk(self, bases)

    monkeypatch.setattr(evaluate._Setup, "chunk", watched)
    threaded = evaluate.evaluate(robot, task, bases, chunk_size=count // 7)
    # 8 chunks, each on a worker, serial inside but for the last (once no chunk is left to start,
    # its kernels may take the threads the other worker leaves idle): both copies' bits agree
    assert len(inside) == 8 and not any(inside[:5]) and 1 <= sum(inside) <= 2
    assert alone.feasible.any() and not alone.feasible.all()
    for f in fields(alone):
        a, b = getattr(alone, f.name), getattr(threaded, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)


def test_a_forked_child_starts_its_own_threads() -> None:
    if not hasattr(os, "fork"):
        pytest.fail("this test needs os.fork (POSIX)")
    compiled.thread_count()
    import unittest.mock

    with unittest.mock.patch.object(compiled, "thread_count", lambda: 2):
        assert compiled.map_on_threads(lambda x: x + 1, [1, 2, 3]) == [2, 3, 4]  # the parent's pool
        pid = os.fork()
        if pid == 0:  # the child: the parent's pool threads do not exist here
            signal.alarm(30)  # a pool of the parent's dead threads would hang: end the child then
            try:
                ok = compiled.map_on_threads(lambda x: x * 2, [1, 2, 3]) == [2, 4, 6]
            finally:
                os._exit(0 if ok else 1)
        _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0


def test_a_forked_child_of_a_process_with_threads_runs_its_kernels_serially() -> None:
    if not hasattr(os, "fork"):
        pytest.fail("this test needs os.fork (POSIX)")
    robot = bp.load_robot("paper-arm")
    samples = np.zeros((dynamics.PARALLEL_SAMPLES, 6))
    robot.inverse_dynamics(samples, samples, samples)  # numba's threads started here
    task = bp.Task((bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),))
    bases = np.column_stack([np.linspace(-0.5, 0.5, 5000), np.zeros(5000), np.zeros(5000)])
    pid = os.fork()
    if pid == 0:  # GNU OpenMP started again here would end the child with status 1
        signal.alarm(60)
        try:
            ok = compiled.spread(10**9, 1) is False
            ok = ok and bool(np.isfinite(evaluate.evaluate(robot, task, bases).cost).any())
        finally:
            os._exit(0 if ok else 3)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
