"""One function per ``baseplace`` command: load, compute (:mod:`baseplace.study`), print
(``reports``), draw."""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable

from .. import signals

#: command -> (module of this package, function): a command loads its own module only, so that
#: ``baseplace robots`` does not build the task file's schema or load the study layer
HANDLERS: dict[str, tuple[str, str]] = {
    "evaluate": ("evaluate_solve", "cmd_evaluate"),
    "solve": ("evaluate_solve", "cmd_solve"),
    "compare": ("compare", "cmd_compare"),
    "map": ("cost_map", "cmd_map"),
    "pareto": ("front", "cmd_pareto"),
    "report": ("report", "cmd_report"),
    "robots": ("robots", "cmd_robots"),
    "export-urdf": ("robots", "cmd_export_urdf"),
    "demo": ("compare", "cmd_demo"),
}


def run(args: argparse.Namespace) -> int:
    module, function = HANDLERS[args.command]
    with signals.deferred():  # the imports may build the task file's schema (see signals.deferred)
        handler: Callable[[argparse.Namespace], int] = getattr(
            importlib.import_module(f"{__name__}.{module}"), function
        )
    out = getattr(args, "out", None)
    if out is not None:
        from .shared import check_out  # loaded with every command that has --out

        check_out(out)
    return handler(args)
