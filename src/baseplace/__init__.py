"""baseplace: where to put an industrial arm's base so that its moves cost the least energy."""

__version__ = "0.1.0"  # before the imports: the sweep store records it

from .model.registry import BUILTIN_ROBOTS, load_robot
from .model.robot import IKResult, RobotModel
from .model.task import Criterion, Move, Task
from .study import PlacementProblem, compare, cost_maps, run_method

__all__ = [
    "BUILTIN_ROBOTS",
    "Criterion",
    "IKResult",
    "Move",
    "PlacementProblem",
    "RobotModel",
    "Task",
    "compare",
    "cost_maps",
    "load_robot",
    "run_method",
]
