"""URDF import: the serial chain from the root link to a tip link as a robot model.

How links, fixed joints and joint axes become the chain is described in :mod:`baseplace.io.urdf`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...kernels.chain import GRAVITY_M_S2, PRISMATIC, REVOLUTE, Chain, FloatArray
from ...kernels.spatial import homogeneous, rot_x
from ...model.collision import DEFAULT_LINK_RADIUS_M, Capsules, skeleton
from ...model.drawing import BodyMeshes, join
from ...model.robot import RobotModel
from ..reading import MAX_URDF_FILE_BYTES, FileReadError, read_bounded_text
from .collision import Capsule, Outline, link_capsules
from .elements import ElementReader, Inertial, Joint, RobotFileError

#: A capsule of a collision element and the element's outline for drawing.
Piece = tuple[Capsule, Outline]

if TYPE_CHECKING:
    from yourdfpy import Link as UrdfLink


def axis_to_z(axis: FloatArray) -> FloatArray:
    """A rotation ``R`` with ``R e_z = axis`` (unit axis), shape (3, 3).

    The identity for ``+z``, a half turn about x for ``-z``, otherwise the shortest rotation,
    orthonormal to rounding however close the axis is to ``-z``.
    """
    z = np.array([0.0, 0.0, 1.0])
    cos = float(axis @ z)
    sin2 = float(axis[0] ** 2 + axis[1] ** 2)
    if sin2 == 0.0:
        return np.eye(3) if cos > 0 else rot_x(np.pi)
    v = np.cross(z, axis)
    skew = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    # Rodrigues' (1 - cos) / sin^2 = 1 / (1 + cos): the first form near -z, where 1 + cos is the
    # rounding of the axis's z and would lose every digit, the second near +z, for the same reason
    factor = 1.0 / (1.0 + cos) if cos > 0 else (1.0 - cos) / sin2
    return np.asarray(np.eye(3) + skew + skew @ skew * factor, dtype=np.float64)


def parse_urdf(
    text: str, *, tip: str | None = None, source: str = "<urdf string>", folder: Path | None = None
) -> RobotModel:
    """Build a robot model from URDF text.

    Parameters
    ----------
    text : str
        The URDF document.
    tip : str, optional
        Link the chain ends at; by default the only leaf link.
    source : str
        Name of the document in error messages and in ``RobotModel.source``.
    folder : Path, optional
        Where the document's mesh files are relative to (see :mod:`.collision`).

    Raises
    ------
    RobotFileError
        Malformed XML or URDF (the document is read by yourdfpy), an unknown or ambiguous tip, or
        a joint that cannot be modelled.
    """
    reader = ElementReader(source)
    robot = reader.robot(text)  # yourdfpy's dataclasses, document checked (see .elements)
    links: dict[str, UrdfLink] = {}
    for element in robot.links:
        if element.name in links:
            raise reader.error(f"link {element.name!r}", "defined twice")
        links[element.name] = element
    if not links:
        raise reader.error("<robot>", "no <link> elements")
    joints: dict[str, Joint] = {}
    parent_joint: dict[str, Joint] = {}
    children: dict[str, list[Joint]] = {name: [] for name in links}
    for element in robot.joints:
        joint = reader.joint(element, links)
        if joint.name in joints:
            raise reader.error(f"joint {joint.name!r}", "defined twice")
        if joint.child in parent_joint:
            raise reader.error(
                f"joint {joint.name!r}",
                f"link {joint.child!r} already hangs from joint {parent_joint[joint.child].name!r}",
            )
        joints[joint.name] = joint
        parent_joint[joint.child] = joint
        children[joint.parent].append(joint)
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        raise reader.error(
            "<robot>", f"expected one root link, found {len(roots)}: {', '.join(roots) or 'none'}"
        )
    if tip is None:
        leaves = [name for name in links if not children[name]]
        if len(leaves) != 1:
            raise reader.error(
                "<robot>",
                f"several leaf links ({', '.join(leaves)}): choose the chain's end with tip=",
            )
        tip = leaves[0]
    elif tip not in links:
        raise reader.error(f"tip {tip!r}", f"no such link; links are {', '.join(sorted(links))}")
    path: list[Joint] = []
    link = tip
    while link in parent_joint:
        joint = parent_joint[link]
        if len(path) > len(joints):
            raise reader.error(f"joint {joint.name!r}", "the joints form a cycle")
        path.append(joint)
        link = joint.parent
    if link != roots[0]:
        raise reader.error(f"link {tip!r}", "is not connected to the root link")
    path.reverse()
    name = robot.name or Path(source).stem
    model = _model_from_path(name, path, _Tree(links, children, reader, folder), roots[0])
    reader.warn_unphysical()
    return model


@dataclass(frozen=True)
class _Tree:
    links: dict[str, UrdfLink]
    children: dict[str, list[Joint]]
    reader: ElementReader
    folder: Path | None
    missing: list[str] = field(default_factory=list)  # collision meshes not found or unreadable

    def _rigid_links(
        self, link: str, frame: FloatArray, path_joint: Joint | None
    ) -> list[tuple[str, FloatArray]]:
        """``link`` and everything hanging from it off the chain, each at its frame in ``frame``'s
        parent (side joints at position zero; floating and planar side joints skipped). A stack,
        not recursion: a long chain of fixed links hangs off some robots' tips."""
        found, stack = [], [(link, frame)]
        while stack:
            name, at = stack.pop()
            found.append((name, at))
            for joint in self.children[name]:
                if joint is path_joint or joint.kind in ("floating", "planar"):
                    continue
                stack.append((joint.child, at @ joint.origin))
        return found

    def capsules(self, link: str, frame: FloatArray, path_joint: Joint | None) -> list[Piece]:
        """Collision capsules (with their outlines) of what :meth:`rigid` gathers, in ``frame``'s
        parent."""
        out: list[Piece] = []
        for name, at in self._rigid_links(link, frame, path_joint):
            elements = self.reader.collisions.get(name, [])
            out += link_capsules(elements, name, at, self.folder, self.missing)
        return out

    def rigid(self, link: str, frame: FloatArray, path_joint: Joint | None) -> Inertial:
        """Inertial of what :meth:`_rigid_links` gathers, in ``frame``'s parent."""
        total = Inertial.empty()
        for name, at in self._rigid_links(link, frame, path_joint):
            total = total + self.reader.inertial(self.links[name]).moved(at)
        return total


def _model_from_path(name: str, path: list[Joint], tree: _Tree, root: str) -> RobotModel:
    reader = tree.reader
    rotations, translations, types, bodies, names = [], [], [], [], []
    body_links = [root]
    shapes: list[list[Piece]] = [tree.capsules(root, np.eye(4), path[0] if path else None)]
    limits, velocity, effort = [], [], []
    fixed = np.eye(4)  # current link in the current body's URDF link frame
    turn = np.eye(3)  # Ra of the current body (identity for the base)
    body: Inertial | None = None  # None while still on the base
    for index, joint in enumerate(path):
        next_joint = path[index + 1] if index + 1 < len(path) else None
        if joint.kind in ("floating", "planar"):
            raise reader.error(
                f"joint {joint.name!r}", f"type {joint.kind!r} cannot be modelled in a serial chain"
            )
        if joint.kind == "fixed":
            fixed = fixed @ joint.origin
            if body is not None:
                body = body + tree.rigid(joint.child, fixed, next_joint)
            shapes[-1] += tree.capsules(joint.child, fixed, next_joint)
            continue
        if joint.mimic is not None:
            raise reader.error(
                f"joint {joint.name!r}",
                f"mimics joint {joint.mimic!r}: a mimic joint on the chain is not modelled; end the "
                f"chain before it (tip=) or remove <mimic> to make it a joint of its own",
            )
        axis_turn = axis_to_z(joint.axis)
        placement = homogeneous(turn.T, np.zeros(3)) @ fixed @ joint.origin
        placement = placement @ homogeneous(axis_turn, np.zeros(3))
        rotations.append(placement[:3, :3])
        translations.append(placement[:3, 3])
        types.append(PRISMATIC if joint.kind == "prismatic" else REVOLUTE)
        names.append(joint.name)
        limits.append((joint.lower, joint.upper))
        velocity.append(joint.velocity)
        effort.append(joint.effort)
        if body is not None:
            bodies.append(body.turned(turn))
        shapes[-1] = _turned(shapes[-1], turn)
        shapes.append(tree.capsules(joint.child, np.eye(4), next_joint))
        body_links.append(joint.child)
        body, fixed, turn = tree.rigid(joint.child, np.eye(4), next_joint), np.eye(4), axis_turn
    if body is None:
        raise reader.error("<robot>", "no revolute, continuous or prismatic joint on the chain")
    bodies.append(body.turned(turn))
    shapes[-1] = _turned(shapes[-1], turn)
    tool = homogeneous(turn.T, np.zeros(3)) @ fixed
    chain = Chain(
        joint_rotation=np.array(rotations),
        joint_translation=np.array(translations),
        joint_type=np.array(types, dtype=np.int64),
        mass=np.array([b.mass for b in bodies]),
        com=np.array([b.com for b in bodies]),
        inertia=np.array([b.inertia for b in bodies]),
        tool_rotation=tool[:3, :3],
        tool_translation=tool[:3, 3],
        gravity=np.array(GRAVITY_M_S2),
    )
    if not np.any(chain.mass > 0) and not np.any(chain.inertia):
        reader.warn(
            "no link on the chain has mass (<inertial>): every torque is zero and every energy "
            "criterion is 0 J at every base"
        )
    return RobotModel(
        name=name,
        chain=chain,
        joint_names=tuple(names),
        position_limits=np.array(limits, dtype=float),
        velocity_limits=np.array(velocity, dtype=float),
        torque_limits=np.array(effort, dtype=float),
        critic_joint=1 if len(names) > 1 else 0,
        source=f"URDF {reader.source}",
        collision=_capsules(chain, shapes, tuple(body_links), tree),
        drawing=_drawing(shapes, tree),
    )


def _turned(pieces: list[Piece], turn: FloatArray) -> list[Piece]:
    """Capsules and outlines in a body's URDF link frame, in the body's frame (turned so its joint
    axis is z)."""
    return [((turn.T @ a, turn.T @ b, r), (v @ turn, t)) for (a, b, r), (v, t) in pieces]


def _drawing(shapes: list[list[Piece]], tree: _Tree) -> BodyMeshes | None:
    """The bodies' outlines for drawing; None unless every body has its collision geometry (the
    report then draws the capsules)."""
    if tree.missing or not all(shapes):
        return None
    parts = [(i, v, t) for i, found in enumerate(shapes) for _, (v, t) in found]
    return join(parts, "the URDF's <collision> elements (meshes as their convex outlines)")


def _capsules(chain: Chain, pieces: list[list[Piece]], names: tuple[str, ...], tree: _Tree) -> Capsules:
    """The chain's collision capsules: each body's own, or its skeleton where it has none; one
    warning for the meshes left out, one for the bodies left bare."""
    reader = tree.reader
    if tree.missing:
        more = f" and {len(tree.missing) - 3} more" if len(tree.missing) > 3 else ""
        reader.warn(f"collision meshes left out: {'; '.join(tree.missing[:3])}{more}")
    shapes = [[capsule for capsule, _ in found] for found in pieces]
    default = skeleton(chain, DEFAULT_LINK_RADIUS_M, names, "")
    body, a, b, radius = [], [], [], []
    bare = []
    for i, found in enumerate(shapes):
        if not found:
            bare.append(names[i])
            found = [
                (default.a[c], default.b[c], float(default.radius[c]))
                for c in np.flatnonzero(default.body == i)
            ]
        for end_a, end_b, r in found:
            body.append(i)
            a.append(end_a)
            b.append(end_b)
            radius.append(r)
    if bare and len(bare) < len(shapes):
        reader.warn(
            f"no <collision> geometry on {', '.join(bare)}: "
            f"{DEFAULT_LINK_RADIUS_M} m capsules along the chain instead"
        )
    source = "capsules around the URDF's <collision> elements" if len(bare) < len(shapes) else default.source
    return Capsules(np.array(body), np.array(a), np.array(b), np.array(radius), names, source)


def load_urdf(path: str | os.PathLike[str], tip: str | None = None) -> RobotModel:
    """Read a URDF file into a robot model (see :func:`parse_urdf`)."""
    source = str(path)
    try:
        text = read_bounded_text(path, MAX_URDF_FILE_BYTES)
    except FileReadError as exc:
        raise RobotFileError(f"{source}: {exc}") from None
    return parse_urdf(text, tip=tip, source=source, folder=Path(path).parent)
