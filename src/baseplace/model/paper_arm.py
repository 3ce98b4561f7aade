"""The paper's normalised 6-DOF arm (Cárdenas Correa and Dutra; conventions of docs/conventions.md)."""

from __future__ import annotations

import numpy as np

from ..kernels.dh import MODIFIED, chain_from_dh
from .collision import skeleton
from .ik import WristPointIK
from .robot import RobotModel

LINK_LENGTH_M = 1.0
LINK_MASS_KG = 10.0
#: Radius of the capsules around the arm's bars, for collisions in a cell [m].
BAR_RADIUS_M = 0.05


def paper_arm() -> RobotModel:
    """Build ``paper-arm``: modified DH, 1 m column, upper arm and forearm, 10 kg thin bars.

    Links 1–3 have their centre of mass at mid-length (link 1: 0.5 m below frame 1 on the joint-1
    axis; link 2: (0.5, 0, 0) in frame 2; link 3: (0, -0.5, 0) in frame 3) and the inertia of a thin
    bar, m L^2 / 12 about the two axes across it and 0 along it. Links 4–6 are massless; every joint
    is unlimited. The tool point is the wrist centre (frame 4's origin, shared by frames 5 and 6).
    """
    length, mass = LINK_LENGTH_M, LINK_MASS_KG
    half_pi = np.pi / 2
    rows = [
        (0.0, 0.0, length, 0.0),
        (0.0, half_pi, 0.0, 0.0),
        (length, 0.0, 0.0, 0.0),
        (0.0, half_pi, length, 0.0),
        (0.0, -half_pi, 0.0, 0.0),
        (0.0, half_pi, 0.0, 0.0),
    ]
    bar = mass * length**2 / 12.0
    inertia = np.zeros((6, 3, 3))
    inertia[0] = np.diag([bar, bar, 0.0])  # along z1
    inertia[1] = np.diag([0.0, bar, bar])  # along x2
    inertia[2] = np.diag([bar, 0.0, bar])  # along y3
    com = np.zeros((6, 3))
    com[0] = (0.0, 0.0, -length / 2)
    com[1] = (length / 2, 0.0, 0.0)
    com[2] = (0.0, -length / 2, 0.0)
    chain = chain_from_dh(
        rows,
        convention=MODIFIED,
        mass=[mass, mass, mass, 0.0, 0.0, 0.0],
        com=com,
        inertia=inertia,
    )
    return RobotModel(
        name="paper-arm",
        chain=chain,
        energy_joints=(0, 1, 2),
        critic_joint=1,
        ik=WristPointIK(shoulder_height=length, upper_arm=length, forearm=length),
        source=(
            "E. F. Cárdenas Correa and M. S. Dutra, 'Manipulator base placement solved with heuristic "
            "search', Table 1 and Sec. 3, with the conventions of docs/conventions.md"
        ),
        collision=skeleton(
            chain,
            BAR_RADIUS_M,
            ("column", "turret", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"),
            f"capsules of {BAR_RADIUS_M} m around the bars",
        ),
    )
