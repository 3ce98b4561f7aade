"""The exhaustive sweeps and small calls of baseplace, each beside a Python loop over ``pin.rnea``
on the same number of trajectory samples (measured in the same run, so that the ratio survives a
noisy machine). Prints figures; asserts nothing.

    .venv/bin/python benchmarks/bench_sweep.py [--repeats 3] [--skip-million]

A "sample" is one (base, configuration, quadrature node of a move) at which the dynamics are
evaluated. The Pinocchio yardstick is the time a Python loop of ``pin.rnea`` calls takes per
sample (on the same robot), times the samples of the task: what a plain per-sample loop would
spend on the dynamics alone, without IK, quadrature or configuration choice.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from baseplace import study  # noqa: E402
from baseplace.evaluate import configurations  # noqa: E402
from baseplace.io.taskfile import load_task_file  # noqa: E402
from baseplace.kernels.trajectories import QUADRATURE_NODES, breakpoints  # noqa: E402
from baseplace.model.robot import RobotModel  # noqa: E402


def median_time(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def pin_seconds_per_sample(path: str) -> float:
    """Seconds per ``pin.rnea`` call in a Python loop on the robot of ``examples/path``, measured
    in a process of its own: importing Pinocchio here slows baseplace's threads (by up to 1.3x
    on this machine), which would spoil the figures measured beside it."""
    done = subprocess.run(
        [sys.executable, __file__, "--pin-yardstick", path], capture_output=True, text=True, check=True
    )
    return float(done.stdout)


def _pin_yardstick(robot: RobotModel, n: int = 20_000) -> float:
    import pinocchio as pin

    sys.path.insert(0, str(ROOT / "tests"))
    from helpers import pinocchio_model

    model = pinocchio_model(robot.chain)
    data = model.createData()
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-3, 3, size=(3, n, robot.n_joints))

    def loop() -> None:
        for k in range(n):
            pin.rnea(model, data, q[k], qd[k], qdd[k])

    return median_time(loop, 3) / n


def samples(problem: study.PlacementProblem, bases: int) -> int:
    task = problem.task
    per_move = QUADRATURE_NODES[task.profile] * (len(breakpoints(task.profile)) - 1)
    return bases * len(configurations(problem.robot, task)) * len(task.moves) * per_move


def duration(seconds: float) -> str:
    """Seconds to print, in ms below 0.1 s (a one-base call would print as 0.001 s)."""
    return f"{seconds * 1e3:8.2f} ms" if seconds < 0.1 else f"{seconds:8.3f} s "


def row(name: str, wall_s: float, n_samples: int, pin_s: float, extra: str = "") -> None:
    yardstick = n_samples * pin_s
    print(
        f"{name:38} {duration(wall_s)}  {n_samples:>13,} samples  pin.rnea loop {duration(yardstick)}  "
        f"ratio {yardstick / wall_s:6.1f}x  {extra}"
    )


def sweep(path: str, repeats: int, max_grid: int = 2_000_000) -> None:
    problem = load_task_file(ROOT / "examples" / path).problem
    problem.evaluate(study.sample_bases(problem.space, 5_000))  # compile (cached on disk after a run)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    wall = median_time(lambda: study.run_method(problem, "grid", max_grid=max_grid), repeats)
    grew = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    n = problem.space.size
    pin_s = pin_seconds_per_sample(path)
    extra = f"{wall / n * 1e6:.1f} us/base, peak RSS +{grew:.0f} MB"
    row(f"{path} grid, {n:,} bases", wall, samples(problem, n), pin_s, extra)


def map_memory(path: str, step_m: float, tmp: Path) -> None:
    """``baseplace map`` of ``examples/path`` with its x and y steps refined to ``step_m``, in a
    process of its own: its wall time and peak resident memory, the sweep streamed to disk."""
    text = (ROOT / "examples" / path).read_text(encoding="utf-8")
    task = tmp / path
    task.write_text(text.replace(":0.01:", f":{step_m:g}:"), encoding="utf-8")
    bases = load_task_file(task).problem.space.size
    command = [str(Path(sys.executable).with_name("baseplace")), "map", str(task), "--quiet"]
    command += ["--out", str(tmp / "out"), "--max-grid", str(bases)]
    start = time.perf_counter()
    with open(tmp / "stderr.txt", "w+b") as errors:  # a file, not a pipe: no wait on a full pipe
        child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=errors)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        if child.returncode:
            errors.seek(0)
            raise SystemExit(f"baseplace map failed: {errors.read().decode()}")
    name = f"baseplace map, {path} at {step_m:g} m"
    print(f"{name:38} {wall:9.3f} s  {bases:>13,} bases  peak RSS {usage.ru_maxrss / 1024:.0f} MB")


def _busy_loop(n: int) -> float:
    """A compiled loop of floating-point work that touches no memory: what two cores give when
    nothing is shared but the machine itself."""
    x, total = 1.0, 0.0
    for _ in range(n):
        x = x * 1.0000001 + 1e-9
        total += math.sqrt(x)
    return total


def thread_scaling(path: str, repeats: int) -> None:
    """The same sweep on one thread and on every thread, alternately in this process, beside the
    same ratio for a compiled loop with nothing to share (the most this machine gives just now)."""
    from concurrent.futures import ThreadPoolExecutor

    import numba

    problem = load_task_file(ROOT / "examples" / path).problem
    every = numba.get_num_threads()
    loop = numba.njit(nogil=True)(_busy_loop)
    n = 20_000_000
    loop(10)
    pool = ThreadPoolExecutor(every)
    times: dict[tuple[str, int], list[float]] = {}
    for _ in range(repeats):
        for threads in (1, every):
            numba.set_num_threads(threads)
            times.setdefault(("grid", threads), []).append(
                median_time(lambda: study.run_method(problem, "grid"), 1)
            )
            # the loop's whole work split over the threads, as the sweep's chunks are
            parts = [n // threads] * threads
            times.setdefault(("loop", threads), []).append(
                median_time(lambda p=parts: list(pool.map(loop, p)), 1)
            )
    numba.set_num_threads(every)
    pool.shutdown()
    ratio = {
        kind: statistics.median(times[kind, 1]) / statistics.median(times[kind, every])
        for kind in ("grid", "loop")
    }
    one, all_ = statistics.median(times["grid", 1]), statistics.median(times["grid", every])
    name = f"{path} grid, 1 vs {every} threads"
    print(
        f"{name:38} {one:9.3f} s vs {all_:.3f} s: {ratio['grid']:.2f}x "
        f"(a compiled loop with nothing shared, alongside: {ratio['loop']:.2f}x)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--skip-million",
        action="store_true",
        help="leave out Example 1's 1,030,301 bases and the map of 4,004,001",
    )
    parser.add_argument("--pin-yardstick", metavar="EXAMPLE", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.pin_yardstick:
        print(_pin_yardstick(load_task_file(ROOT / "examples" / args.pin_yardstick).problem.robot))
        return
    print(f"baseplace sweeps, medians of {args.repeats} (peak RSS of the process at the end)")
    sweep("example3.yaml", args.repeats)
    sweep("ur5e_palletizing.yaml", args.repeats)
    if not args.skip_million:
        sweep("example1.yaml", 1)
        with tempfile.TemporaryDirectory() as tmp:
            # the memory of a whole command, beside the same command on 100 times as many bases
            map_memory("example3.yaml", 0.01, Path(tmp))
            map_memory("example3.yaml", 0.001, Path(tmp))
    thread_scaling("example3.yaml", args.repeats)
    thread_scaling("ur5e_palletizing.yaml", args.repeats)

    problem = load_task_file(ROOT / "examples" / "example3.yaml").problem
    pin_s = pin_seconds_per_sample("example3.yaml")
    base = problem.human_base()
    problem.evaluate(base)
    one = median_time(lambda: problem.evaluate(base), 50)
    pin_call = f"(pin.rnea {pin_s * 1e6:.2f} us a call today)"
    row("example3.yaml one-base evaluate", one, samples(problem, 1), pin_s, pin_call)
    pacs = median_time(lambda: study.run_method(problem, "pacs", seed=0, budget=500), args.repeats)
    evaluations = study.run_method(problem, "pacs", seed=0, budget=500).result.evaluations
    row(f"example3.yaml PACS, {evaluations} evaluations", pacs, samples(problem, evaluations), pin_s)

    baseplace = str(Path(sys.executable).with_name("baseplace"))
    for command in (["robots"], ["--help"]):
        wall = median_time(lambda c=command: subprocess.run([baseplace, *c], capture_output=True), 5)
        print(f"{'baseplace ' + ' '.join(command) + ' (start-up)':38} {wall:9.3f} s")
    print(f"peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
