"""The cell check's geometry against independent references, on URDFs nobody here wrote.

* Kinematics: the world ends of every collision capsule of the UR5 and the Panda of
  ``example-robot-data``, by baseplace's compiled forward kinematics, against the same capsule
  carried by Pinocchio's frame of its URDF link (one constant offset per body, found at q = 0).
* Distances: :func:`baseplace.kernels.clearance.feature_distances` (capsule against the nearest
  box, sphere, cylinder or the floor, and capsule against capsule) against coal's distances between
  the same shapes, with coal's own capsule, box, sphere, cylinder and half-space.
* Meshes: each capsule baseplace makes of a URDF ``<collision>`` element must hold the element (its
  mesh as trimesh reads the file, placed by the element's origin and scale), so that a capsule
  clear of an obstacle proves the mesh clear: coal's mesh distances are never below the capsule's.

The URDF is read here with ElementTree and Pinocchio only; baseplace's URDF code builds the robot
under test and is used for nothing else but resolving a mesh file name (``resolve_mesh``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
import trimesh
from helpers import example_robot_data
from scipy.optimize import linear_sum_assignment

from baseplace.cell_check import CellCheck
from baseplace.io.urdf.collision import resolve_mesh
from baseplace.io.urdf.read import load_urdf
from baseplace.kernels.contact import FLOOR, NOTHING, body_poses, feature_distances
from baseplace.model.cell import Cell, Solid
from baseplace.model.collision import chain_arrays
from baseplace.model.robot import RobotModel

#: name: (URDF in example-robot-data, tip link)
ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8"),
}
N_CONFIGURATIONS = 50
#: coal distances above this count as separated (compared exactly), below minus this as touching
SEPARATED_M = 1e-6
#: what the tests found about how conservative the capsules are, for the report (not asserted)
CONSERVATIVENESS: dict[str, dict[str, float]] = {}


# --- the arm, and Pinocchio's model of the same URDF ---------------------------------------------


@dataclass(eq=False)
class Arm:
    name: str
    path: Path
    robot: RobotModel
    model: pin.Model
    configurations: np.ndarray  # (N, n), within the joint limits

    @cached_property
    def data(self) -> pin.Data:
        return self.model.createData()

    @cached_property
    def q_index(self) -> np.ndarray:
        """Where each of baseplace's joints (by URDF name) sits in Pinocchio's q."""
        ids = [self.model.getJointId(name) for name in self.robot.joint_names]
        assert all(i < self.model.njoints for i in ids), "a joint of the chain is not in Pinocchio's model"
        assert all(self.model.nqs[i] == 1 for i in ids)
        return np.array([self.model.idx_qs[i] for i in ids])

    def pin_frames(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Pinocchio's world pose (4, 4) of every frame, by name, at baseplace's joint vector q (the
        joints off the chain, the Panda's fingers, at zero as baseplace places them)."""
        full = pin.neutral(self.model)
        full[self.q_index] = q
        pin.framesForwardKinematics(self.model, self.data, full)
        return {f.name: self.data.oMf[i].homogeneous.copy() for i, f in enumerate(self.model.frames)}

    def body_poses(self, q: np.ndarray) -> np.ndarray:
        """baseplace's compiled pose (4, 4) of bodies 0..n at q, the base at the world's origin."""
        n = self.robot.chain.n_joints
        rotation, translation = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3))
        chain = chain_arrays(self.robot.chain)
        body_poses(*chain, np.eye(3), np.zeros(3), np.asarray(q, dtype=float), rotation, translation)
        poses = np.tile(np.eye(4), (n + 1, 1, 1))
        poses[:, :3, :3], poses[:, :3, 3] = rotation, translation
        return poses

    def capsule_ends(self, poses: np.ndarray) -> np.ndarray:
        """World ends (C, 2, 3) of the capsules on bodies at ``poses``."""
        caps = self.robot.collision
        r, t = poses[caps.body, :3, :3], poses[caps.body, :3, 3]
        a = np.einsum("cij,cj->ci", r, caps.a) + t
        b = np.einsum("cij,cj->ci", r, caps.b) + t
        return np.ascontiguousarray(np.stack([a, b], axis=1))

    def body_of_link(self, link: str) -> int:
        """baseplace's body that carries a URDF link: the first joint of the chain at or above the
        link's joint in Pinocchio's tree (0 for the base)."""
        joint = self.model.frames[self.model.getFrameId(link)].parentJoint
        while joint != 0 and self.model.names[joint] not in self.robot.joint_names:
            joint = self.model.parents[joint]
        return 0 if joint == 0 else self.robot.joint_names.index(self.model.names[joint]) + 1


@pytest.fixture(scope="module", params=list(ROBOTS))
def arm(request: pytest.FixtureRequest) -> Arm:
    relative, tip = ROBOTS[request.param]
    path = example_robot_data(relative)
    robot = load_urdf(path, tip=tip)
    assert robot.collision.source.startswith("capsules around the URDF"), robot.collision.source
    limits = robot.position_limits
    assert np.all(np.isfinite(limits))
    rng = np.random.default_rng(20260 + len(request.param))
    configurations = rng.uniform(limits[:, 0], limits[:, 1], size=(N_CONFIGURATIONS, robot.chain.n_joints))
    return Arm(request.param, path, robot, pin.buildModelFromUrdf(str(path)), configurations)


# --- coal shapes ----------------------------------------------------------------------------------


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def placement(pose: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(pose[:3, :3]), np.ascontiguousarray(pose[:3, 3]))


def coal_capsule(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[coal.CollisionGeometry, np.ndarray]:
    """coal's capsule (along its local z, centred) with world ends a, b, and its world pose."""
    pose = np.eye(4)
    pose[:3, 3] = 0.5 * (a + b)
    length = float(np.linalg.norm(b - a))
    if length < 1e-12:
        return coal.Sphere(radius), pose
    z = (b - a) / length
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    pose[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    return coal.Capsule(radius, length), pose


def coal_distance(
    g1: coal.CollisionGeometry, p1: np.ndarray, g2: coal.CollisionGeometry, p2: np.ndarray
) -> float:
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-10
    return float(coal.distance(g1, placement(p1), g2, placement(p2), request, coal.DistanceResult()))


def coal_collide(
    g1: coal.CollisionGeometry, p1: np.ndarray, g2: coal.CollisionGeometry, p2: np.ndarray
) -> bool:
    result = coal.CollisionResult()
    coal.collide(g1, placement(p1), g2, placement(p2), coal.CollisionRequest(), result)
    return bool(result.isCollision())


@dataclass(frozen=True)
class Obstacle:
    solid: Solid  # baseplace's
    shape: coal.CollisionGeometry  # coal's, built from the same full sizes
    pose: np.ndarray  # (4, 4)


def random_obstacle(
    rng: np.random.Generator, kind: str, centre: np.ndarray, scale: float, name: str
) -> Obstacle:
    """A box, sphere or cylinder of sizes up to ``scale`` [m] at ``centre``, turned at random."""
    pose = np.eye(4)
    pose[:3, 3] = centre
    if kind == "box":
        extents = rng.uniform(0.1, 1.0, 3) * scale
        pose[:3, :3] = random_rotation(rng)
        return Obstacle(Solid.box(name, extents, centre, pose[:3, :3]), coal.Box(extents), pose)
    if kind == "cylinder":
        radius, length = rng.uniform(0.05, 0.4) * scale, rng.uniform(0.1, 1.0) * scale
        pose[:3, :3] = random_rotation(rng)
        return Obstacle(
            Solid.cylinder(name, radius, length, centre, pose[:3, :3]), coal.Cylinder(radius, length), pose
        )
    radius = rng.uniform(0.05, 0.5) * scale
    return Obstacle(Solid.sphere(name, radius, centre), coal.Sphere(radius), pose)


def obstacles_near(rng: np.random.Generator, ends: np.ndarray, count: int) -> list[Obstacle]:
    """Obstacles about random points of the arm's capsules (world ends (C, 2, 3)): some hit it,
    some miss it, within about a metre."""
    out = []
    for i in range(count):
        c = rng.integers(len(ends))
        point = ends[c, 0] + rng.uniform() * (ends[c, 1] - ends[c, 0])
        kind = ("box", "sphere", "cylinder")[i % 3]
        out.append(random_obstacle(rng, kind, point + rng.normal(0.0, 0.25, 3), 0.5, f"{kind}{i}"))
    return out


def non_adjacent_pairs(body: np.ndarray) -> np.ndarray:
    pairs = [
        (i, j)
        for i in range(len(body))
        for j in range(i + 1, len(body))
        if abs(int(body[i]) - int(body[j])) >= 2
    ]
    return np.array(pairs, dtype=np.int64).reshape(-1, 2)


def kernel_distances(arm: Arm, ends: np.ndarray, cell: tuple) -> tuple[np.ndarray, np.ndarray]:
    caps = arm.robot.collision
    radius = np.array(caps.radius)
    on_floor = np.array(caps.arrays()[4])
    distance = np.full(len(caps) + len(cell[6]), np.nan)
    nearest = np.full(len(caps), 12345, dtype=np.int64)
    feature_distances(ends, radius, on_floor, cell, distance, nearest)
    return distance, nearest


def one_active(cell: tuple, o: int, pairs: np.ndarray) -> tuple:
    """The kernel's cell with only obstacle ``o`` active, no floor, and the given self pairs."""
    kind, size, rotation, position, active, _, _, *meshes = cell
    only = np.zeros_like(active)
    only[o] = True
    return (kind, size, rotation, position, only, np.nan, pairs, *meshes)


# --- 1. kinematics of the collision geometry -------------------------------------------------------


def urdf_joint_axes(path: Path) -> dict[str, np.ndarray]:
    root = ET.parse(path).getroot()
    out = {}
    for joint in root.findall("joint"):
        axis = joint.find("axis")
        text = "1 0 0" if axis is None else axis.get("xyz", "1 0 0")
        out[str(joint.get("name"))] = np.array(text.split(), dtype=float)
    return out


def test_capsule_kinematics_match_pinocchio(arm: Arm) -> None:
    """Each body's frame is its URDF link's frame turned so that its joint's axis is z (a constant
    offset found at q = 0), and the capsules' world ends by baseplace's FK equal the same capsules
    carried by Pinocchio's link frames at random configurations."""
    robot, caps = arm.robot, arm.robot.collision
    n = robot.chain.n_joints
    assert len(caps.body_names) == n + 1
    assert set(caps.body) == set(range(n + 1)), "every body has collision geometry"
    q0 = np.zeros(n)
    frames0, poses0 = arm.pin_frames(q0), arm.body_poses(q0)
    offset = np.array([np.linalg.inv(frames0[name]) @ poses0[b] for b, name in enumerate(caps.body_names)])
    # the offset is a pure turn that takes z onto the joint's URDF axis
    axes = urdf_joint_axes(arm.path)
    np.testing.assert_allclose(offset[:, :3, 3], 0.0, atol=1e-12)
    np.testing.assert_allclose(offset[0], np.eye(4), atol=1e-12)
    for i, joint in enumerate(robot.joint_names):
        axis = axes[joint] / np.linalg.norm(axes[joint])
        np.testing.assert_allclose(offset[i + 1, :3, 2], axis, atol=1e-12, err_msg=joint)
    links = [caps.body_names[b] for b in caps.body]
    local_a = np.concatenate([caps.a, np.ones((len(caps), 1))], axis=1)
    local_b = np.concatenate([caps.b, np.ones((len(caps), 1))], axis=1)
    worst_offset = worst_end = 0.0
    moved = np.zeros(len(caps))
    ends0 = arm.capsule_ends(poses0)
    for q in arm.configurations:
        frames, poses = arm.pin_frames(q), arm.body_poses(q)
        np.testing.assert_allclose(robot.forward_kinematics(q).frames, poses[1:], atol=1e-12)
        for b, name in enumerate(caps.body_names):
            drift = np.abs(np.linalg.inv(frames[name]) @ poses[b] - offset[b]).max()
            worst_offset = max(worst_offset, drift)
        ends = arm.capsule_ends(poses)
        carried = np.array([frames[link] @ offset[b] for link, b in zip(links, caps.body, strict=True)])
        pin_a = np.einsum("cij,cj->ci", carried, local_a)[:, :3]
        pin_b = np.einsum("cij,cj->ci", carried, local_b)[:, :3]
        worst_end = max(worst_end, np.abs(ends[:, 0] - pin_a).max(), np.abs(ends[:, 1] - pin_b).max())
        moved = np.maximum(moved, np.abs(ends - ends0).max(axis=(1, 2)))
    assert worst_offset < 1e-9, f"body frame offsets drift by {worst_offset:.3g}"
    assert worst_end < 1e-9, f"capsule ends differ from Pinocchio's by {worst_end:.3g} m"
    # the comparison means something: every moving capsule moved by centimetres at least
    assert np.all(moved[caps.body > 0] > 0.01), moved


# --- 2. distances against coal ------------------------------------------------------------------


def test_feature_distances_match_coal(arm: Arm) -> None:
    """Capsule-obstacle (the nearest of all as CellCheck hands the cell over, and each obstacle
    alone), capsule-floor and capsule-capsule distances of the kernel against coal: equal where
    coal sees separation, the same verdict where it sees contact; capsule-capsule equal in
    overlap too (both sides are the segments' distance less the radii). What each capsule nears
    is the obstacle or floor coal finds nearest, and the floor is never checked against the base."""
    caps = arm.robot.collision
    n_caps = len(caps)
    rng = np.random.default_rng(7)
    all_pairs = non_adjacent_pairs(caps.body)
    floor = coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)  # solid below z = 0, moved to floor_z
    errors: dict[str, list[float]] = {
        "nearest": [],
        "single": [],
        "floor": [],
        "self": [],
        "self_overlap": [],
    }
    penetrating_mismatch: list[str] = []
    counts = {
        "separated": 0,
        "penetrating": 0,
        "floor_nearest": 0,
        "floor_penetrating": 0,
        "self_touching": 0,
    }
    nearest_checked = 0
    self_pairs = None
    for k, q in enumerate(arm.configurations):
        ends = arm.capsule_ends(arm.body_poses(q))
        obstacles = obstacles_near(rng, ends, 6)
        floor_z = float(rng.uniform(-0.4, 0.3))
        cell = Cell(obstacles=tuple(o.solid for o in obstacles), floor_z=floor_z, self_collision=True)
        check = CellCheck(arm.robot, cell, "quintic", np.ones(1))
        if self_pairs is None:
            self_pairs = np.array(check.self_pairs)
            assert len(self_pairs) > 0
            assert {tuple(p) for p in self_pairs} <= {tuple(p) for p in all_pairs}
        np.testing.assert_array_equal(check.self_pairs, self_pairs)
        capsules = [coal_capsule(ends[c, 0], ends[c, 1], float(caps.radius[c])) for c in range(n_caps)]
        ref = np.array(
            [[coal_distance(*capsules[c], o.shape, o.pose) for o in obstacles] for c in range(n_caps)]
        )
        floor_pose = np.eye(4)
        floor_pose[2, 3] = floor_z
        ref_floor = np.array([coal_distance(*capsules[c], floor, floor_pose) for c in range(n_caps)])
        ref_pairs = np.array([coal_distance(*capsules[i], *capsules[j]) for i, j in all_pairs])
        where = {tuple(p): s for s, p in enumerate(all_pairs)}
        ref_self = ref_pairs[[where[tuple(p)] for p in self_pairs]]

        def compare(what: str, got: np.ndarray, want: np.ndarray, context: str) -> None:
            separated = want > SEPARATED_M
            errors[what] += list(np.abs(got - want)[separated])
            if what == "self":  # two capsules: both sides compute the same signed distance
                errors["self_overlap"] += list(np.abs(got - want)[~separated])
            for i in np.flatnonzero(want < -SEPARATED_M):
                if not got[i] < 0:
                    penetrating_mismatch.append(f"{context} #{i}: kernel {got[i]:.3g}, coal {want[i]:.3g}")
            for i in np.flatnonzero(~separated & (want >= -SEPARATED_M)):  # grazing
                if not got[i] < 2 * SEPARATED_M:
                    penetrating_mismatch.append(
                        f"{context} #{i} grazing: kernel {got[i]:.3g}, coal {want[i]:.3g}"
                    )

        # the cell as CellCheck hands it to the kernels: nearest of every obstacle and the floor
        distance, nearest = kernel_distances(arm, ends, check._kernel_cell)
        assert len(distance) == n_caps + len(self_pairs)
        with_floor = np.where(caps.body > 0, ref_floor, np.inf)
        want = np.minimum(ref.min(axis=1), with_floor)
        compare("nearest", distance[:n_caps], want, f"configuration {k} capsule")
        compare("self", distance[n_caps:], ref_self, f"configuration {k} self pair")
        # what each capsule nears, where the nearest is clear of the next
        options = np.concatenate([ref, with_floor[:, None]], axis=1)
        ranked = np.sort(options, axis=1)
        clear = (ranked[:, 0] > SEPARATED_M) & (ranked[:, 1] - ranked[:, 0] > 1e-4)
        codes = np.where(options.argmin(axis=1) == len(obstacles), FLOOR, options.argmin(axis=1))
        np.testing.assert_array_equal(nearest[clear], codes[clear], err_msg=f"configuration {k}")
        nearest_checked += int(clear.sum())
        counts["floor_nearest"] += int(np.sum(codes[clear] == FLOOR))
        counts["floor_penetrating"] += int(np.sum((ref_floor < -SEPARATED_M) & (caps.body > 0)))
        # the floor alone: every capsule but the base's
        kind, size, rotation, position, active = check._kernel_cell[:5]
        meshes = check._kernel_cell[7:]
        floor_only = (kind, size, rotation, position, np.zeros_like(active), floor_z, self_pairs[:0], *meshes)
        distance, nearest = kernel_distances(arm, ends, floor_only)
        moving = caps.body > 0
        compare("floor", distance[moving], ref_floor[moving], f"configuration {k} floor, capsule")
        assert np.all(np.isposinf(distance[~moving])) and np.all(nearest[~moving] == NOTHING)
        assert np.all(nearest[moving] == FLOOR)
        # each obstacle alone, and every pair of capsules on bodies that are not adjacent
        for o in range(len(obstacles)):
            distance, nearest = kernel_distances(arm, ends, one_active(check._kernel_cell, o, all_pairs))
            assert np.all(nearest == o)
            compare("single", distance[:n_caps], ref[:, o], f"configuration {k} obstacle {o} capsule")
            compare("self", distance[n_caps:], ref_pairs, f"configuration {k} pair")
        counts["separated"] += int(np.sum(ref > SEPARATED_M))
        counts["penetrating"] += int(np.sum(ref < -SEPARATED_M))
        counts["self_touching"] += int(np.sum(ref_pairs < -SEPARATED_M))
    assert not penetrating_mismatch, penetrating_mismatch[:10]
    for what, values in errors.items():
        assert values, what
        assert max(values) < 1e-6, f"{what}: kernel differs from coal by up to {max(values):.3g} m"
    # the interesting cases occur: hits and misses of every kind
    assert counts["separated"] > 500 and counts["penetrating"] > 200, counts
    assert counts["floor_nearest"] > 5 and counts["floor_penetrating"] > 20, counts
    assert counts["self_touching"] > 5 and len(errors["self"]) > 1000, counts
    assert nearest_checked > 0.2 * N_CONFIGURATIONS * n_caps, nearest_checked


# --- 3. capsules around the collision meshes --------------------------------------------------------


@dataclass(frozen=True)
class Element:
    """One ``<collision>`` of the URDF, read here: its link, its origin in the link's frame, its
    points (mesh vertices or box corners) in its own frame, and coal's shape of it."""

    link: str
    index: int
    origin: np.ndarray
    points: np.ndarray
    shape: coal.CollisionGeometry


def read_elements(path: Path) -> list[Element]:
    root = ET.parse(path).getroot()
    out = []
    for link in root.findall("link"):
        for index, node in enumerate(link.findall("collision")):
            origin = np.eye(4)
            placed = node.find("origin")
            if placed is not None:
                rpy = np.array(placed.get("rpy", "0 0 0").split(), dtype=float)
                origin[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
                origin[:3, 3] = np.array(placed.get("xyz", "0 0 0").split(), dtype=float)
            geometry = node.find("geometry")
            assert geometry is not None
            mesh, box = geometry.find("mesh"), geometry.find("box")
            if mesh is not None:
                file = resolve_mesh(str(mesh.get("filename")), path.parent)
                assert file is not None, mesh.get("filename")
                loaded = trimesh.load(str(file), force="mesh", process=False)
                scale = np.array(mesh.get("scale", "1 1 1").split(), dtype=float)
                points = np.asarray(loaded.vertices, dtype=float) * scale
                shape = coal.BVHModelOBBRSS()
                shape.beginModel(len(loaded.faces), len(points))
                shape.addVertices(points)
                shape.addTriangles(np.asarray(loaded.faces, dtype=np.int64))
                shape.endModel()
            elif box is not None:
                size = np.array(str(box.get("size")).split(), dtype=float)
                corners = np.array(
                    [[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float
                )
                points, shape = 0.5 * size * corners, coal.Box(size)
            else:
                raise NotImplementedError("only meshes and boxes are on these robots")
            out.append(Element(str(link.get("name")), index, origin, points, shape))
    return out


def segment_excess(points: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float) -> float:
    """How far the farthest point (P, 3) lies outside the capsule a-b of ``radius``."""
    d = b - a
    t = np.clip((points - a) @ d / max(float(d @ d), 1e-300), 0.0, 1.0)
    return float((np.linalg.norm(points - a - t[:, None] * d, axis=1) - radius).max())


def world_points(element: Element, frames: dict[str, np.ndarray]) -> np.ndarray:
    pose = frames[element.link] @ element.origin
    return element.points @ pose[:3, :3].T + pose[:3, 3]


def match_elements(arm: Arm, elements: list[Element]) -> list[int]:
    """The capsule of each element (-1 for none): on the element's link's body, one capsule per
    element, the assignment that leaves the fewest points outside at q = 0 (the capsules' order
    within a body is baseplace's business, so it is not relied on)."""
    caps = arm.robot.collision
    q0 = np.zeros(arm.robot.chain.n_joints)
    frames, ends = arm.pin_frames(q0), arm.capsule_ends(arm.body_poses(q0))
    match = [-1] * len(elements)
    for body in range(len(caps.body_names)):
        mine = [i for i, e in enumerate(elements) if arm.body_of_link(e.link) == body]
        theirs = np.flatnonzero(caps.body == body)
        excess = np.array(
            [
                [
                    segment_excess(world_points(elements[i], frames), *ends[c], float(caps.radius[c]))
                    for c in theirs
                ]
                for i in mine
            ]
        ).reshape(len(mine), len(theirs))
        # covering first (a point outside costs a lot), then the tightest
        rows, cols = linear_sum_assignment(1e6 * np.maximum(excess, 0.0) + excess)
        for r, c in zip(rows, cols, strict=True):
            match[mine[r]] = int(theirs[c])
    return match


@pytest.fixture(scope="module")
def elements(arm: Arm) -> tuple[list[Element], list[int]]:
    found = read_elements(arm.path)
    return found, match_elements(arm, found)


def test_capsules_hold_collision_meshes(arm: Arm, elements: tuple[list[Element], list[int]]) -> None:
    """One capsule per ``<collision>`` element, on its link's body, and every vertex of every
    collision mesh (every corner of every box) inside its capsule, at q = 0 and at random
    configurations; the capsule no larger than it needs (its farthest point on the surface)."""
    found, match = elements
    caps = arm.robot.collision
    assert sum(1 for e in found if isinstance(e.shape, coal.BVHModelOBBRSS)) >= 7, "the meshes were read"
    per_body = np.bincount([arm.body_of_link(e.link) for e in found], minlength=len(caps.body_names))
    np.testing.assert_array_equal(per_body, np.bincount(caps.body, minlength=len(caps.body_names)))
    assert -1 not in match and len(set(match)) == len(found), match
    outside, snug = [], []
    for k, q in enumerate([np.zeros(arm.robot.chain.n_joints), *arm.configurations[:10]]):
        frames, ends = arm.pin_frames(q), arm.capsule_ends(arm.body_poses(q))
        for e, c in zip(found, match, strict=True):
            excess = segment_excess(world_points(e, frames), ends[c, 0], ends[c, 1], float(caps.radius[c]))
            if excess > 1e-9:
                outside.append(f"configuration {k}, {e.link} <collision> {e.index + 1}: {excess:.3g} m out")
            snug.append(excess)
    assert not outside, outside[:10]
    # not loose for nothing: each element's farthest point lies on its capsule's surface
    assert np.max(np.abs(snug)) < 1e-6, "a capsule is larger than its element needs"


def test_mesh_distances_bound_capsule_distances(arm: Arm, elements: tuple[list[Element], list[int]]) -> None:
    """For random obstacles near the meshes, coal's distance of the real mesh is never below the
    kernel's distance of its capsule, and a mesh that touches an obstacle has a capsule that does."""
    found, match = elements
    assert -1 not in match
    rng = np.random.default_rng(11)
    none = np.zeros((0, 2), dtype=np.int64)
    below, missed = [], []
    slack, slack_distance, touching, near, caught = [], [], 0, 0, 0
    for k, q in enumerate(arm.configurations):
        frames, ends = arm.pin_frames(q), arm.capsule_ends(arm.body_poses(q))
        obstacles = []
        for i in range(8):
            e = found[rng.integers(len(found))]
            points = world_points(e, frames)
            centre = points[rng.integers(len(points))] + rng.normal(0.0, 0.08, 3)
            obstacles.append(random_obstacle(rng, ("box", "sphere", "cylinder")[i % 3], centre, 0.2, f"o{i}"))
        cell = Cell(obstacles=tuple(o.solid for o in obstacles), self_collision=False)
        kernel_cell = CellCheck(arm.robot, cell, "quintic", np.ones(1))._kernel_cell
        for o, obstacle in enumerate(obstacles):
            capsule_distance = kernel_distances(arm, ends, one_active(kernel_cell, o, none))[0]
            for e, c in zip(found, match, strict=True):
                pose = frames[e.link] @ e.origin
                mesh_distance = coal_distance(e.shape, pose, obstacle.shape, obstacle.pose)
                hit = coal_collide(e.shape, pose, obstacle.shape, obstacle.pose)
                mine = float(capsule_distance[c])
                what = f"configuration {k}, {e.link} <collision> {e.index + 1}, {obstacle.solid.name}"
                if hit or mesh_distance <= 0.0:
                    touching += 1
                    if not mine <= 1e-9:
                        missed.append(f"{what}: mesh touches, capsule at {mine:.3g} m")
                elif mesh_distance > SEPARATED_M:
                    if mesh_distance < mine - 1e-6:
                        below.append(f"{what}: mesh {mesh_distance:.6g} m, capsule {mine:.6g} m")
                    if mine > 0:
                        slack.append(mesh_distance - mine)
                        slack_distance.append(mesh_distance)
                    else:
                        caught += 1  # the capsule touches, the mesh does not: the price of capsules
                    near += mesh_distance < 0.05
    assert not below, below[:10]
    assert not missed, missed[:10]
    assert touching > 100 and near > 100 and caught > 20 and len(slack) > 1000, (
        touching,
        near,
        caught,
        len(slack),
    )
    slack_near = [x for x, d in zip(slack, slack_distance, strict=True) if d < 0.05]
    CONSERVATIVENESS[arm.name] = {
        "separated": len(slack),
        "median_m": float(np.median(slack)),
        "max_m": float(np.max(slack)),
        "separated_within_5cm": len(slack_near),
        "median_within_5cm_m": float(np.median(slack_near)),
        "max_within_5cm_m": float(np.max(slack_near)),
        "mesh_touching": touching,
        "only_capsule_touching": caught,
    }
    print(f"\n{arm.name}: mesh distance - capsule distance: {CONSERVATIVENESS[arm.name]}")
