"""One function per ``baseplace`` command: load, compute (:mod:`baseplace.study`), print
(``reports``), draw."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from .compare import cmd_compare, cmd_demo
from .cost_map import cmd_map
from .evaluate_solve import cmd_evaluate, cmd_solve
from .front import cmd_pareto
from .report import cmd_report
from .robots import cmd_export_urdf, cmd_robots
from .shared import check_out


def run(args: argparse.Namespace) -> int:
    handler: Callable[[argparse.Namespace], int] = {
        "evaluate": cmd_evaluate,
        "solve": cmd_solve,
        "compare": cmd_compare,
        "map": cmd_map,
        "pareto": cmd_pareto,
        "report": cmd_report,
        "robots": cmd_robots,
        "export-urdf": cmd_export_urdf,
        "demo": cmd_demo,
    }[args.command]
    check_out(getattr(args, "out", None))
    return handler(args)
