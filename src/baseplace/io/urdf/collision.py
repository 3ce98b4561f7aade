"""A URDF's ``<collision>`` elements as capsules fixed in the chain's bodies.

Each element becomes one capsule that holds it (:func:`~baseplace.model.collision.primitive_capsule`
for boxes, cylinders and spheres; :func:`~baseplace.model.collision.bounding_capsule` of a mesh's
vertices, read with trimesh). Mesh files are found as ROS does: ``package://NAME/rest`` in a folder
``NAME`` above the URDF (or beside one), ``file://`` and plain paths relative to the URDF. A link
whose mesh cannot be read keeps no geometry from it, with a warning; a body left with none gets
the skeleton's capsule.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...kernels.chain import FloatArray
from ...kernels.spatial import homogeneous, rpy_to_matrix
from ...model.cell import Solid
from ...model.collision import bounding_capsule, primitive_capsule
from ...model.drawing import convex_outline
from ..meshes import read_mesh

Capsule = tuple[FloatArray, FloatArray, float]
#: A collision element's surface for drawing: vertices (V, 3) in the capsule's frame, triangles.
Outline = tuple[FloatArray, NDArray[np.int64]]
#: Segments around the drawn surface of a cylinder or a sphere.
OUTLINE_SEGMENTS = 12


def resolve_mesh(filename: str, urdf_folder: Path | None) -> Path | None:
    """The file a URDF mesh name points to, or None when it cannot be found."""
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        for folder in () if urdf_folder is None else (urdf_folder, *urdf_folder.parents):
            if folder.name == package and (folder / rest).is_file():
                return folder / rest
            if (folder / package / rest).is_file():
                return folder / package / rest
        return None
    path = Path(filename)
    if not path.is_absolute() and urdf_folder is not None:
        path = urdf_folder / path
    return path if path.is_file() else None


def mesh_vertices(path: Path, scale: Any) -> FloatArray:
    """The vertices of a mesh file (V, 3) [m], scaled."""
    vertices, _, _ = read_mesh(path)
    factor = np.ones(3) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (3,))
    return np.asarray(vertices * factor, dtype=np.float64)


@dataclass(frozen=True)
class CollisionElement:
    """One ``<collision>`` of a link: its origin in the link frame (4, 4) and its geometry
    (``kind`` one of box, cylinder, sphere, mesh; ``values`` the URDF's numbers; a mesh's file)."""

    origin: FloatArray
    kind: str
    values: FloatArray
    filename: str = ""


_GEOMETRY = {
    "box": ("size", 3),
    "cylinder": ("radius length", 1),
    "sphere": ("radius", 1),
    "mesh": ("scale", 3),
}


def read_collisions(root: Any, floats: Any, warn: Any) -> dict[str, list[CollisionElement]]:
    """The ``<collision>`` elements of every link of a URDF tree (lxml), by link name. One that
    cannot be read is left out with a warning: a flaw there must not reject a robot whose
    dynamics are fine."""
    out: dict[str, list[CollisionElement]] = {}
    for link in root.findall("link"):
        name = str(link.get("name"))
        for i, node in enumerate(link.findall("collision")):
            where = f"link {name!r} <collision> {i + 1}"
            try:
                out.setdefault(name, []).append(_element(node, floats, where))
            except Exception as exc:  # the reader's own error for a bad number, or a missing part
                warn(f"{where} left out: {exc}")
    return out


def _element(node: Any, floats: Any, where: str) -> CollisionElement:
    origin = np.eye(4)
    placed = node.find("origin")
    if placed is not None:
        xyz = floats(placed, "xyz", 3, "0 0 0", f"{where} <origin>")
        rpy = floats(placed, "rpy", 3, "0 0 0", f"{where} <origin>")
        origin = homogeneous(rpy_to_matrix(rpy), xyz)
    geometry = node.find("geometry")
    shapes = [] if geometry is None else [g for g in geometry if g.tag in _GEOMETRY]
    if len(shapes) != 1:
        raise ValueError("expected one <box>, <cylinder>, <sphere> or <mesh> in <geometry>")
    shape = shapes[0]
    if shape.tag == "mesh":
        text = shape.get("scale")
        scale = np.ones(3) if text is None else np.broadcast_to(np.array(text.split(), dtype=float), (3,))
        return CollisionElement(origin, "mesh", np.array(scale, dtype=float), str(shape.get("filename", "")))
    if shape.tag == "cylinder":
        values = [floats(shape, key, 1, None, f"{where} <cylinder>")[0] for key in ("radius", "length")]
    else:
        attribute, count = _GEOMETRY[shape.tag]
        values = list(floats(shape, attribute, count, None, f"{where} <{shape.tag}>"))
    if not all(v > 0 for v in values):
        raise ValueError(f"<{shape.tag}> sizes must be positive")
    return CollisionElement(origin, shape.tag, np.array(values, dtype=float))


def link_capsules(
    elements: list[CollisionElement],
    link: str,
    frame: FloatArray,
    urdf_folder: Path | None,
    missing: list[str],
) -> list[tuple[Capsule, Outline]]:
    """Capsules of a link's collision elements, in the frame the link sits in at ``frame`` (4, 4),
    each with the element's surface for drawing (:func:`primitive_outline`, or a mesh's convex
    outline). A mesh that cannot be found or read is left out and described in ``missing``."""
    out: list[tuple[Capsule, Outline]] = []
    for element in elements:
        try:
            if element.kind == "mesh":
                path = resolve_mesh(element.filename, urdf_folder)
                if path is None:
                    missing.append(f"{link} ({element.filename}: not found)")
                    continue
                vertices = mesh_vertices(path, element.values)
                a, b, r = bounding_capsule(vertices)
                outline = convex_outline(vertices)
            else:
                a, b, r = primitive_capsule(element.kind, element.values)
                outline = primitive_outline(element.kind, element.values)
        except Exception as exc:  # whatever the mesh library raises for a file it cannot read
            missing.append(f"{link} ({element.filename}: {type(exc).__name__}: {exc})")
            continue
        placed = frame @ element.origin
        turn, shift = placed[:3, :3], placed[:3, 3]
        out.append(((turn @ a + shift, turn @ b + shift, r), (outline[0] @ turn.T + shift, outline[1])))
    return out


def primitive_outline(kind: str, values: FloatArray) -> Outline:
    """The surface of a URDF box (full sizes), cylinder (radius, length) or sphere (radius) about its
    own origin."""
    origin = np.zeros(3)
    if kind == "box":
        solid = Solid.box("box", values, origin)
    elif kind == "cylinder":
        solid = Solid.cylinder("cylinder", float(values[0]), float(values[1]), origin)
    else:
        solid = Solid.sphere("sphere", float(values[0]), origin)
    return solid.surface(OUTLINE_SEGMENTS)
