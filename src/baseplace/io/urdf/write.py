"""URDF export: one link per body, one joint per chain joint, and a fixed joint to ``tool0``."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

import numpy as np

from ...kernels.chain import PRISMATIC, FloatArray
from ...model.robot import RobotModel
from ..files import atomic_write_text


def matrix_to_rpy(rotation: FloatArray) -> FloatArray:
    """URDF roll-pitch-yaw of a rotation, also at pitch = ±90° (roll set to zero there)."""
    m = np.asarray(rotation, dtype=float)
    cos_pitch = float(np.hypot(m[0, 0], m[1, 0]))
    pitch = float(np.arctan2(-m[2, 0], cos_pitch))
    if cos_pitch < 1e-12:
        return np.array([0.0, pitch, float(np.arctan2(-m[0, 1], m[1, 1]))])
    return np.array([float(np.arctan2(m[2, 1], m[2, 2])), pitch, float(np.arctan2(m[1, 0], m[0, 0]))])


def _text(values: FloatArray | float) -> str:
    return " ".join(repr(float(v)) for v in np.atleast_1d(values))


def _origin(parent: ET.Element, rotation: FloatArray, translation: FloatArray) -> None:
    ET.SubElement(parent, "origin", xyz=_text(translation), rpy=_text(matrix_to_rpy(rotation)))


def urdf_from_model(model: RobotModel) -> str:
    """URDF text for a robot model (what is written: see :mod:`baseplace.io.urdf`).

    Joint offsets are folded into the joint origins; gravity (which URDF cannot hold) is noted in
    a comment.
    """
    chain = model.chain
    robot = ET.Element("robot", name=model.name)
    robot.append(
        ET.Comment(
            f" written by baseplace; gravity {_text(chain.gravity)} m/s^2 in base_link; source: "
            f"{model.source.replace('--', '-')} "
        )
    )
    if np.any(chain.armature):
        robot.append(
            ET.Comment(
                f" not representable in URDF and left out: drive armature {_text(chain.armature)} "
                "kg m^2 per joint (add it to the joint-space inertia's diagonal) "
            )
        )
    link_names = ["base_link", *(f"link{i + 1}" for i in range(chain.n_joints))]
    ET.SubElement(robot, "link", name=link_names[0])
    for i in range(chain.n_joints):
        link = ET.SubElement(robot, "link", name=link_names[i + 1])
        if chain.mass[i] > 0 or np.any(chain.inertia[i] != 0):
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "origin", xyz=_text(chain.com[i]), rpy="0.0 0.0 0.0")
            ET.SubElement(inertial, "mass", value=_text(chain.mass[i]))
            inertia = chain.inertia[i]
            ET.SubElement(
                inertial,
                "inertia",
                ixx=_text(inertia[0, 0]),
                ixy=_text(inertia[0, 1]),
                ixz=_text(inertia[0, 2]),
                iyy=_text(inertia[1, 1]),
                iyz=_text(inertia[1, 2]),
                izz=_text(inertia[2, 2]),
            )
    for i in range(chain.n_joints):
        low, high = model.position_limits[i]
        prismatic = chain.joint_type[i] == PRISMATIC
        limited = bool(np.isfinite(low) and np.isfinite(high))
        kind = "prismatic" if prismatic else ("revolute" if limited else "continuous")
        joint = ET.SubElement(robot, "joint", name=model.joint_names[i], type=kind)
        offset = chain.joint_offset[i]
        rotation, translation = chain.joint_rotation[i], chain.joint_translation[i]
        if prismatic:
            translation = translation + rotation[:, 2] * offset
        else:
            c, s = np.cos(offset), np.sin(offset)
            rotation = rotation @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        _origin(joint, rotation, translation)
        ET.SubElement(joint, "parent", link=link_names[i])
        ET.SubElement(joint, "child", link=link_names[i + 1])
        ET.SubElement(joint, "axis", xyz="0.0 0.0 1.0")
        limit: dict[str, str] = {}
        if kind != "continuous":  # a bound not written reads as 0 (the URDF default)
            limit["lower"] = _text(low) if np.isfinite(low) else "-inf"  # baseplace reads these back
            limit["upper"] = _text(high) if np.isfinite(high) else "inf"
        rated = {"effort": model.torque_limits[i], "velocity": model.velocity_limits[i]}
        # some URDF parsers reject "inf" for a rating; 0 is the usual placeholder for "not given"
        limit.update({key: _text(v if np.isfinite(v) else 0.0) for key, v in rated.items()})
        if kind != "continuous" or np.any(np.isfinite(list(rated.values()))):
            ET.SubElement(joint, "limit", attrib=limit)
    tool_joint = "tool0_fixed" if "tool0_fixed" not in model.joint_names else "tool0_fixed_"
    ET.SubElement(robot, "link", name="tool0")
    joint = ET.SubElement(robot, "joint", name=tool_joint, type="fixed")
    _origin(joint, chain.tool_rotation, chain.tool_translation)
    ET.SubElement(joint, "parent", link=link_names[-1])
    ET.SubElement(joint, "child", link="tool0")
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


def save_urdf(model: RobotModel, path: str | os.PathLike[str]) -> None:
    """Write :func:`urdf_from_model` to ``path`` atomically (a temporary file, then a rename)."""
    atomic_write_text(path, urdf_from_model(model))
