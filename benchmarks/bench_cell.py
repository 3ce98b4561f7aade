"""What a cell costs the exhaustive search: every base of Example 3 and of the UR5e palletizing
example evaluated without a cell, with the example's own cell, and with a cell of ten primitives
(boxes, cylinders, spheres) plus the floor and self-collision, side by side in one run (the order
rotates each repeat, so that a noisy machine slows all alike), and with two meshes of 10,000
triangles added. Prints figures; asserts nothing.

    .venv/bin/python benchmarks/bench_cell.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np

from baseplace.evaluate import evaluate
from baseplace.io.taskfile import load_task_file
from baseplace.model.cell import Cell, Solid

ROOT = Path(__file__).resolve().parents[1]


def ten_primitives(centre: np.ndarray, reach_m: float) -> Cell:
    """Ten solids spread around the task at about the arm's reach, a floor, self-collision."""
    rng = np.random.default_rng(7)
    solids = []
    for i in range(10):
        angle = 2 * np.pi * i / 10
        at = centre + reach_m * np.array([np.cos(angle), np.sin(angle), 0.0]) + rng.uniform(-0.1, 0.1, 3)
        kind = ("box", "cylinder", "sphere")[i % 3]
        if kind == "box":
            solids.append(Solid.box(f"box{i}", rng.uniform(0.1, 0.3, 3), at))
        elif kind == "cylinder":
            solids.append(Solid.cylinder(f"cylinder{i}", 0.08, 1.0, at))
        else:
            solids.append(Solid.sphere(f"sphere{i}", 0.12, at))
    return Cell(obstacles=tuple(solids), floor_z=-0.05, clearance_m=0.01)


def two_meshes(centre: np.ndarray, reach_m: float) -> Cell:
    """The ten primitives' cell with two tori of 10,000 triangles each, between them at the
    arm's reach."""
    import trimesh

    cell = ten_primitives(centre, reach_m)
    tori = []
    for i, angle in enumerate((0.25 * np.pi, 1.25 * np.pi)):
        torus = trimesh.creation.torus(
            major_radius=0.3, minor_radius=0.08, major_sections=100, minor_sections=50
        )
        at = centre + np.array([reach_m * np.cos(angle), reach_m * np.sin(angle), 0.3])
        tori.append(Solid.mesh(f"torus{i}", torus.vertices, torus.faces, at))
    return dataclasses.replace(cell, obstacles=(*cell.obstacles, *tori))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    cases = [
        ("Example 3", "example3.yaml", "example3_cell.yaml", 1.6),
        ("UR5e palletizing", "ur5e_palletizing.yaml", "ur5e_palletizing.yaml", 0.8),
    ]
    print(f"median of {args.repeats} repeats, wall time of evaluate() over every base of the space")
    for title, plain_file, cell_file, reach in cases:
        tf = load_task_file(ROOT / "examples" / plain_file)
        cell_tf = load_task_file(ROOT / "examples" / cell_file)
        bases = tf.space.bases(tf.space.unravel(np.arange(tf.space.size)))
        centre = np.mean([m.goal[:3, 3] if m.is_pose else m.goal for m in tf.task.moves], axis=0)
        variants = {
            "no cell": dataclasses.replace(tf.task, cell=None),
            "the example's cell": cell_tf.task,
            "10 primitives + floor + self": dataclasses.replace(tf.task, cell=ten_primitives(centre, reach)),
            "... + two 10k-triangle meshes": dataclasses.replace(tf.task, cell=two_meshes(centre, reach)),
        }
        for task in variants.values():  # compile and warm up
            evaluate(tf.robot, task, bases[:64], tf.criterion)
        times: dict[str, list[float]] = {name: [] for name in variants}
        feasible: dict[str, int] = {}
        names = list(variants)
        for r in range(args.repeats):
            for name in names[r % len(names) :] + names[: r % len(names)]:
                start = time.perf_counter()
                ev = evaluate(tf.robot, variants[name], bases, tf.criterion)
                times[name].append(time.perf_counter() - start)
                feasible[name] = int(ev.feasible.sum())
        base_time = statistics.median(times["no cell"])
        print(f"\n{title}: {len(bases):,} bases")
        for name in names:
            t = statistics.median(times[name])
            print(
                f"  {name:32s} {t:6.2f} s  ({1e6 * t / len(bases):6.1f} us/base)  "
                f"{t / base_time:4.2f}x  feasible {feasible[name]:,}"
            )


if __name__ == "__main__":
    main()
