"""Studies: what the command line computes, as functions over a :class:`PlacementProblem`.

Each returns plain result objects; nothing here prints, draws or parses arguments.

- :func:`run_method`: one search (:class:`Run`);
- :func:`compare`: the paper's Table 2 (:class:`Comparison` of :class:`Row`);
- :func:`cost_maps`: every criterion at every base (:class:`CostMaps`);
- :func:`improvement`: the designer's base against another (:class:`Improvement`);
- :func:`torque_profile`, :func:`arm_poses`, :func:`surface_slice`, :func:`task_points`: the data
  of every figure;
- :func:`check_reachable`, :func:`check_grid_size`: refuse a run that cannot succeed
  (:class:`InputError`);
- :func:`build_report`: everything the browser report shows (:class:`Report`), with
  :func:`cycle` (:class:`Cycle`), the arm along its cycle;
- :func:`connect` and :class:`Remote`: the exhaustive passes on a Dask cluster.
"""

from __future__ import annotations

from ..search.grid import DEFAULT_MAX_GRID
from .checks import REACH_SAMPLE, check_grid_size, check_reachable, sample_bases
from .cost_maps import CostMaps, cost_maps
from .cycle import Cycle, cycle
from .figure_data import (
    ArmPoses,
    Marker,
    SurfaceSlice,
    TorqueProfile,
    arm_poses,
    plane_axes,
    surface_slice,
    task_points,
    torque_profile,
)
from .fronts import OBJECTIVES, Front, non_dominated, pareto_front, parse_objectives
from .problem import InputError, PlacementProblem, Progress, quiet
from .remote import LOCAL, ReadAhead, Remote, connect, sweep_chunk
from .report_data import CostMap, MapSlice, Report, TableRow, build_report
from .searches import Run, method_label, run_method
from .summary import Improvement, cost_under, improvement
from .table import HUMAN, OPTIMUM, SEARCH, TABLE_GAMMAS, Comparison, Row, compare, table_criteria

__all__ = [
    "OBJECTIVES",
    "Front",
    "non_dominated",
    "pareto_front",
    "parse_objectives",
    "DEFAULT_MAX_GRID",
    "HUMAN",
    "LOCAL",
    "OPTIMUM",
    "REACH_SAMPLE",
    "SEARCH",
    "TABLE_GAMMAS",
    "ArmPoses",
    "CostMap",
    "Cycle",
    "MapSlice",
    "Report",
    "TableRow",
    "build_report",
    "cycle",
    "Comparison",
    "CostMaps",
    "Improvement",
    "InputError",
    "Marker",
    "PlacementProblem",
    "Progress",
    "ReadAhead",
    "Remote",
    "Row",
    "Run",
    "SurfaceSlice",
    "TorqueProfile",
    "arm_poses",
    "check_grid_size",
    "check_reachable",
    "compare",
    "connect",
    "cost_maps",
    "cost_under",
    "improvement",
    "method_label",
    "plane_axes",
    "quiet",
    "run_method",
    "sample_bases",
    "surface_slice",
    "sweep_chunk",
    "table_criteria",
    "task_points",
    "torque_profile",
]
