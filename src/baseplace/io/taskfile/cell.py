"""``cell:`` of a task file as a :class:`~baseplace.model.cell.Cell`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...kernels.spatial import rpy_to_matrix
from ...model.cell import Cell, Solid
from ..meshes import MeshReadError, read_mesh
from .errors import TaskFileError
from .schema import CellSpec, SelfCollisionSpec, SolidSpec


def build_cell(spec: CellSpec, name: str, folder: Path, links: tuple[str, ...]) -> Cell:
    """The cell a task file describes; mesh paths are relative to ``folder``; ``links`` are the
    robot's link names, which ``self_collision`` pairs must use.

    Raises
    ------
    TaskFileError
        Naming the field, for what the schema alone cannot see (e.g. two solids of one name).
    """
    solids: dict[str, list[Solid]] = {"obstacles": [], "keep_out": []}
    for group, specs in (("obstacles", spec.obstacles), ("keep_out", spec.keep_out)):
        for i, solid in enumerate(specs):
            where = f"cell.{group}[{i}]"
            try:
                solids[group].append(_solid(solid, folder, where))
            except ValueError as exc:
                raise TaskFileError(name, where, str(exc)) from None
    self_collision = spec.self_collision
    pairs = self_collision if isinstance(self_collision, SelfCollisionSpec) else SelfCollisionSpec()
    for key in ("ignore", "check"):
        for i, pair in enumerate(getattr(pairs, key)):
            for link in pair:
                if link not in links:
                    where = f"cell.self_collision.{key}[{i}]"
                    raise TaskFileError(
                        name, where, f"unknown link {link!r}; the links are {', '.join(links)}"
                    )
    try:
        return Cell(
            obstacles=tuple(solids["obstacles"]),
            keep_out=tuple(solids["keep_out"]),
            floor_z=spec.floor,
            clearance_m=spec.clearance,
            footprint_radius_m=0.0 if spec.base_footprint is None else spec.base_footprint.radius,
            self_collision=bool(self_collision),
            self_collision_ignore=tuple((a, b) for a, b in pairs.ignore),
            self_collision_check=tuple((a, b) for a, b in pairs.check),
        )
    except ValueError as exc:
        raise TaskFileError(name, "cell", str(exc)) from None


def _solid(spec: SolidSpec, folder: Path, where: str) -> Solid:
    rotation = rpy_to_matrix(np.deg2rad(spec.rpy_deg))
    if spec.box is not None:
        return Solid.box(spec.name, spec.box, spec.position, rotation)
    if spec.cylinder is not None:
        return Solid.cylinder(spec.name, spec.cylinder.radius, spec.cylinder.length, spec.position, rotation)
    if spec.sphere is not None:
        return Solid.sphere(spec.name, spec.sphere, spec.position)
    if where.startswith("cell.keep_out"):
        raise ValueError("a keep-out zone is a box, a cylinder or a sphere, not a mesh")
    if spec.mesh is None:  # the schema lets exactly one shape through
        raise ValueError("no shape given")
    path = Path(spec.mesh) if Path(spec.mesh).is_absolute() else folder / spec.mesh
    try:
        vertices, triangles, closed = read_mesh(path)
    except MeshReadError as exc:
        raise ValueError(f"mesh {spec.mesh}: {exc.reason}") from None
    if not closed:
        raise ValueError(
            f"mesh {spec.mesh} is not a closed surface (watertight): baseplace needs one to tell "
            "a link inside the solid from one outside; close it (e.g. in a mesh editor) or use boxes"
        )
    scale = 1.0 if spec.scale is None else spec.scale
    return Solid.mesh(spec.name, vertices * scale, triangles, spec.position, rotation)
