"""A robot from a URDF beside the built-in one: the same exhaustive search, side by side in one run.

    .venv/bin/python benchmarks/bench_urdf.py [--repeats 3]

One task of 3 full-pose moves (tool down, turned 90 deg on the way) over a grid of 363 bases, run
with the built-in ``ur5e``, the ``ur5e`` exported to URDF and loaded back, the UR5 of
``example-robot-data`` (ROS's ``ur_description``, closed forms recognised from its geometry) and
the Panda of ``example-robot-data`` (7 joints, a held self-motion joint: the joint-7 closed form
swept, and beside it the numeric IK it had before); the UR5 and the Panda on numeric IK are run
again without warm starts from neighbouring bases (``NumericIK.warm_starts``). Prints
the median wall time of each and its ratio to the built-in; asserts nothing. Needs the test
dependencies (``make test`` installs them).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from helpers import example_robot_data  # noqa: E402

import baseplace as bp  # noqa: E402
from baseplace import study  # noqa: E402
from baseplace.io.urdf import RobotFileWarning, load_urdf, save_urdf  # noqa: E402
from baseplace.kernels.spatial import homogeneous, rpy_to_matrix  # noqa: E402
from baseplace.model.ik_numeric import NumericIK  # noqa: E402
from baseplace.search import SearchSpace  # noqa: E402


def pose(x: float, y: float, z: float, yaw_deg: float) -> np.ndarray:
    return homogeneous(rpy_to_matrix(np.radians([180.0, 0.0, yaw_deg])), np.array([x, y, z]))


TASK = bp.Task(
    (
        bp.Move(pose(0.45, 0.15, 0.20, 0), pose(0.40, -0.20, 0.30, 90), duration_s=2.0),
        bp.Move(pose(0.40, -0.20, 0.30, 90), pose(0.30, 0.30, 0.35, 45), duration_s=2.0),
        bp.Move(pose(0.30, 0.30, 0.35, 45), pose(0.45, 0.15, 0.20, 0), duration_s=2.0),
    ),
    profile="quintic",
    payload_kg=1.0,
)
SPACE = SearchSpace.from_ranges({"x": "-0.16:0.01:0.16", "y": "-0.05:0.01:0.05", "z": 0.0})  # 363


def median_time(problem: study.PlacementProblem, repeats: int) -> tuple[float, study.Run]:
    run = study.run_method(problem, "grid")  # compiles, loads caches
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run = study.run_method(problem, "grid")
        times.append(time.perf_counter() - start)
    return statistics.median(times), run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    warnings.simplefilter("ignore", RobotFileWarning)  # the URDFs' missing limits: not the point here
    builtin = bp.load_robot("ur5e")
    with tempfile.TemporaryDirectory() as folder:
        exported = Path(folder) / "ur5e.urdf"
        save_urdf(builtin, exported)
        robots = {
            "built-in ur5e": builtin,
            "ur5e exported to URDF": load_urdf(exported),
            "UR5 (example-robot-data)": load_urdf(
                example_robot_data("ur_description/urdf/ur5_robot.urdf"), tip="tool0"
            ),
            "Panda (example-robot-data)": load_urdf(
                example_robot_data("panda_description/urdf/panda.urdf"), tip="panda_link8"
            ),
        }
    for name in ("UR5", "Panda"):
        robot = robots[f"{name} (example-robot-data)"]
        numeric = NumericIK.for_chain(robot.chain, robot.position_limits)
        robots[f"{name}, numeric IK"] = dataclasses.replace(robot, ik=numeric)
        cold = dataclasses.replace(numeric, warm_starts=False)
        robots[f"{name}, numeric, no warm starts"] = dataclasses.replace(robot, ik=cold)
    print(f"3 full-pose moves over {SPACE.size} bases, exhaustive search, medians of {args.repeats}")
    reference = None
    for name, robot in robots.items():
        problem = study.PlacementProblem(robot, TASK, SPACE)
        wall, run = median_time(problem, args.repeats)
        reference = reference or wall
        result = run.result
        best = f"best {result.best_cost:.2f}" if np.isfinite(result.best_cost) else "nothing feasible"
        print(
            f"{name:33} {type(robot.ik).__name__:13} {len(robot.ik.labels):3} configurations "
            f"{wall:8.3f} s  {wall / reference:6.2f}x the built-in  ({best})"
        )


if __name__ == "__main__":
    main()
