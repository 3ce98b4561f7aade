"""Shared test fixtures: independent references built without baseplace's kernels, and task texts."""

from __future__ import annotations

from importlib.metadata import distribution
from pathlib import Path

import numpy as np
import pinocchio as pin

from baseplace.kernels.chain import PRISMATIC, Chain
from baseplace.kernels.reasons import Reason


def example_robot_data(relative: str) -> Path:
    """A file of the ``example-robot-data`` package (robots nobody here wrote), e.g.
    ``"ur_description/urdf/ur5_robot.urdf"``; the package is a test dependency."""
    robots = Path(
        str(distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data"))
    )
    path = robots / "robots" / relative
    if not path.is_file():
        raise FileNotFoundError(path)
    return path


def pinocchio_model(chain: Chain) -> pin.Model:
    """A Pinocchio model of the same chain, joint by joint (its RNEA is the reference)."""
    model = pin.Model()
    model.gravity.linear = np.asarray(chain.gravity)
    parent = 0
    for i in range(chain.n_joints):
        joint = pin.JointModelPZ() if chain.joint_type[i] == PRISMATIC else pin.JointModelRZ()
        placement = pin.SE3(np.array(chain.joint_rotation[i]), np.array(chain.joint_translation[i]))
        jid = model.addJoint(parent, joint, placement, f"joint{i + 1}")
        inertia = pin.Inertia(float(chain.mass[i]), np.array(chain.com[i]), np.array(chain.inertia[i]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent = jid
    model.armature = np.asarray(chain.armature, dtype=float)
    return model


def pinocchio_rnea(chain: Chain, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    model = pinocchio_model(chain)
    data = model.createData()
    q = q + chain.joint_offset
    return np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(q))])


def dh_modified(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Craig's modified DH transform, written out from the textbook."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    return np.array(
        [
            [ct, -st, 0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0, 0, 0, 1],
        ]
    )


def dh_standard(d: float, theta: float, a: float, alpha: float) -> np.ndarray:
    """The standard DH transform, written out from the textbook."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def random_inertia(rng: np.random.Generator, scale: float) -> np.ndarray:
    """A physically valid full inertia tensor: principal moments obeying the triangle inequality, rotated."""
    moments = rng.uniform(0.5, 1.0, 3) * scale
    moments[2] = min(moments[2], moments[0] + moments[1] - 1e-3 * scale)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q @ np.diag(moments) @ q.T


#: The issue's minimal task file (the paper's Example 3), exactly as outside checks write it.
MINIMAL_TASK = """\
robot: paper-arm
moves:
  - start: [1.2, 0.8, 0.6]
    goal: [1.4, -0.6, 1.2]
    duration: 1.0
human: [0, 0, 0]
search:
  x: "-1:0.01:1"
  y: "-1:0.01:1"
  z: 0
"""

#: The same task on a 0.1 m grid (441 bases), for tests that run exhaustive searches.
COARSE_TASK = MINIMAL_TASK.replace("0.01", "0.1")


#: Figures a test measured (benchmarks, not assertions), printed at the end of the run by conftest.
MEASURED: list[str] = []


class PinUrdf:
    """Pinocchio's forward kinematics of a URDF's tip frame, for baseplace's joint vector."""

    def __init__(self, path: str, tip: str, joint_names: tuple[str, ...]) -> None:
        self.model = pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(tip)
        self.joints = [self.model.joints[self.model.getJointId(name)] for name in joint_names]

    def tool(self, q: np.ndarray) -> np.ndarray:
        out = np.full((*q.shape[:-1], 4, 4), np.nan)
        for index in np.ndindex(q.shape[:-1]):
            if not np.all(np.isfinite(q[index])):
                continue
            config = pin.neutral(self.model)
            for joint, value in zip(self.joints, q[index], strict=True):
                if joint.nq == 2:  # a continuous joint: (cos, sin)
                    config[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
                else:
                    config[joint.idx_q] = value
            pin.framesForwardKinematics(self.model, self.data, config)
            out[index] = self.data.oMf[self.frame].homogeneous
        return out


def choice_by_numpy(masked, reason, speed_excess, torque_excess):
    """The configuration each base keeps, and whether any is feasible, by the rule written out in
    numpy (as the evaluator had it before the compiled choice): the cheapest feasible one, else the
    one that got furthest through the checks and, among those stopped by a rated limit, misses it
    by the least."""
    cheapest = np.argmin(masked, axis=1)
    any_ok = (reason == Reason.FEASIBLE).any(axis=1)
    stage = np.where(reason == Reason.NOT_FINITE, -1, reason)
    furthest = stage == stage.max(axis=1)[:, None]
    excess = np.where(
        reason == Reason.VELOCITY_LIMIT,
        speed_excess,
        np.where(reason == Reason.TORQUE_LIMIT, torque_excess, 0.0),
    )
    closest = np.argmin(np.where(furthest, np.nan_to_num(excess, nan=np.inf), np.inf), axis=1)
    return np.where(any_ok, cheapest, closest), any_ok


def reasons_by_numpy(reason, speed_excess, torque_excess, cost, index_ed, pacs_t):
    """The reasons after the rated limits and the criteria's finiteness, in their order, and the
    cost masked to inf where a configuration is not feasible, by the rule written out in numpy."""
    expected = reason.copy()
    for failed, code in (
        (speed_excess > 1, Reason.VELOCITY_LIMIT),
        (torque_excess > 1, Reason.TORQUE_LIMIT),
        (~(np.isfinite(cost) & np.isfinite(index_ed) & np.isfinite(pacs_t)), Reason.NOT_FINITE),
    ):
        expected = np.where((expected == Reason.FEASIBLE) & failed, int(code), expected)
    return expected, np.where(expected == Reason.FEASIBLE, cost, np.inf)
