"""URDF import and export: round trips, agreement with Pinocchio, and errors that name the problem."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from baseplace.io.urdf import (
    RobotFileError,
    RobotFileWarning,
    axis_to_z,
    load_urdf,
    matrix_to_rpy,
    parse_urdf,
    save_urdf,
    urdf_from_model,
)
from baseplace.kernels.spatial import rpy_to_matrix
from baseplace.model.registry import BUILTIN_ROBOTS, load_robot

# A chain that exercises every conversion: rotated joint origins, a non-z and a negative axis, a
# fixed joint in the middle (with mass on both sides), a prismatic joint along a skew axis, full
# inertia tensors with rotated inertial frames, a massless link, a fixed side branch carrying
# mass (a camera), and a fixed tool link at the end.
TEST_URDF = """<?xml version="1.0"?>
<robot name="testbot">
  <link name="base"><inertial><mass value="50"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 -0.02 0.15" rpy="0.1 -0.2 0.3"/>
      <mass value="4.2"/>
      <inertia ixx="0.031" ixy="0.002" ixz="-0.003" iyy="0.027" iyz="0.001" izz="0.012"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0.01 -0.03" rpy="-0.4 0.25 1.1"/>
      <mass value="3.1"/>
      <inertia ixx="0.011" ixy="-0.001" ixz="0.002" iyy="0.052" iyz="0.0015" izz="0.049"/>
    </inertial>
  </link>
  <link name="l2_bracket">
    <inertial>
      <origin xyz="0.05 0.0 0.02" rpy="0.3 0.0 -0.2"/>
      <mass value="0.7"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0.0" iyy="0.002" iyz="-0.0002" izz="0.0015"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0.0 0.03 0.0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0.0 0.0 0.1" rpy="0.0 0.5 0.0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0003" ixz="0.0002" iyy="0.0045" iyz="-0.0001" izz="0.002"/>
    </inertial>
  </link>
  <link name="l4"/>
  <link name="l5">
    <inertial>
      <origin xyz="0.01 0.0 0.04" rpy="0.2 0.1 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0008" ixy="0.0" ixz="0.0001" iyy="0.0009" iyz="0.0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="150" velocity="3.1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0.0 0.25" rpy="1.2 -0.3 0.2"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-1.5" upper="2.0" effort="120" velocity="2.0"/>
  </joint>
  <joint name="bracket" type="fixed">
    <parent link="l2"/><child link="l2_bracket"/>
    <origin xyz="0.4 0.02 -0.01" rpy="0.3 0.7 -0.5"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="l2"/><child link="camera"/>
    <origin xyz="0.1 0.1 0.0" rpy="0.0 0.0 1.0"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="l2_bracket"/><child link="l3"/>
    <origin xyz="0.0 0.05 0.02" rpy="-0.6 0.1 0.9"/>
    <axis xyz="0.48 0.6 0.64"/>
    <limit lower="-0.1" upper="0.3" effort="400" velocity="0.5"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.0 0.0 0.2" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3" upper="3" effort="30" velocity="4"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0.03 0.0 0.05" rpy="0.2 0.0 -0.1"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="30" velocity="4"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="l5"/><child link="tool"/>
    <origin xyz="0.0 0.0 0.08" rpy="3.14159 0.0 0.5"/>
  </joint>
</robot>
"""


def _write(tmp_path, text, name="robot.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _random_states(rng, n, batch):
    return (
        rng.uniform(-2.5, 2.5, (batch, n)),
        rng.normal(0.0, 1.5, (batch, n)),
        rng.normal(0.0, 3.0, (batch, n)),
    )


def test_torques_equal_pinocchio_on_the_same_file(tmp_path):
    path = _write(tmp_path, TEST_URDF)
    model = load_urdf(path, tip="tool")
    assert model.joint_names == ("j1", "j2", "j3", "j4", "j5")
    reference = pin.buildModelFromUrdf(str(path))
    data = reference.createData()
    assert reference.nq == model.n_joints
    rng = np.random.default_rng(7)
    q, qd, qdd = _random_states(rng, model.n_joints, 25)
    q[:, 2] = rng.uniform(-0.1, 0.3, 25)  # the prismatic joint
    ours = model.inverse_dynamics(q, qd, qdd)
    for k in range(len(q)):
        expected = pin.rnea(reference, data, q[k], qd[k], qdd[k])
        scale = np.abs(expected).max()
        assert_allclose(ours[k], expected, rtol=1e-9, atol=1e-9 * scale)


def test_tool_pose_equals_pinocchio_frame(tmp_path):
    path = _write(tmp_path, TEST_URDF)
    model = load_urdf(path, tip="tool")
    reference = pin.buildModelFromUrdf(str(path))
    data = reference.createData()
    frame = reference.getFrameId("tool")
    rng = np.random.default_rng(8)
    q = rng.uniform(-0.1, 0.3, (10, model.n_joints))
    tool = model.forward_kinematics(q).tool
    for k in range(len(q)):
        pin.framesForwardKinematics(reference, data, q[k])
        assert_allclose(tool[k], data.oMf[frame].homogeneous, atol=1e-12)


def test_limits_are_read():
    model = parse_urdf(TEST_URDF, tip="tool")
    assert_allclose(model.position_limits[1], [-1.5, 2.0])
    assert_allclose(model.velocity_limits, [3.1, 2.0, 0.5, 4.0, 4.0])
    assert_allclose(model.torque_limits, [150.0, 120.0, 400.0, 30.0, 30.0])
    assert list(model.revolute) == [True, True, False, True, True]


def test_tip_on_an_inner_link_ends_the_chain_there():
    model = parse_urdf(TEST_URDF, tip="l3")
    assert model.joint_names == ("j1", "j2", "j3")


def test_continuous_joint_and_a_missing_limit_element_are_unlimited():
    text = """<robot name="c">
      <link name="a"/><link name="b"><inertial><mass value="1"/>
        <inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial></link><link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/>
        <limit effort="10" velocity="2"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
        <origin xyz="0 0 1"/></joint>
    </robot>"""
    with pytest.warns(RobotFileWarning, match="'j2': a revolute joint without <limit>"):
        model = parse_urdf(text)
    assert np.all(np.isinf(model.position_limits))
    assert_allclose(model.velocity_limits, [2.0, np.inf])
    assert_allclose(model.torque_limits, [10.0, np.inf])
    # default axis is x: joint 1 turns the chain about the base's x
    assert_allclose(model.chain.mass, [1.0, 0.0])


def test_a_bound_not_given_is_zero_as_the_urdf_specification_says():
    text = """<robot name="c">
      <link name="a"/><link name="b"><inertial><mass value="1"/>
        <inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial></link><link name="c"/><link name="d"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" effort="10" velocity="2"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
        <limit effort="10" velocity="2"/></joint>
      <joint name="j3" type="prismatic"><parent link="c"/><child link="d"/>
        <limit upper="0.4" effort="10" velocity="2"/></joint>
    </robot>"""
    with pytest.warns(RobotFileWarning, match="'j2' <limit>: no range"):
        model = parse_urdf(text)
    assert_allclose(model.position_limits, [[-1.0, 0.0], [0.0, 0.0], [0.0, 0.4]])


def test_a_mimic_joint_on_the_chain_is_refused_and_off_it_is_held():
    joints = """<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
        <mimic joint="j1" multiplier="-1"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>"""
    links = '<link name="a"/><link name="b"><inertial><mass value="1"/></inertial></link><link name="c"/>'
    with pytest.raises(RobotFileError, match="joint 'j2': mimics joint 'j1'"):
        parse_urdf(f'<robot name="m">{links}{joints}</robot>')
    side = f'<robot name="m">{links}<link name="t"/>{joints}' + (
        '<joint name="t" type="revolute"><parent link="b"/><child link="t"/>'
        '<limit lower="-1" upper="1" effort="10" velocity="2"/></joint></robot>'
    )
    assert parse_urdf(side, tip="t").joint_names == ("j1", "t")


def test_a_chain_without_mass_is_read_with_a_warning():
    text = """<robot name="light"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" effort="10" velocity="2"/></joint></robot>"""
    with pytest.warns(RobotFileWarning, match="no link on the chain has mass"):
        parse_urdf(text)


def test_fixed_joint_merges_with_the_parallel_axis_theorem():
    """Two point masses on either side of a fixed joint equal one body with both."""
    text = """<robot name="m">
      <link name="a"/>
      <link name="b"><inertial><origin xyz="1 0 0"/><mass value="2"/>
        <inertia ixx="0" iyy="0" izz="0"/></inertial></link>
      <link name="c"><inertial><origin xyz="0 0 0"/><mass value="1"/>
        <inertia ixx="0" iyy="0" izz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="f" type="fixed"><parent link="b"/><child link="c"/>
        <origin xyz="-2 0 0"/></joint>
    </robot>"""
    chain = parse_urdf(text).chain
    assert_allclose(chain.mass, [3.0])
    assert_allclose(chain.com[0], [0.0, 0.0, 0.0], atol=1e-15)
    # 2 kg at x=1 and 1 kg at x=-2 about their common centre x=0: I_yy = I_zz = 2 + 4 = 6
    assert_allclose(chain.inertia[0], np.diag([0.0, 6.0, 6.0]), atol=1e-12)
    assert_allclose(chain.tool_translation, [-2.0, 0.0, 0.0])


@pytest.mark.parametrize("name", sorted(BUILTIN_ROBOTS))
def test_builtin_round_trip_gives_same_torques_and_poses(name, tmp_path):
    model = _without_armature(BUILTIN_ROBOTS[name][0]())
    path = tmp_path / f"{name}.urdf"
    save_urdf(model, path)
    loaded = load_urdf(path)
    assert loaded.joint_names == model.joint_names
    rng = np.random.default_rng(3)
    q, qd, qdd = _random_states(rng, model.n_joints, 40)
    expected = model.inverse_dynamics(q, qd, qdd)
    assert_allclose(
        loaded.inverse_dynamics(q, qd, qdd), expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max()
    )
    kin, kin_loaded = model.forward_kinematics(q), loaded.forward_kinematics(q)
    assert_allclose(kin_loaded.tool, kin.tool, atol=1e-12)
    assert_allclose(kin_loaded.frames, kin.frames, atol=1e-12)
    assert_allclose(loaded.position_limits, model.position_limits)
    assert_allclose(loaded.velocity_limits, model.velocity_limits)
    assert_allclose(loaded.torque_limits, model.torque_limits)


def _without_armature(model):
    """URDF has no element for a drive's rotor inertia: the export cannot carry it."""
    from dataclasses import replace

    from baseplace.kernels.chain import replace_arrays

    return replace(model, chain=replace_arrays(model.chain, armature=np.zeros(model.n_joints)))


def test_export_says_it_drops_the_armature():
    text = urdf_from_model(BUILTIN_ROBOTS["puma560"][0]())
    assert "armature" in text


@pytest.mark.parametrize("name", ["puma560", "ur10e"])
def test_exported_builtin_loads_in_pinocchio_with_same_torques(name):
    model = _without_armature(BUILTIN_ROBOTS[name][0]())
    reference = pin.buildModelFromXML(urdf_from_model(model))
    data = reference.createData()
    rng = np.random.default_rng(4)
    q, qd, qdd = _random_states(rng, model.n_joints, 10)
    ours = model.inverse_dynamics(q, qd, qdd)
    for k in range(len(q)):
        expected = pin.rnea(reference, data, q[k], qd[k], qdd[k])
        assert_allclose(ours[k], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_joint_offsets_are_folded_into_the_export():
    from baseplace.kernels.chain import replace_arrays

    model = BUILTIN_ROBOTS["ur5e"][0]()
    offset = np.array([0.3, -0.2, 0.1, 0.5, -0.4, 0.25])
    from dataclasses import replace

    shifted = replace(model, chain=replace_arrays(model.chain, joint_offset=offset))
    loaded = parse_urdf(urdf_from_model(shifted))
    q = np.random.default_rng(5).uniform(-3, 3, (20, 6))
    assert_allclose(loaded.forward_kinematics(q).tool, shifted.forward_kinematics(q).tool, atol=1e-12)


def test_save_urdf_replaces_atomically_and_leaves_no_temporary(tmp_path):
    model = BUILTIN_ROBOTS["paper-arm"][0]()
    path = tmp_path / "arm.urdf"
    path.write_text("old")
    save_urdf(model, path)
    assert path.read_text().startswith("<?xml")
    assert [p.name for p in tmp_path.iterdir()] == ["arm.urdf"]


def test_load_robot_reads_urdf_paths(tmp_path):
    path = _write(tmp_path, TEST_URDF)
    assert load_robot(path, tip="tool").n_joints == 5


def test_axis_to_z_and_rpy_helpers():
    rng = np.random.default_rng(6)
    for axis in [*rng.normal(size=(20, 3)), (0, 0, 1), (0, 0, -1), (1, 0, 0)]:
        unit = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        turn = axis_to_z(unit)
        assert_allclose(turn @ [0, 0, 1], unit, atol=1e-12)
        assert_allclose(turn.T @ turn, np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(turn), 1.0)
    for rpy in [*rng.uniform(-3, 3, (20, 3)), (0.3, np.pi / 2, -0.2), (0.1, -np.pi / 2, 0.4)]:
        rotation = rpy_to_matrix(rpy)
        assert_allclose(rpy_to_matrix(matrix_to_rpy(rotation)), rotation, atol=1e-12)


# --- errors -----------------------------------------------------------------------------------


def test_malformed_xml_names_the_file(tmp_path):
    path = _write(tmp_path, "<robot name='x'><link name='a'></robot>", "broken.urdf")
    with pytest.raises(RobotFileError, match=r"broken\.urdf.*malformed XML"):
        load_urdf(path)


def test_floating_joint_is_rejected_by_name(tmp_path):
    text = """<robot name="f"><link name="world"/><link name="a"/>
      <joint name="free" type="floating"><parent link="world"/><child link="a"/></joint></robot>"""
    path = _write(tmp_path, text, "floating.urdf")
    with pytest.raises(RobotFileError, match=r"floating\.urdf.*joint 'free'.*floating"):
        load_urdf(path)


def test_planar_joint_is_rejected():
    text = """<robot name="p"><link name="a"/><link name="b"/>
      <joint name="slide" type="planar"><parent link="a"/><child link="b"/></joint></robot>"""
    with pytest.raises(RobotFileError, match=r"joint 'slide'.*planar"):
        parse_urdf(text)


def test_several_leaves_without_tip_lists_them():
    with pytest.raises(RobotFileError, match=r"several leaf links.*camera.*tool.*tip="):
        parse_urdf(TEST_URDF)


def test_unknown_tip_is_named():
    with pytest.raises(RobotFileError, match=r"tip 'gripper'.*no such link"):
        parse_urdf(TEST_URDF, tip="gripper")


@pytest.mark.parametrize(
    ("snippet", "problem"),
    [
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="zz"/></joint>',
            r"joint 'j'.*unknown link 'zz'",
        ),
        (
            '<joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint>',
            r"joint 'j'.*unknown joint type 'hinge'",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0"/></joint>',
            r"joint 'j' <origin>.*expected 3 numbers",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>',
            r"joint 'j' <axis>.*zero length",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="x"/></joint>',
            r"joint 'j' <limit>.*not a number",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit upper="nan"/></joint>',
            r"joint 'j' <limit>.*not a number",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
            '<limit lower="1" upper="0"/></joint>',
            r"joint 'j' <limit>.*lower 1.0 > upper 0.0",
        ),
        (
            '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>',
            r"no revolute, continuous or prismatic joint",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>'
            '<joint name="k" type="revolute"><parent link="b"/><child link="a"/></joint>',
            r"expected one root link, found 0",
        ),
    ],
)
def test_bad_joint_elements_are_named(snippet, problem):
    text = f'<robot name="r"><link name="a"/><link name="b"/>{snippet}</robot>'
    with pytest.raises(RobotFileError, match=problem):
        parse_urdf(text)


def test_negative_mass_is_named():
    text = """<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-1"/>
      </inertial></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/>
      </joint></robot>"""
    with pytest.raises(RobotFileError, match=r"link 'b' <inertial> <mass>.*expected 0 to 100000 kg, got -1"):
        parse_urdf(text)


def test_missing_file_is_a_robot_file_error(tmp_path):
    with pytest.raises(RobotFileError, match="no such file"):
        load_urdf(tmp_path / "nope.urdf")


@pytest.mark.parametrize("tilt", [1e-3, 1e-5, 1e-7, 1e-9, 1e-12])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_axis_to_z_stays_orthonormal_next_to_the_z_axis(tilt, sign):
    # an axis just off -z used to give det R = 1.096 at 1e-7 (1 + cos lost its digits)
    axis = np.array([tilt, 0.5 * tilt, sign])
    axis /= np.linalg.norm(axis)
    turn = axis_to_z(axis)
    np.testing.assert_allclose(turn @ turn.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(turn[:, 2], axis, atol=1e-15)
    assert np.linalg.det(turn) == pytest.approx(1.0, abs=1e-15)
