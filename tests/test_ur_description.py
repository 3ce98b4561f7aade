"""The built-in UR5e and UR10e against Universal Robots' own ROS 2 description.

The URDF is written here from the description's numbers, copied below as data, following the
link and joint frames of its xacro (``urdf/ur_macro.xacro``, ``urdf/inc/ur_common.xacro``), and
loaded by Pinocchio; baseplace's own URDF code is not used. Pinocchio's RNEA on random states must
equal the built-ins' inverse dynamics, and the URDF's limits the built-ins' limits.

Sources: github.com/UniversalRobots/Universal_Robots_ROS2_Description,
``config/<arm>/physical_parameters.yaml`` (3426d674), ``config/ur5e/joint_limits.yaml`` (1c32d8fb),
``config/ur10e/joint_limits.yaml`` (8ef39b34), ``urdf/ur_macro.xacro`` and
``urdf/inc/ur_common.xacro`` (a0c29082); ``config/<arm>/default_kinematics.yaml`` as in
ros-industrial/universal_robot ``ur_description`` (6485dfa6; the same nominal file as the ROS 2
description's).

Joint mapping: URDF ``<name>_joint`` <-> built-in joint ``<name>`` (``shoulder_pan_joint`` ->
``shoulder_pan``, ...; ``elbow_joint`` -> ``elbow``), same order, same axis sign, and URDF angle =
built-in angle (offset 0 on every joint: the description, UR's DH table and the built-ins share
UR's zero pose, the arm stretched out along the base's -x axis).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from baseplace.model.industrial import ur5e, ur10e

LINKS = ("shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3")
JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
BUILTIN_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")

# --- config/<arm>/default_kinematics.yaml: per joint (x, y, z, roll, pitch, yaw), verbatim -------
KINEMATICS = {
    "ur5e": (
        (0, 0, 0.1625, 0, 0, 0),
        (0, 0, 0, 1.570796327, 0, 0),
        (-0.425, 0, 0, 0, 0, 0),
        (-0.3922, 0, 0.1333, 0, 0, 0),
        (0, -0.0997, -2.044881182297852e-11, 1.570796327, 0, 0),
        (
            0,
            0.09959999999999999,
            -2.042830148012698e-11,
            1.570796326589793,
            3.141592653589793,
            3.141592653589793,
        ),
    ),
    "ur10e": (
        (0, 0, 0.1807, 0, 0, 0),
        (0, 0, 0, 1.570796327, 0, 0),
        (-0.6127, 0, 0, 0, 0, 0),
        (-0.57155, 0, 0.17415, 0, 0, 0),
        (0, -0.11985, -2.458164590756244e-11, 1.570796327, 0, 0),
        (0, 0.11655, -2.390480459346185e-11, 1.570796326589793, 3.141592653589793, 3.141592653589793),
    ),
}

# --- config/<arm>/physical_parameters.yaml, inertia_parameters, verbatim -------------------------
# per link: mass, center_of_mass (x, y, z), rotation (roll, pitch, yaw),
# tensor (ixx, ixy, ixz, iyy, iyz, izz)
R90 = 1.570796326794897
ROTATION = ((R90, 0, 0), (0, 0, 0), (0, 0, 0), (R90, 0, 0), (-R90, 0, 0), (0, 0, 0))
PHYSICAL = {
    "ur5e": {
        "mass": (3.761, 8.058, 2.846, 1.37, 1.3, 0.365),
        "cog": (
            (0.0, -0.00193, -0.02561),
            (-0.2125, 0.0, 0.11336),
            (-0.2422, 0.0, 0.0265),
            (0.0, -0.01634, -0.0018),
            (0.0, 0.01634, -0.0018),
            (0.0, 0.0, -0.001159),
        ),
        "tensor": (
            (0.00700210, 0.00000073, -0.00001053, 0.00648091, 0.00049994, 0.00657286),
            (0.01505885, -0.00005400, 0.00000563, 0.33388086, -0.00000181, 0.33247207),
            (0.00399632, -0.00001365, 0.00137272, 0.07879254, -0.00000660, 0.07848510),
            (0.00165491, -0.00000282, -0.00000438, 0.00135962, 0.00010157, 0.00126279),
            (0.00135617, -0.00000274, 0.00000444, 0.00127827, -0.00005048, 0.00096614),
            (0.00018694, 0.00000006, -0.00000017, 0.00018908, -0.00000092, 0.00025756),
        ),
    },
    "ur10e": {
        "mass": (7.369, 13.051, 3.989, 2.1, 1.98, 0.615),
        "cog": (
            (0.021, -0.027, 0.0),
            (-0.2327, 0.0, 0.158),
            (-0.33155, 0.0, 0.068),
            (0.0, -0.018, 0.007),
            (0.0, 0.018, -0.007),
            (0.0, 0.0, -0.026),
        ),
        "tensor": (
            (0.03408, 0.00002, -0.00425, 0.03529, 0.00008, 0.02156),
            (0.02814, 0.00005, -0.01561, 0.77068, 0.00002, 0.76943),
            (0.01014, 0.00008, 0.00916, 0.30928, 0.0, 0.30646),
            (0.00296, -0.00001, 0.0, 0.00222, -0.00024, 0.00258),
            (0.00296, -0.00001, 0.0, 0.00222, -0.00024, 0.00258),
            (0.00040, 0.0, 0.0, 0.00041, 0.0, 0.00034),
        ),
    },
}

# --- config/<arm>/joint_limits.yaml: (min_position, max_position) [deg], max_velocity [deg/s],
# max_effort [N m], per joint ------------------------------------------------------------------
LIMITS = {
    "ur5e": (
        ((-360.0, 360.0), 180.0, 150.0),
        ((-360.0, 360.0), 180.0, 150.0),
        ((-180.0, 180.0), 180.0, 150.0),
        ((-360.0, 360.0), 180.0, 28.0),
        ((-360.0, 360.0), 180.0, 28.0),
        ((-360.0, 360.0), 180.0, 28.0),
    ),
    "ur10e": (
        ((-360.0, 360.0), 120.0, 330.0),
        ((-360.0, 360.0), 120.0, 330.0),
        ((-180.0, 180.0), 180.0, 150.0),
        ((-360.0, 360.0), 180.0, 56.0),
        ((-360.0, 360.0), 180.0, 56.0),
        ((-360.0, 360.0), 180.0, 56.0),
    ),
}

# UR's "DH parameters for calculations of kinematics and dynamics" table: centres of mass in the
# standard-DH link frames, a source independent of the ROS description's link frames.
UR_ARTICLE_COM = {
    "ur5e": (
        (0.0, -0.02561, 0.00193),
        (0.2125, 0.0, 0.11336),
        (0.15, 0.0, 0.0265),
        (0.0, -0.0018, 0.01634),
        (0.0, 0.0018, 0.01634),
        (0.0, 0.0, -0.001159),
    ),
    "ur10e": (
        (0.021, 0.0, 0.027),
        (0.38, 0.0, 0.158),
        (0.24, 0.0, 0.068),
        (0.0, 0.007, 0.018),
        (0.0, 0.007, 0.018),
        (0.0, 0.0, -0.026),
    ),
}

BUILTINS = {"ur5e": ur5e, "ur10e": ur10e}


def _exact(kinematics: tuple[tuple[float, ...], ...]) -> tuple[tuple[float, ...], ...]:
    """The nominal kinematics with pi/2 where the yaml rounds it to 10 digits (1.570796327,
    1.570796326589793) and 0 for the -2e-11 m offsets that rounding left (d cos(1.570796327))."""
    out = []
    for row in kinematics:
        x, y, z, *rpy = row
        rpy = [np.pi / 2 if abs(r - np.pi / 2) < 1e-8 else r for r in rpy]
        out.append((x, y, 0.0 if abs(z) < 1e-9 else z, *rpy))
    return tuple(out)


def _xyz(values: tuple[float, ...]) -> str:
    return " ".join(repr(float(v)) for v in values)


def ur_urdf(arm: str, kinematics: tuple[tuple[float, ...], ...]) -> str:
    """The arm's URDF, link by link and joint by joint as ``ur_macro.xacro`` writes it."""
    physical = PHYSICAL[arm]
    links = [
        '<link name="base_link"/>',
        # base_link_inertia's base cylinder (base_mass 4 kg) is fixed to the ground: no torque
        '<link name="base_link_inertia"/>',
    ]
    for i, link in enumerate(LINKS):
        ixx, ixy, ixz, iyy, iyz, izz = physical["tensor"][i]
        links.append(
            f'<link name="{link}_link"><inertial>'
            f'<mass value="{physical["mass"][i]!r}"/>'
            f'<origin xyz="{_xyz(physical["cog"][i])}" rpy="{_xyz(ROTATION[i])}"/>'
            f'<inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/>'
            "</inertial></link>"
        )
    joints = [
        '<joint name="base_link-base_link_inertia" type="fixed"><parent link="base_link"/>'
        f'<child link="base_link_inertia"/><origin xyz="0 0 0" rpy="0 0 {float(np.pi)!r}"/></joint>'
    ]
    parents = ("base_link_inertia", *(f"{link}_link" for link in LINKS[:-1]))
    for i, joint in enumerate(JOINTS):
        (low, high), speed, effort = LIMITS[arm][i]
        x, y, z, roll, pitch, yaw = kinematics[i]
        joints.append(
            f'<joint name="{joint}" type="revolute"><parent link="{parents[i]}"/>'
            f'<child link="{LINKS[i]}_link"/>'
            f'<origin xyz="{_xyz((x, y, z))}" rpy="{_xyz((roll, pitch, yaw))}"/>'
            '<axis xyz="0 0 1"/>'
            f'<limit lower="{float(np.deg2rad(low))!r}" upper="{float(np.deg2rad(high))!r}" '
            f'effort="{effort!r}" velocity="{float(np.deg2rad(speed))!r}"/></joint>'
        )
    return f'<?xml version="1.0"?><robot name="{arm}">' + "".join(links + joints) + "</robot>"


def _pinocchio(arm: str, kinematics: tuple[tuple[float, ...], ...]) -> pin.Model:
    model = pin.buildModelFromXML(ur_urdf(arm, kinematics))
    assert [model.names[j] for j in range(1, model.njoints)] == list(JOINTS)
    assert model.nq == model.nv == 6
    return model


def _states(seed: int, n: int = 25) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 6)), rng.uniform(-3, 3, (n, 6)), rng.uniform(-8, 8, (n, 6))


def _rnea(model: pin.Model, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    data = model.createData()
    return np.stack([pin.rnea(model, data, qi, vi, ai).copy() for qi, vi, ai in zip(q, v, a, strict=True)])


@pytest.mark.parametrize("arm", sorted(BUILTINS))
def test_inverse_dynamics_equals_pinocchio_on_the_description(arm: str) -> None:
    """Nominal kinematics with exact right angles: agreement to 1e-9 N m."""
    model = _pinocchio(arm, _exact(KINEMATICS[arm]))
    robot = BUILTINS[arm]()
    assert robot.joint_names == BUILTIN_JOINTS
    q, v, a = _states(7 if arm == "ur5e" else 8)
    assert_allclose(robot.inverse_dynamics(q, v, a), _rnea(model, q, v, a), rtol=0, atol=1e-9)
    # gravity alone (the torques a placement study is most sensitive to)
    zero = np.zeros_like(q)
    assert_allclose(robot.inverse_dynamics(q, zero, zero), _rnea(model, q, zero, zero), rtol=0, atol=1e-9)


@pytest.mark.parametrize("arm", sorted(BUILTINS))
def test_inverse_dynamics_matches_the_verbatim_kinematics_file(arm: str) -> None:
    """default_kinematics.yaml verbatim: its right angles rounded to 1.570796327 (3e-10 rad off)
    tilt the wrist frames by that much, which moves torques of up to ~200 N m by a few 1e-8
    N m (measured: 2e-8 on the UR10e)."""
    model = _pinocchio(arm, KINEMATICS[arm])
    robot = BUILTINS[arm]()
    q, v, a = _states(9)
    assert_allclose(robot.inverse_dynamics(q, v, a), _rnea(model, q, v, a), rtol=0, atol=1e-6)


@pytest.mark.parametrize("arm", sorted(BUILTINS))
def test_flange_pose_equals_the_description(arm: str) -> None:
    """The built-in's tool frame (DH frame 6) is the description's wrist_3_link at equal angles:
    zero offsets and equal signs on every joint."""
    model = _pinocchio(arm, _exact(KINEMATICS[arm]))
    data = model.createData()
    robot = BUILTINS[arm]()
    frame = model.getFrameId("wrist_3_link")
    base = model.getFrameId("base_link_inertia")  # UR's Base frame, DH frame 0
    for q in _states(10, 10)[0]:
        pin.framesForwardKinematics(model, data, q)
        pose = (data.oMf[base].inverse() * data.oMf[frame]).homogeneous
        assert_allclose(robot.forward_kinematics(q).tool, pose, atol=1e-12)


@pytest.mark.parametrize("arm", sorted(BUILTINS))
def test_limits_equal_the_description(arm: str) -> None:
    model = _pinocchio(arm, KINEMATICS[arm])
    robot = BUILTINS[arm]()
    assert_allclose(robot.position_limits[:, 0], model.lowerPositionLimit, rtol=0, atol=1e-15)
    assert_allclose(robot.position_limits[:, 1], model.upperPositionLimit, rtol=0, atol=1e-15)
    assert_allclose(robot.velocity_limits, model.velocityLimit, rtol=0, atol=1e-15)
    assert_allclose(robot.torque_limits, model.effortLimit, rtol=0, atol=0)
    # in words: +-360 deg, the elbow +-180 deg
    assert_allclose(np.rad2deg(robot.position_limits[2]), [-180, 180])


@pytest.mark.parametrize("arm", sorted(BUILTINS))
def test_centres_of_mass_are_those_of_urs_dh_table(arm: str) -> None:
    """The description's link-frame centres of mass, moved into the DH frames, are UR's DH-table
    values: an independent check of the link-to-DH transforms. Masses are the table's too."""
    robot = BUILTINS[arm]()
    chain = robot.chain
    # the chain stores them in its body frames; put them back into the standard-DH link frames
    # (body frame i = DH frame i moved back by Rx(alpha_i)^T and -a_i along x, see kernels/dh.py)
    alpha = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)
    a = [0.0, *(KINEMATICS[arm][i][0] for i in (2, 3)), 0.0, 0.0, 0.0]
    for i in range(6):
        c, s = np.cos(alpha[i]), np.sin(alpha[i])
        rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        com_dh = rx.T @ (chain.com[i] - np.array([a[i], 0.0, 0.0]))
        assert_allclose(com_dh, UR_ARTICLE_COM[arm][i], atol=1e-15)
    assert_allclose(chain.mass, PHYSICAL[arm]["mass"], rtol=0, atol=0)
