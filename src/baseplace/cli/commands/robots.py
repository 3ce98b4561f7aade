"""``baseplace robots`` (the built-in robots) and ``baseplace export-urdf``."""

from __future__ import annotations

import argparse
import sys

from ... import reports
from ...model.registry import BUILTIN_ROBOTS, load_robot
from ..output import emit


def cmd_robots(args: argparse.Namespace) -> int:
    records = []
    for name in sorted(BUILTIN_ROBOTS):
        robot = load_robot(name)
        records.append(
            {
                "name": name,
                "description": BUILTIN_ROBOTS[name][1],
                "joints": robot.n_joints,
                "joint_names": list(robot.joint_names),
                "energy_joints": [j + 1 for j in robot.energy_joints],
                "critic_joint": robot.critic_joint + 1,
                "configurations": list(robot.ik.labels),
            }
        )
    header = ("Name", "Description", "Joints")
    cells = [(str(r["name"]), str(r["description"]), str(r["joints"])) for r in records]
    emit(args, {"robots": records}, reports.format_table(header, cells, left=2))
    return 0


def cmd_export_urdf(args: argparse.Namespace) -> int:
    from ...io.files import atomic_write_text  # `robots` goes without the study layer they load
    from ...study import InputError

    if args.name not in BUILTIN_ROBOTS:
        raise InputError(
            "export-urdf",
            "NAME",
            f"unknown robot {args.name!r}: expected one of {', '.join(sorted(BUILTIN_ROBOTS))}",
        )
    try:
        from ...io import urdf
    except ImportError:
        raise InputError("export-urdf", "", "URDF export is not available in this installation") from None
    robot = load_robot(args.name)
    text = urdf.urdf_from_model(robot)
    as_file = text if text.endswith("\n") else text + "\n"
    if args.output:
        path = atomic_write_text(args.output, as_file)
        emit(args, {"robot": args.name, "file": str(path)}, f"Wrote {path}")
    elif args.json:
        print(reports.dumps({"robot": args.name, "urdf": text}))
    else:
        sys.stdout.write(as_file)
    return 0
