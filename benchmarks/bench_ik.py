"""Batched closed-form IK: the built-in UR5e against the same closed form found from URDFs.

Times one ``ik.solve`` call on 10,000 tool poses (FK of random joints in [-pi, pi)) for

- ``builtin ur5e``: the built-in model and its ``URIK``;
- ``ur5e exported``: ``baseplace export-urdf ur5e`` read back, solver from
  :func:`~baseplace.model.ik_recognise.recognise_closed_form`;
- ``ROS ur5``: ``ur_description/urdf/ur5_robot.urdf`` of ``example-robot-data`` (tip ``tool0``),
  solver recognised the same way;

and prints the best of ``--repeat`` runs per pose, with the ratio to the built-in. The recognised
solvers add two 4x4 products per pose and a wrap of the angles to the closed form. Prints only;
asserts nothing. Run ``python benchmarks/bench_ik.py``.
"""

from __future__ import annotations

import argparse
import time
from importlib.metadata import distribution
from pathlib import Path

import numpy as np

from baseplace import load_robot
from baseplace.io.urdf import load_urdf, parse_urdf, urdf_from_model
from baseplace.kernels.chain import Chain
from baseplace.kernels.kinematics import forward_kinematics
from baseplace.model.ik import IKSolver
from baseplace.model.ik_recognise import recognise_closed_form


def _ros_ur5() -> Path:
    share = distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data")
    return Path(str(share)) / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"


def _recognised(chain: Chain) -> IKSolver:
    solver = recognise_closed_form(chain)
    if solver is None:
        raise SystemExit("the chain was not recognised")
    return solver


def _time(solver: IKSolver, chain: Chain, targets: np.ndarray, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        solver.solve(chain, targets)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    builtin = load_robot("ur5e")
    exported = parse_urdf(urdf_from_model(builtin), source="ur5e.urdf")
    ros = load_urdf(_ros_ur5(), tip="tool0")
    cases = [
        ("builtin ur5e", builtin.ik, builtin.chain),
        ("ur5e exported", _recognised(exported.chain), exported.chain),
        ("ROS ur5", _recognised(ros.chain), ros.chain),
    ]
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (args.poses, 6))
    reference = None
    print(f"{'case':<16}{'us/pose':>10}{'ratio':>8}{'feasible':>10}")
    for name, solver, chain in cases:
        targets = forward_kinematics(chain, q).tool
        solver.solve(chain, targets[:10])  # warm up
        seconds = _time(solver, chain, targets, args.repeat)
        per_pose = seconds / args.poses * 1e6
        reference = reference or per_pose
        _, reason = solver.solve(chain, targets)
        print(f"{name:<16}{per_pose:>10.2f}{per_pose / reference:>8.2f}{(reason == 0).mean():>10.3f}")


if __name__ == "__main__":
    main()
