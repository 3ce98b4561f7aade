"""Batched closed-form IK: the built-in UR5e against the same closed form found from URDFs.

Times one ``ik.solve`` call on 10,000 tool poses (FK of random joints in [-pi, pi)) for

- ``builtin ur5e``: the built-in model and its ``URIK``;
- ``ur5e exported``: ``baseplace export-urdf ur5e`` read back, solver from
  :func:`~baseplace.model.ik_recognise.recognise_closed_form`;
- ``ROS ur5``: ``ur_description/urdf/ur5_robot.urdf`` of ``example-robot-data`` (tip ``tool0``),
  solver recognised the same way;

and prints the best of ``--repeat`` runs per pose, with the ratio to the built-in. The recognised
solvers add two 4x4 products per pose and a wrap of the angles to the closed form.

Then the IK of the arms of ``example-robot-data`` that have no six-joint closed form (the Panda
and the xArm7 get the joint-7 closed form swept, and the numeric solver is timed beside it):
``--numeric`` poses each (FK of random joints inside the limits, so every pose is reachable),
solved on every configuration in one batched call; it prints the time per pose (the best of
``--repeat``, so the seed tables' one-off build, about 0.1 s per set of limits, is left out) and
the share of poses
with at least one solution, and the configurations found over all poses (``found``: how
complete the search is). ``tests/test_ik_suite.py`` checks those solutions
against Pinocchio. Prints only; asserts nothing. Run ``python benchmarks/bench_ik.py``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from importlib.metadata import distribution
from pathlib import Path

import numpy as np

from baseplace import RobotModel, load_robot
from baseplace.io.urdf import RobotFileWarning, load_urdf, parse_urdf, urdf_from_model
from baseplace.kernels.chain import Chain
from baseplace.kernels.kinematics import forward_kinematics
from baseplace.model.ik import IKSolver
from baseplace.model.ik_held_wrist import HeldWristIK
from baseplace.model.ik_numeric import NumericIK
from baseplace.model.ik_recognise import recognise_closed_form

#: Arms of example-robot-data without a six-joint closed form: (URDF, tip link), six of the IK
#: suite's
NUMERIC_ARMS = {
    "so100 (6)": ("so_arm_description/urdf/so100.urdf", None),
    "z1 (6)": ("z1_description/urdf/z1.urdf", "link06"),
    "tiago arm (7)": ("tiago_description/robots/tiago_no_hand.urdf", "arm_tool_link"),
    "panda (7)": ("panda_description/urdf/panda.urdf", "panda_link8"),
    "xarm7 (7)": ("xarm_description/urdf/xarm7.urdf", None),
    "pr2 arm (7)": ("pr2_description/urdf/pr2.urdf", "r_gripper_tool_frame"),
}


def _robot_data(relative: str) -> Path:
    share = distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data")
    return Path(str(share)) / "robots" / relative


def _ros_ur5() -> Path:
    return _robot_data("ur_description/urdf/ur5_robot.urdf")


def numeric(poses: int, repeat: int) -> None:
    """Time per pose and solved share of the numeric IK on :data:`NUMERIC_ARMS`; for an arm that
    gets the swept joint-7 closed form (:class:`~baseplace.model.ik_held_wrist.HeldWristIK`),
    the numeric solver beside it, the two alternating run by run."""
    print(f"\nIK without a six-joint closed form, {poses} reachable poses each, every configuration")
    print(f"{'arm':<18}{'solver':<13}{'configurations':>15}{'ms/pose':>10}{'solved':>9}{'found':>8}")
    for name, (relative, tip) in NUMERIC_ARMS.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RobotFileWarning)
            robot: RobotModel = load_urdf(_robot_data(relative), tip=tip)
        low, high = robot.position_limits.T
        rng = np.random.default_rng(0)
        q = rng.uniform(np.maximum(low, -np.pi), np.minimum(high, np.pi), (poses, robot.n_joints))
        targets = robot.forward_kinematics(q).tool
        solvers: dict[str, IKSolver] = {type(robot.ik).__name__: robot.ik}
        if isinstance(robot.ik, HeldWristIK):
            solvers["NumericIK"] = NumericIK.for_chain(robot.chain, robot.position_limits)
        best = dict.fromkeys(solvers, np.inf)
        for solver in solvers.values():
            solver.solve(robot.chain, targets[:4])  # compiles, loads caches
        for run in range(repeat):
            for label, solver in solvers.items():
                start = time.perf_counter()
                _, reason = solver.solve(robot.chain, targets)
                best[label] = min(best[label], time.perf_counter() - start)
                feasible = reason == 0
                solved, found = float(feasible.any(axis=-1).mean()), int(feasible.sum())
                if run == repeat - 1:
                    labels = len(solver.labels)
                    print(
                        f"{name:<18}{label:<13}{labels:>15}{best[label] / poses * 1e3:>10.3f}"
                        f"{solved:>9.3f}{found:>8}"
                    )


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
    parser.add_argument("--numeric", type=int, default=1_000, help="poses per numeric arm")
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
    numeric(args.numeric, args.repeat)


if __name__ == "__main__":
    main()
