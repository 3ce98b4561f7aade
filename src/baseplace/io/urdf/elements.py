"""URDF elements as plain data: yourdfpy parses the document, this module checks what it gives.

:meth:`ElementReader.robot` parses the XML strictly with lxml and hands the tree to yourdfpy
(``yourdfpy.URDF._parse_robot``, the step of ``URDF.load`` that builds its ``Robot``, ``Link``,
``Joint``, ``Inertial`` and ``Limit`` dataclasses); :meth:`ElementReader.inertial` and
:meth:`ElementReader.joint` turn those into :class:`Inertial` and :class:`Joint`.

yourdfpy is a parser, not a validator, so some things are done here around it:

* Malformed XML: ``URDF.load`` logs the lxml error and retries in lxml's *recover* mode, returning
  whatever it salvaged; the document is therefore parsed here, strictly, with lxml (yourdfpy's own
  XML library) and only the tree is given to yourdfpy.
* Text of numbers: yourdfpy converts with ``float()`` and never checks the count or the value
  (``xyz="1 2 3 4"`` is cut to three numbers, ``xyz="0 0"`` fails inside numpy, ``nan`` and
  ``inf`` pass), and it raises ``KeyError``/``AttributeError`` for a link or joint without a name
  or a joint without ``<parent>``/``<child>``. The attributes used here are checked on the tree
  first (:meth:`ElementReader._check_tree`), so that the error names the element.
* A missing ``ixx``/``iyy``/``izz`` is read by yourdfpy as 1 kg m^2; baseplace has always read
  it as 0 (as the other four), so missing ones are set to ``"0"`` before yourdfpy sees them.
* A ``<robot>`` without ``name`` is a ``KeyError`` in yourdfpy; the model is named after the file.
* Elements baseplace ignores (``<visual>``, ``<collision>``, ``<material>``, ``<mimic>`` once
  the joint it names is noted,
  ``<calibration>``, ``<safety_controller>``, ``<dynamics>``) are removed before yourdfpy parses,
  so that a flaw in one of them (a ``<geometry>`` yourdfpy cannot read, a bad mimic multiplier)
  does not reject a file that is never read for them.
* Meaning, checked on yourdfpy's data: joint types (yourdfpy accepts any string), links that
  exist, ``<mass>`` present and not negative, a non-zero axis for a moving joint,
  ``lower <= upper``.

What yourdfpy gives and is used as is: origins (``xyz`` and ``rpy``, also of ``<inertial>``) as
4x4 matrices, the inertia tensor, the joint type (``continuous`` kept; its bounds are dropped
here), the axis (``(1, 0, 0)`` when ``<axis>`` or its ``xyz`` is missing, as URDF says) and all
four ``<limit>`` attributes (``None`` when absent).

Every problem is a :class:`RobotFileError` whose message names the file and the element.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ...kernels import bounds
from ...kernels.chain import FloatArray
from .collision import CollisionElement, read_collisions

if TYPE_CHECKING:  # yourdfpy and lxml are imported where a file is read (yourdfpy pulls in trimesh)
    from yourdfpy import Joint as UrdfJoint
    from yourdfpy import Link as UrdfLink
    from yourdfpy import Robot as UrdfRobot

MOVABLE = ("revolute", "continuous", "prismatic")
KNOWN_TYPES = (*MOVABLE, "fixed", "floating", "planar")
INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
LIMIT_KEYS = ("lower", "upper", "velocity", "effort")
IGNORED = ("visual", "collision", "material", "mimic", "calibration", "safety_controller", "dynamics")


class RobotFileError(ValueError):
    """A robot file is malformed or describes something baseplace cannot model."""


class RobotFileWarning(UserWarning):
    """A robot file is read, but something in it is probably not what its author meant."""


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2], in one frame."""

    mass: float
    com: FloatArray
    inertia: FloatArray

    @staticmethod
    def empty() -> Inertial:
        return Inertial(0.0, np.zeros(3), np.zeros((3, 3)))

    def moved(self, transform: FloatArray) -> Inertial:
        """The same body seen from a frame in which this one sits at ``transform``."""
        r = transform[:3, :3]
        return Inertial(self.mass, r @ self.com + transform[:3, 3], r @ self.inertia @ r.T)

    def turned(self, rotation: FloatArray) -> Inertial:
        """Expressed in a frame turned by ``rotation`` (``rotation^T`` applied to vectors)."""
        return Inertial(self.mass, rotation.T @ self.com, rotation.T @ self.inertia @ rotation)

    def __add__(self, other: Inertial) -> Inertial:
        mass = self.mass + other.mass
        if mass == 0.0:
            return Inertial(0.0, self.com, self.inertia + other.inertia)
        com = (self.mass * self.com + other.mass * other.com) / mass
        inertia = (
            self.inertia
            + other.inertia
            + _point_inertia(self.mass, self.com - com)
            + _point_inertia(other.mass, other.com - com)
        )
        return Inertial(mass, com, inertia)


def _point_inertia(mass: float, offset: FloatArray) -> FloatArray:
    return mass * (float(offset @ offset) * np.eye(3) - np.outer(offset, offset))


@dataclass(frozen=True)
class Joint:
    """One ``<joint>`` element as read, before the chain is assembled."""

    name: str
    kind: str
    parent: str
    child: str
    origin: FloatArray  # (4, 4) child-before-motion in parent link frame
    axis: FloatArray  # unit vector in the joint frame
    lower: float
    upper: float
    velocity: float
    effort: float
    mimic: str | None = None  # the joint this one follows, if it has <mimic joint=...>


def _matrix(value: Any, default: FloatArray) -> FloatArray:
    return default if value is None else np.asarray(value, dtype=float)


class ElementReader:
    """Reads one URDF document through yourdfpy into plain data, with errors that name the file."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.mimics: dict[str, str] = {}  # joint name -> the joint it mimics
        self.unphysical: list[str] = []  # links whose inertia breaks the triangle inequality
        self.collisions: dict[str, list[CollisionElement]] = {}  # link name -> its <collision>s

    def error(self, where: str, problem: str) -> RobotFileError:
        return RobotFileError(f"{self.source}: {where}: {problem}")

    def warn(self, message: str) -> None:
        warnings.warn(RobotFileWarning(f"{self.source}: {message}"), stacklevel=2)

    def warn_unphysical(self) -> None:
        """One warning for every link read whose inertia no rigid body can have."""
        if self.unphysical:
            shown = ", ".join(repr(n) for n in self.unphysical[:4])
            more = f" and {len(self.unphysical) - 4} more" if len(self.unphysical) > 4 else ""
            self.warn(
                f"the inertias of links {shown}{more} break the triangle inequality (I1 <= I2 + I3): "
                "placeholders? The dynamics use them as given"
            )

    # --- the document ---------------------------------------------------------------------------

    def robot(self, text: str) -> UrdfRobot:
        """yourdfpy's ``Robot`` for URDF text (links and joints in document order)."""
        import yourdfpy
        from lxml import etree

        # the text is handed over as UTF-8 bytes (lxml refuses str with an encoding declaration)
        parser = etree.XMLParser(remove_comments=True, remove_pis=True, encoding="utf-8")
        try:
            root = etree.fromstring(text.encode("utf-8"), parser)
        except etree.XMLSyntaxError as exc:
            raise RobotFileError(f"{self.source}: malformed XML: {exc.msg}") from None
        if root.tag != "robot":
            raise self.error(f"<{root.tag}>", "the document element must be <robot>")
        self._check_tree(root)
        self.mimics = {
            str(joint.get("name")): str(joint.find("mimic").get("joint", ""))
            for joint in root.findall("joint")
            if joint.find("mimic") is not None
        }
        self.collisions = read_collisions(root, self._floats, self.warn)
        etree.strip_elements(root, *IGNORED, with_tail=False)
        if root.get("name") is None:
            root.set("name", "")  # yourdfpy requires one; the reader names the model after the file
        try:
            return yourdfpy.URDF._parse_robot(xml_element=root)
        except Exception as exc:  # what yourdfpy reads was checked above: a safety net only
            raise self.error("<robot>", f"yourdfpy cannot read it: {type(exc).__name__}: {exc}") from None

    def _check_tree(self, root: Any) -> None:
        """Check (and complete) the text of what yourdfpy will read but does not check."""
        for link in root.findall("link"):
            name = link.get("name")
            if not name:
                raise self.error("<link>", "missing attribute 'name'")
            inertial = link.find("inertial")
            if inertial is None:
                continue
            where = f"link {name!r} <inertial>"
            self._check_origin(inertial, where)
            mass = inertial.find("mass")
            if mass is not None:
                self._floats(mass, "value", 1, None, f"{where} <mass>")
            tensor = inertial.find("inertia")
            if tensor is not None:
                for key in INERTIA_KEYS:
                    self._floats(tensor, key, 1, "0", f"{where} <inertia>")
                    if tensor.get(key) is None:
                        tensor.set(key, "0")  # yourdfpy's default for ixx, iyy and izz is 1
        for joint in root.findall("joint"):
            name = joint.get("name")
            if not name:
                raise self.error("<joint>", "missing attribute 'name'")
            where = f"joint {name!r}"
            for tag in ("parent", "child"):
                if joint.find(tag) is None:
                    raise self.error(where, f"missing <{tag} link=...>")
            self._check_origin(joint, where)
            axis = joint.find("axis")
            if axis is not None:
                self._floats(axis, "xyz", 3, "1 0 0", f"{where} <axis>")
            limit = joint.find("limit")
            if limit is not None:
                for key in LIMIT_KEYS:
                    self._number(limit, key, f"{where} <limit>")

    def _check_origin(self, element: Any, where: str) -> None:
        node = element.find("origin")
        if node is not None:
            for key in ("xyz", "rpy"):
                values = self._floats(node, key, 3, "0 0 0", f"{where} <origin>")
                limit = bounds.LENGTH_M if key == "xyz" else np.deg2rad(bounds.ANGLE_DEG)
                if np.abs(values).max() > limit:
                    unit = "m" if key == "xyz" else "rad"
                    raise self.error(f"{where} <origin>", f"{key} beyond +-{limit:g} {unit}")

    def _floats(
        self, element: Any, attribute: str, count: int, default: str | None, where: str
    ) -> FloatArray:
        text = element.get(attribute, default)
        if text is None:
            raise self.error(where, f"missing attribute {attribute!r}")
        try:
            values = np.array([float(v) for v in text.split()], dtype=float)
        except ValueError:
            raise self.error(where, f"{attribute}={text!r} is not a list of numbers") from None
        if values.shape != (count,):
            raise self.error(where, f"{attribute}={text!r}: expected {count} numbers")
        if not np.all(np.isfinite(values)):
            raise self.error(where, f"{attribute}={text!r} must be finite")
        return values

    def _number(self, element: Any, attribute: str, where: str) -> None:
        """An optional single number; infinite is allowed (a limit that is not set)."""
        text = element.get(attribute)
        if text is None:
            return
        try:
            value = float(text)
        except ValueError:
            raise self.error(where, f"{attribute}={text!r} is not a number") from None
        if np.isnan(value):
            raise self.error(where, f"{attribute}={text!r} is not a number")

    # --- yourdfpy's dataclasses as plain data -----------------------------------------------------

    def inertial(self, link: UrdfLink) -> Inertial:
        """A link's inertial in its link frame; massless without ``<inertial>``."""
        node = link.inertial
        if node is None:
            return Inertial.empty()
        where = f"link {link.name!r} <inertial>"
        if node.mass is None:
            raise self.error(where, "missing <mass>")
        try:
            mass = bounds.mass_kg(float(node.mass), "")
        except ValueError as exc:
            raise self.error(f"{where} <mass>", str(exc)) from None
        inertia = _matrix(node.inertia, np.zeros((3, 3)))  # None without <inertia>
        try:
            bounds.inertia_kg_m2(inertia, "")
        except ValueError as exc:
            raise self.error(f"{where} <inertia>", str(exc)) from None
        if bounds.breaks_triangle_inequality(inertia) and link.name not in self.unphysical:
            self.unphysical.append(link.name)
        return Inertial(mass, np.zeros(3), inertia).moved(_matrix(node.origin, np.eye(4)))

    def joint(self, joint: UrdfJoint, links: dict[str, UrdfLink]) -> Joint:
        """A yourdfpy ``Joint`` as plain data, with the checks yourdfpy does not make."""
        where = f"joint {joint.name!r}"
        kind = joint.type or ""
        if kind not in KNOWN_TYPES:
            raise self.error(where, f"unknown joint type {kind!r}")
        ends = []
        for tag, link in (("parent", joint.parent), ("child", joint.child)):
            if not link:
                raise self.error(where, f"missing <{tag} link=...>")
            if link not in links:
                raise self.error(where, f"<{tag}> names unknown link {link!r}")
            ends.append(link)
        axis = _matrix(joint.axis, np.array([1.0, 0.0, 0.0]))
        axis = axis / max(float(np.abs(axis).max()), 1e-300)  # scaled first: the norm of 1e308s overflows
        norm = float(np.linalg.norm(axis))
        if kind in MOVABLE and norm < 1e-9:
            raise self.error(f"{where} <axis>", "the axis has zero length")
        limit = joint.limit  # None without <limit>; each attribute None when absent

        def given(key: str, default: float) -> float:
            value = None if limit is None else getattr(limit, key)
            return default if value is None else float(value)

        # the URDF specification: lower and upper default to 0, and revolute and prismatic
        # joints must have a <limit>
        lower, upper = given("lower", 0.0), given("upper", 0.0)
        velocity, effort = given("velocity", np.inf), given("effort", np.inf)
        if kind == "continuous":
            lower, upper = -np.inf, np.inf
        elif kind in MOVABLE and limit is None:
            lower, upper = -np.inf, np.inf
            self.warn(f"{where}: a {kind} joint without <limit> (URDF requires one) is read as unlimited")
        elif kind in MOVABLE and lower == upper:
            self.warn(
                f"{where} <limit>: no range (lower = upper = {lower:g}; a bound not given is 0 in URDF)"
            )
        if lower > upper:
            raise self.error(f"{where} <limit>", f"lower {lower} > upper {upper}")
        return Joint(
            name=joint.name,
            kind=kind,
            parent=ends[0],
            child=ends[1],
            origin=_matrix(joint.origin, np.eye(4)),  # None without <origin>
            axis=axis / norm if norm > 0 else np.array([0.0, 0.0, 1.0]),
            lower=lower,
            upper=upper,
            velocity=velocity if velocity > 0 else np.inf,
            effort=effort if effort > 0 else np.inf,
            mimic=self.mimics.get(joint.name),
        )
