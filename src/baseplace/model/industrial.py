"""Built-in industrial arms with published parameters.

Sources
-------
Puma 560 (:func:`puma560`)
    Kinematics, masses, centres of mass and inertias: B. Armstrong, O. Khatib and J. Burdick, "The
    explicit dynamic model and inertial parameters of the PUMA 560 arm", IEEE ICRA 1986, as
    reconciled in P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters
    reported for the PUMA 560 robot", IEEE ICRA 1994, pp. 1608-1613 - in the standard-DH frames,
    zero angles and numbers of Peter Corke's Robotics Toolbox (robotics-toolbox-python,
    ``roboticstoolbox/models/DH/Puma560.py``; the same values as ``models/mdl_puma560.m`` of the
    MATLAB toolbox). The toolbox's inertias are about the centre of mass, in the DH link frame.
    Joint ranges: Wang and Chen, IEEE Trans. Robotics and Automation 7(4), 1991, as in
    ``mdl_puma560.m`` (the newer Python file narrows joints 2-4). Base height 26.45 in = 0.67183 m
    (mounting surface to shoulder axis, Puma560.py). Motor armature (G^2 Jm, mdl_puma560.m) is
    modelled; friction is not; torque and speed ratings are not in these sources and are left unlimited (inf).
UR5e, UR10e (:func:`ur5e`, :func:`ur10e`)
    DH lengths: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
    (support article, universal-robots.com/articles/ur/application-installation/dh-parameters-for-
    calculations-of-kinematics-and-dynamics/, UR3e/UR5e/UR10e table), the same nominal values as
    the ROS description's ``default_kinematics.yaml`` (read in ros-industrial/universal_robot,
    ``ur_description/config/ur5e|ur10e/default_kinematics.yaml`` at commit
    6485dfa6444f769f854d8135c123d4baf6796f44, the nominal file the ROS 2 description ships too: UR5e
    calibration hash calib_12788084448423163542). That file prints the right angles rounded
    (1.570796327) and keeps offsets of 2e-11 m that the rounding left; the models here use pi/2 and 0.

    Masses, centres of mass, inertia tensors and joint limits: Universal Robots' ROS 2 description,
    github.com/UniversalRobots/Universal_Robots_ROS2_Description (no release tag identified; the
    commit of each file as read):

    - ``config/ur5e/physical_parameters.yaml``, ``config/ur10e/physical_parameters.yaml`` at
      3426d67483649aae5515acadce69bfe471f2c935 (``inertia_parameters``: masses, ``center_of_mass``,
      ``rotation``, ``tensor``);
    - ``config/ur5e/joint_limits.yaml`` at 1c32d8fb400b73213170000c48a84be4503b881a and
      ``config/ur10e/joint_limits.yaml`` at 8ef39b34648e476d39a14745e9b8101615d8db35 (position,
      velocity and effort limits, from UR's e-Series user manuals 5.8 and its "Max. joint torques"
      article);
    - ``urdf/ur_macro.xacro`` and ``urdf/inc/ur_common.xacro`` at
      a0c29082ac321c44dbce0570cada824d94258ce9 (how the numbers become link frames and inertials).

    In the description each link's ``<inertial>`` has ``origin xyz = center_of_mass`` in the *ROS
    link frame* and ``rpy = rotation`` (roll, pitch, yaw), the tensor (about the centre of mass)
    being in that rotated frame. The ROS link frames are not the DH frames: with the nominal
    kinematics (``shoulder_pan_joint`` at z = d1; ``shoulder_lift_joint`` rpy (pi/2, 0, 0);
    ``elbow_joint`` at x = a2; ``wrist_1_joint`` at (a3, 0, d4); ``wrist_2_joint`` at (0, -d5, 0),
    rpy (pi/2, 0, 0); ``wrist_3_joint`` at (0, d6, 0), rpy (pi/2, pi, pi)) one finds, for DH frame
    ``i`` (after joint ``i``'s motion)::

        shoulder_link  = DH1 . Rx(-pi/2)       upper_arm_link = DH2 . Tx(-a2)
        forearm_link   = DH3 . Tx(-a3)         wrist_1_link   = DH4 . Rx(-pi/2)
        wrist_2_link   = DH5 . Rx(+pi/2)       wrist_3_link   = DH6

    so a centre of mass moves as ``c_DH = R c_link + o`` and a tensor as
    ``I_DH = (R R_rpy) I (R R_rpy)^T`` (``R``, ``o``: the link frame in the DH frame;
    :func:`_ur_link_in_dh`). The description's ``rotation`` undoes ``R`` exactly on every link, so its
    tensors are given in the DH frames; its centres of mass come back as those of UR's DH article
    (its comments say so: ``model.x - upper_arm_length`` and so on). Each URDF joint angle equals the
    DH joint angle (offset 0, same axis and sign): the description, UR's DH table and these models
    share UR's zero pose (arm stretched out horizontally along the base's -x axis). The URDF's
    ``base_link`` is ``base_link_inertia`` (UR's Base frame, DH frame 0) turned by pi about z; that
    changes no torque under vertical gravity.

    Joint limits: +-360 deg, but the elbow +-180 deg (the description halves the elbow's real
    range, which the shoulder blocks beyond about +-180 deg anyway). Speeds: UR5e 180 deg/s on every
    joint; UR10e 120 deg/s base and shoulder, 180 deg/s elbow and wrists. Efforts: UR5e 150, 150,
    150, 28, 28, 28 N m; UR10e 330, 330, 150, 56, 56, 56 N m. No friction, no motor armature (the
    description has neither).
"""

from __future__ import annotations

import numpy as np

from ..kernels.chain import replace_arrays
from ..kernels.dh import STANDARD, chain_from_dh
from ..kernels.spatial import rot_x, rpy_to_matrix
from .collision import skeleton
from .ik_closed import URIK, SphericalWristIK
from .robot import RobotModel

_DEG = np.pi / 180.0
_INCH = 0.0254

# --- Puma 560 (robotics-toolbox-python models/DH/Puma560.py) ---------------------------------
_PUMA_BASE = 26.45 * _INCH
# (d, theta, a, alpha)
_PUMA_DH = (
    (_PUMA_BASE, 0.0, 0.0, np.pi / 2),
    (0.0, 0.0, 0.4318, 0.0),
    (0.15005, 0.0, 0.0203, -np.pi / 2),
    (0.4318, 0.0, 0.0, np.pi / 2),
    (0.0, 0.0, 0.0, -np.pi / 2),
    (0.0, 0.0, 0.0, 0.0),
)
_PUMA_MASS = (0.0, 17.4, 4.8, 0.82, 0.34, 0.09)
_PUMA_COM = (
    (0.0, 0.0, 0.0),
    (-0.3638, 0.006, 0.2275),
    (-0.0203, -0.0141, 0.070),
    (0.0, 0.019, 0.0),
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 0.032),
)
# (Ixx, Iyy, Izz, Ixy, Iyz, Ixz) about the centre of mass, in the DH link frame
_PUMA_INERTIA = (
    (0.0, 0.35, 0.0, 0.0, 0.0, 0.0),
    (0.13, 0.524, 0.539, 0.0, 0.0, 0.0),
    (0.066, 0.086, 0.0125, 0.0, 0.0, 0.0),
    (1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0),
    (0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0),
    (0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0),
)
# Motor rotor inertias Jm [kg m^2] and gear ratios G (mdl_puma560.m): armature G^2 Jm per joint.
_PUMA_MOTOR_INERTIA = (200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6)
_PUMA_GEAR_RATIO = (-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686)
_PUMA_LIMITS_DEG = ((-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266))

# --- Universal Robots -----------------------------------------------------------------------------
# DH (UR's "DH parameters for calculations of kinematics and dynamics")
_UR_ALPHA = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)
_UR5E_A = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
_UR5E_D = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
_UR10E_A = (0.0, -0.6127, -0.57155, 0.0, 0.0, 0.0)
_UR10E_D = (0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655)

# UniversalRobots/Universal_Robots_ROS2_Description, config/<arm>/physical_parameters.yaml
# (3426d67), inertia_parameters, links shoulder, upper_arm, forearm, wrist_1, wrist_2, wrist_3:
# mass [kg]; center_of_mass (x, y, z) [m] in the ROS link frame; rotation (roll, pitch, yaw) [rad]
# of the inertial frame in the link frame; tensor (ixx, ixy, ixz, iyy, iyz, izz) [kg m^2] about the
# centre of mass in the inertial frame.
_HALF_PI = 1.570796326794897  # as printed in the yaml (= pi/2 in double precision)
_UR_DESCRIPTION_RPY = (
    (_HALF_PI, 0.0, 0.0),
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0),
    (_HALF_PI, 0.0, 0.0),
    (-_HALF_PI, 0.0, 0.0),
    (0.0, 0.0, 0.0),
)
_UR5E_MASS = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
_UR5E_COG = (
    (0.0, -0.00193, -0.02561),
    (-0.2125, 0.0, 0.11336),
    (-0.2422, 0.0, 0.0265),
    (0.0, -0.01634, -0.0018),
    (0.0, 0.01634, -0.0018),
    (0.0, 0.0, -0.001159),
)
_UR5E_TENSOR = (
    (0.00700210, 0.00000073, -0.00001053, 0.00648091, 0.00049994, 0.00657286),
    (0.01505885, -0.00005400, 0.00000563, 0.33388086, -0.00000181, 0.33247207),
    (0.00399632, -0.00001365, 0.00137272, 0.07879254, -0.00000660, 0.07848510),
    (0.00165491, -0.00000282, -0.00000438, 0.00135962, 0.00010157, 0.00126279),
    (0.00135617, -0.00000274, 0.00000444, 0.00127827, -0.00005048, 0.00096614),
    (0.00018694, 0.00000006, -0.00000017, 0.00018908, -0.00000092, 0.00025756),
)
_UR10E_MASS = (7.369, 13.051, 3.989, 2.1, 1.98, 0.615)
_UR10E_COG = (
    (0.021, -0.027, 0.0),
    (-0.2327, 0.0, 0.158),
    (-0.33155, 0.0, 0.068),
    (0.0, -0.018, 0.007),
    (0.0, 0.018, -0.007),
    (0.0, 0.0, -0.026),
)
_UR10E_TENSOR = (
    (0.03408, 0.00002, -0.00425, 0.03529, 0.00008, 0.02156),
    (0.02814, 0.00005, -0.01561, 0.77068, 0.00002, 0.76943),
    (0.01014, 0.00008, 0.00916, 0.30928, 0.0, 0.30646),
    (0.00296, -0.00001, 0.0, 0.00222, -0.00024, 0.00258),
    (0.00296, -0.00001, 0.0, 0.00222, -0.00024, 0.00258),
    (0.00040, 0.0, 0.0, 0.00041, 0.0, 0.00034),
)
# config/<arm>/joint_limits.yaml: min/max_position [deg], max_velocity [deg/s], max_effort [N m]
_UR_POSITION_DEG = (360.0, 360.0, 180.0, 360.0, 360.0, 360.0)  # +-; the elbow is halved there
_UR5E_SPEED_DEG = (180.0, 180.0, 180.0, 180.0, 180.0, 180.0)
_UR5E_EFFORT = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
_UR10E_SPEED_DEG = (120.0, 120.0, 180.0, 180.0, 180.0, 180.0)
_UR10E_EFFORT = (330.0, 330.0, 150.0, 56.0, 56.0, 56.0)

_UR_SOURCE = (
    "Universal Robots, 'DH parameters for calculations of kinematics and dynamics' (DH); "
    "UniversalRobots/Universal_Robots_ROS2_Description config/<arm>/physical_parameters.yaml "
    "(masses, centres of mass, inertia tensors, moved from the ROS link frames into the DH frames) "
    "and joint_limits.yaml (position, velocity and effort limits)"
)


def _ur_link_in_dh(a: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Each ROS link frame of a UR in its DH frame (see the module docstring).

    Returns
    -------
    rotation : ndarray, shape (6, 3, 3)
        ``R`` with ``c_DH = R c_link + origin``.
    origin : ndarray, shape (6, 3)
        The link frame's origin in the DH frame [m]: ``-a_i`` along x for the upper arm and
        forearm (their ROS frames sit on the joint axis, the DH frames at the far end).
    """
    rotation = np.stack(
        [rot_x(-np.pi / 2), np.eye(3), np.eye(3), rot_x(-np.pi / 2), rot_x(np.pi / 2), np.eye(3)]
    )
    origin = np.zeros((6, 3))
    origin[1, 0], origin[2, 0] = -a[1], -a[2]
    return rotation, origin


def description_inertials(
    a: tuple[float, ...],
    cog: tuple[tuple[float, ...], ...],
    rpy: tuple[tuple[float, ...], ...],
    tensor: tuple[tuple[float, ...], ...],
) -> tuple[np.ndarray, np.ndarray]:
    """Move the ROS description's centres of mass and tensors into a UR's standard-DH frames.

    Parameters
    ----------
    a : tuple of 6 float
        DH ``a_i`` [m].
    cog : tuple of 6 (x, y, z)
        ``center_of_mass`` in the ROS link frames [m].
    rpy : tuple of 6 (roll, pitch, yaw)
        ``rotation`` of each inertial frame in its link frame [rad].
    tensor : tuple of 6 (ixx, ixy, ixz, iyy, iyz, izz)
        ``tensor`` about the centre of mass, in the inertial frame [kg m^2].

    Returns
    -------
    com : ndarray, shape (6, 3)
        Centres of mass in DH frames 1..6 [m].
    inertia : ndarray, shape (6, 3, 3)
        Inertia tensors about the centres of mass, in DH frames 1..6 [kg m^2].
    """
    rotation, origin = _ur_link_in_dh(a)
    com = np.einsum("nij,nj->ni", rotation, np.asarray(cog, dtype=float)) + origin
    axes = rotation @ rpy_to_matrix(np.asarray(rpy, dtype=float))
    local = np.zeros((6, 3, 3))
    for i, (ixx, ixy, ixz, iyy, iyz, izz) in enumerate(tensor):
        local[i] = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
    return com, axes @ local @ np.swapaxes(axes, -1, -2)


def _inertia_matrices(rows: tuple[tuple[float, ...], ...]) -> np.ndarray:
    """(Ixx, Iyy, Izz, Ixy, Iyz, Ixz) rows to symmetric (n, 3, 3) tensors."""
    out = np.zeros((len(rows), 3, 3))
    for i, (ixx, iyy, izz, ixy, iyz, ixz) in enumerate(rows):
        out[i] = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
    return out


def puma560() -> RobotModel:
    """The Unimation Puma 560 (Armstrong, Khatib & Burdick 1986; Corke's standard-DH model).

    Zero angles give the toolbox's ``qz`` "L" pose: the upper arm horizontal along the base's x
    axis, the forearm vertical. Tool frame: DH frame 6 (the wrist centre), as in the toolbox.
    """
    rows = [list(row) for row in _PUMA_DH]
    chain = chain_from_dh(
        rows,
        convention=STANDARD,
        mass=_PUMA_MASS,
        com=_PUMA_COM,
        inertia=_inertia_matrices(_PUMA_INERTIA),
    )
    armature = np.array(_PUMA_MOTOR_INERTIA) * np.array(_PUMA_GEAR_RATIO) ** 2
    chain = replace_arrays(chain, armature=armature)
    return RobotModel(
        name="puma560",
        chain=chain,
        joint_names=tuple(f"joint{i + 1}" for i in range(6)),
        position_limits=np.array(_PUMA_LIMITS_DEG, dtype=float) * _DEG,
        energy_joints=tuple(range(6)),
        critic_joint=1,
        ik=SphericalWristIK(
            d1=_PUMA_BASE,
            a2=_PUMA_DH[1][2],
            a3=_PUMA_DH[2][2],
            d3=_PUMA_DH[2][0],
            d4=_PUMA_DH[3][0],
        ),
        source=(
            "Armstrong, Khatib & Burdick, ICRA 1986, via Corke & Armstrong-Helouvry, ICRA 1994, as "
            "in Robotics Toolbox (robotics-toolbox-python models/DH/Puma560.py, standard DH); joint "
            "ranges Wang & Chen 1991 and motor armature G^2 Jm (mdl_puma560.m); no friction; torque "
            "and speed not rated (inf)"
        ),
        collision=skeleton(
            chain, _PUMA_RADII, ("base", *(f"link{i + 1}" for i in range(6))), _CAPSULE_SOURCE
        ),
    )


#: Collision capsules (:func:`~baseplace.model.collision.skeleton`) of the built-ins: one radius per
#: body, base first [m]. Estimates of half the outer diameters of the joint housings and tubes,
#: rounded up; for the UR5e close to the capsules that hold the UR5's own collision meshes in
#: example-robot-data (base 0.074, shoulder 0.083, forearm 0.077, wrists 0.045-0.053 m). They are
#: not fitted to the arm's CAD, and the skeleton runs along the DH offsets (the real UR's sideways
#: offset, the d4 of the table, lies in the forearm's frame), so the cover is approximate; a URDF
#: with the maker's collision meshes gives capsules that provably hold them.
UR_LINK_NAMES = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)
_UR5E_RADII = (0.08, 0.08, 0.065, 0.055, 0.05, 0.05, 0.045)
_UR10E_RADII = (0.1, 0.1, 0.08, 0.065, 0.055, 0.055, 0.05)
_PUMA_RADII = (0.12, 0.12, 0.1, 0.07, 0.06, 0.05, 0.04)
_PUMA_LINK_NAMES = ("base", "link1", "link2", "link3", "link4", "link5", "link6")
_CAPSULE_SOURCE = "capsules along the DH links, radii estimated (model/industrial.py)"


def _universal_robot(
    name: str,
    a: tuple[float, ...],
    d: tuple[float, ...],
    mass: tuple[float, ...],
    cog: tuple[tuple[float, ...], ...],
    tensor: tuple[tuple[float, ...], ...],
    speed_deg: tuple[float, ...],
    effort: tuple[float, ...],
    radii: tuple[float, ...],
) -> RobotModel:
    rows = [(d[i], 0.0, a[i], _UR_ALPHA[i]) for i in range(6)]
    com, inertia = description_inertials(a, cog, _UR_DESCRIPTION_RPY, tensor)
    chain = chain_from_dh(rows, convention=STANDARD, mass=mass, com=com, inertia=inertia)
    limit = np.array(_UR_POSITION_DEG) * _DEG
    return RobotModel(
        name=name,
        chain=chain,
        joint_names=(
            "shoulder_pan",
            "shoulder_lift",
            "elbow",
            "wrist_1",
            "wrist_2",
            "wrist_3",
        ),
        position_limits=np.stack([-limit, limit], axis=-1),
        velocity_limits=np.array(speed_deg, dtype=float) * _DEG,
        torque_limits=np.array(effort, dtype=float),
        energy_joints=tuple(range(6)),
        critic_joint=1,
        ik=URIK(d1=d[0], a2=a[1], a3=a[2], d4=d[3], d5=d[4], d6=d[5]),
        source=_UR_SOURCE,
        collision=skeleton(chain, radii, UR_LINK_NAMES, _CAPSULE_SOURCE),
    )


def ur5e() -> RobotModel:
    """The Universal Robots UR5e (5 kg payload, 850 mm reach). Tool frame: the flange.

    DH lengths from UR's DH table; masses, centres of mass, inertia tensors and joint limits from
    UR's ROS 2 description (``config/ur5e``), moved into the DH frames (module docstring). Joint
    angles are UR's (and the description's URDF joint angles, offset 0).
    """
    return _universal_robot(
        "ur5e",
        _UR5E_A,
        _UR5E_D,
        _UR5E_MASS,
        _UR5E_COG,
        _UR5E_TENSOR,
        speed_deg=_UR5E_SPEED_DEG,
        effort=_UR5E_EFFORT,
        radii=_UR5E_RADII,
    )


def ur10e() -> RobotModel:
    """The Universal Robots UR10e (12.5 kg payload, 1300 mm reach). Tool frame: the flange.

    DH lengths from UR's DH table; masses, centres of mass, inertia tensors and joint limits from
    UR's ROS 2 description (``config/ur10e``), moved into the DH frames (module docstring). Joint
    angles are UR's (and the description's URDF joint angles, offset 0).
    """
    return _universal_robot(
        "ur10e",
        _UR10E_A,
        _UR10E_D,
        _UR10E_MASS,
        _UR10E_COG,
        _UR10E_TENSOR,
        speed_deg=_UR10E_SPEED_DEG,
        effort=_UR10E_EFFORT,
        radii=_UR10E_RADII,
    )
