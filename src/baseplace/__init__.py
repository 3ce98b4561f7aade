"""baseplace: where to put an industrial arm's base so that its moves cost the least energy.

The names below load on first use, so that ``baseplace --help`` (and a Ctrl-C while it starts)
does not wait for the numerical stack.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"  # the sweep store records it

if TYPE_CHECKING:
    from .model.cell import Cell, Solid
    from .model.registry import BUILTIN_ROBOTS, load_robot
    from .model.robot import IKResult, RobotModel
    from .model.task import Criterion, Move, Task
    from .report import write_report
    from .study import (  # type: ignore[no-redef]
        PlacementProblem,
        build_report,
        compare,
        cost_maps,
        pareto_front,
        run_method,
    )

#: Each public name -> the module that defines it.
_HOMES = {
    "Cell": ".model.cell",
    "Solid": ".model.cell",
    "BUILTIN_ROBOTS": ".model.registry",
    "load_robot": ".model.registry",
    "IKResult": ".model.robot",
    "RobotModel": ".model.robot",
    "Criterion": ".model.task",
    "Move": ".model.task",
    "Task": ".model.task",
    "PlacementProblem": ".study",
    "compare": ".study",
    "cost_maps": ".study",
    "pareto_front": ".study",
    "run_method": ".study",
    "build_report": ".study",
    "write_report": ".report",
}

__all__ = [
    "BUILTIN_ROBOTS",
    "Cell",
    "Criterion",
    "IKResult",
    "Move",
    "PlacementProblem",
    "RobotModel",
    "Solid",
    "Task",
    "build_report",
    "compare",
    "cost_maps",
    "pareto_front",
    "load_robot",
    "run_method",
    "write_report",
]


def __getattr__(name: str) -> Any:
    if name in _HOMES:
        value = getattr(importlib.import_module(_HOMES[name], __name__), name)
        globals()[name] = value  # found once
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))
