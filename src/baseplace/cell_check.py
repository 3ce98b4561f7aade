"""The cell's part of the evaluator: the pedestal against keep-out zones and obstacles before
anything else, and every move of a cycle against obstacles, the floor and the arm itself after
the rated limits (:mod:`baseplace.kernels.clearance`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .kernels.chain import PRISMATIC, FloatArray
from .kernels.clearance import DEPTH, cycles_clearance, motion_weights
from .kernels.contact import FLOOR, NOTHING, SELF, CellArrays, pedestal_contacts
from .kernels.mesh import join_trees
from .kernels.trajectories import normalised_path
from .model.cell import Cell, Solid
from .model.collision import Capsules, chain_arrays, self_collision_pairs
from .model.robot import RobotModel


@dataclass(frozen=True)
class Contacts:
    """What the cycle of each (base, configuration) pair comes nearest to, shape (P,) each.

    ``link`` and ``other`` index :attr:`CellCheck.names`; ``distance_m`` is the smallest distance
    sampled (the contact's, for a hit); +inf and -1 when nothing is within reach; ``at_least``
    where it is a lower bound (further than :data:`~baseplace.kernels.clearance.EXACT_BAND_M`
    beyond the clearance).
    """

    hit: NDArray[np.bool_]
    distance_m: FloatArray
    link: NDArray[np.int64]
    other: NDArray[np.int64]
    move: NDArray[np.int64]
    time_s: FloatArray
    at_least: NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class CellCheck:
    """A cell prepared for one robot and task profile."""

    robot: RobotModel
    cell: Cell
    profile: str
    durations_s: FloatArray

    @cached_property
    def capsules(self) -> Capsules:
        return self.robot.collision

    @cached_property
    def names(self) -> tuple[str, ...]:
        """Everything a contact can name: the links, the obstacles, the keep-out zones, the floor."""
        solids = (*self.cell.obstacles, *self.cell.keep_out)
        return (*self.capsules.body_names, *(s.name for s in solids), "floor")

    @property
    def self_pairs(self) -> NDArray[np.int64]:
        return _self_pairs(self.robot, self.cell)

    @property
    def _meshes(self) -> tuple[Any, ...]:
        return _meshes(self.cell)

    def _arrays(self, solids: tuple[Solid, ...]) -> CellArrays:
        """The kernels' cell of ``solids`` (the obstacles, or the obstacles and keep-out zones)."""
        kind, size, rotation, position = self.cell.arrays(solids)
        floor = np.nan if self.cell.floor_z is None else float(self.cell.floor_z)
        root, vertices, triangles, tree = self._meshes
        active = np.ones(len(kind), dtype=np.bool_)
        return (
            kind,
            size,
            rotation,
            position,
            active,
            floor,
            self.self_pairs,
            root[: len(solids)],
            vertices,
            triangles,
            tree,
        )

    @cached_property
    def _kernel_cell(self) -> CellArrays:
        return self._arrays(self.cell.obstacles)

    @cached_property
    def _reach(self) -> tuple[FloatArray, float]:
        caps, chain, limits = self.capsules, self.robot.chain, self.robot.position_limits
        travel = np.where(
            chain.joint_type == PRISMATIC, np.nan_to_num(np.abs(limits), posinf=0.0).max(-1), 0.0
        )
        return motion_weights(
            chain.joint_translation,
            chain.joint_type,
            caps.body,
            caps.a,
            caps.b,
            caps.radius,
            travel,
            self.self_pairs,
        )

    @cached_property
    def _margin(self) -> FloatArray:
        """Touching distance per feature: the clearance against the cell; zero between links,
        whose capsules already enclose them and sit close by design at the joints."""
        n_capsules, n_pairs = len(self.capsules), len(self.self_pairs)
        return np.concatenate([np.full(n_capsules, self.cell.clearance_m), np.zeros(n_pairs)])

    @cached_property
    def _progress(self) -> FloatArray:
        s, _, _ = normalised_path(self.profile, np.linspace(0.0, 1.0, 2**DEPTH + 1))
        return np.ascontiguousarray(s)

    @property
    def checks_cycle(self) -> bool:
        """Whether there is anything for a moving link to hit."""
        return bool(self.cell.obstacles) or self.cell.floor_z is not None or len(self.self_pairs) > 0

    def pedestal(self, bases: FloatArray) -> NDArray[np.int64]:
        """Per base (N, d): index into :attr:`names` of the keep-out zone or obstacle its pedestal
        enters, or -1."""
        cell = self.cell
        solids = (*cell.obstacles, *cell.keep_out)
        if not solids:
            return np.full(len(bases), -1, dtype=np.int64)
        margin = np.array([cell.clearance_m] * len(cell.obstacles) + [0.0] * len(cell.keep_out))
        hit = pedestal_contacts(
            np.ascontiguousarray(bases, dtype=float), cell.footprint_radius_m, self._arrays(solids), margin
        )
        return np.where(hit >= 0, hit + len(self.capsules.body_names), -1)

    def cycles(self, bases: FloatArray, q_start: FloatArray, delta: FloatArray) -> Contacts:
        """Check the cycles of P (base, configuration) pairs: bases (P, d), joint starts and
        travels of every move (P, M, n)."""
        reach, reach_m = self._reach
        chain, caps = chain_arrays(self.robot.chain), self.capsules.arrays()
        hit, distance, capsule, code, move, u, bound = cycles_clearance(
            np.ascontiguousarray(bases, dtype=float),
            np.ascontiguousarray(q_start, dtype=float),
            np.ascontiguousarray(delta, dtype=float),
            self._progress,
            reach,
            self._margin,
            chain,
            caps,
            self._kernel_cell,
            reach_m,
        )
        near = code != NOTHING
        body = self.capsules.body
        link = np.where(near, body[np.maximum(capsule, 0)], -1)
        n_bodies = len(self.capsules.body_names)
        other = np.select(
            [~near, code == FLOOR, code <= SELF],
            [-1, len(self.names) - 1, body[np.clip(SELF - code, 0, len(body) - 1)]],
            n_bodies + code,
        )
        time_s = np.where(near, u * self.durations_s[np.maximum(move, 0)], np.nan)
        move = np.where(near, move, -1)
        link, other = link.astype(np.int64), other.astype(np.int64)
        return Contacts(hit, distance, link, other, move, time_s, bound)


# what a cell needs prepared once, not at every evaluation (a sweep evaluates step by step)
@lru_cache(maxsize=16)
def _self_pairs(robot: RobotModel, cell: Cell) -> NDArray[np.int64]:
    if not cell.self_collision:
        return np.zeros((0, 2), dtype=np.int64)
    return self_collision_pairs(
        robot.chain,
        robot.collision,
        robot.position_limits,
        cell.self_collision_ignore,
        cell.self_collision_check,
    )


@lru_cache(maxsize=16)
def _meshes(cell: Cell) -> tuple[Any, ...]:
    """Every mesh solid's tree, joined: each solid's root node (-1 for the primitives), vertices,
    triangles, tree (:func:`~baseplace.kernels.mesh.join_trees`)."""
    solids = (*cell.obstacles, *cell.keep_out)
    roots, vertices, triangles, tree = join_trees(
        [(s.vertices, s.triangles) for s in solids if s.kind == "mesh"]
    )
    root = np.full(len(solids), -1, dtype=np.int64)
    root[[i for i, s in enumerate(solids) if s.kind == "mesh"]] = roots
    return root, vertices, triangles, tree
