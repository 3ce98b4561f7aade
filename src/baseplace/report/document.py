"""The data the report shows, as one JSON-ready document (``report.json`` beside the page)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import reports
from ..kernels.reasons import Reason
from ..study.cycle import Cycle
from ..study.report_data import CostMap, Report


def report_document(report: Report) -> dict[str, Any]:
    """Everything on the page as plain data: ``task``, ``recommended`` (its base, configuration,
    cost, who found it, the saving against the designer's base in the criterion's unit and in %,
    peak torque and rate shares of the ratings), ``human`` and ``best`` (every criterion, as
    ``baseplace evaluate`` gives them), ``warnings``, ``table``, ``search`` (as ``solve --json``),
    ``cost_map`` (None when there is none, and ``map_note`` why) and ``cycles``."""
    problem, robot = report.problem, report.problem.robot
    rec = report.recommended
    return {
        "task": {
            "file": problem.source,
            "robot": robot.name,
            "moves": len(problem.task.moves),
            "search_space": problem.space.describe(),
            "search_bases": problem.space.size,
            "criterion": report.criterion.kind,
            "gamma": report.criterion.gamma,
            "unit": report.criterion.unit,
        },
        "recommended": {
            **reports.base_record(rec.bases[0]),
            "configuration": rec.labels[int(rec.configuration[0])],
            "cost": float(rec.cost[0]),
            "found_by": report.recommended_by,
            "saving": report.saving.saving,
            "saving_percent": report.saving.saving_percent,
            "peak_torque_share": report.torque_share,
            "peak_rate_share": report.speed_share,
        },
        "human": reports.evaluation_record(report.human, 0, robot),
        "best": reports.evaluation_record(rec, 0, robot),
        "warnings": report.warnings,
        "table": [
            {
                "strategy": r.strategy,
                **reports.base_record(r.base),
                "cost": r.cost,
                "evaluations": r.evaluations,
                "wall_s": r.wall_s,
                "note": r.note,
            }
            for r in report.rows
        ],
        "search": reports.search_record(report.search.result),
        "cost_map": None if report.cost_map is None else _cost_map(report.cost_map),
        "map_note": report.map_note,
        "cycles": [_cycle(c) for c in report.cycles],
    }


def _cost_map(cm: CostMap) -> dict[str, Any]:
    return {
        "axes": [cm.names[a] for a in cm.axes],
        "values_a": cm.values_a,
        "values_b": cm.values_b,
        "stride": cm.stride,
        "held": [cm.names[i] for i in cm.held_axes],
        "optimum_slice": cm.optimum_slice,
        "slices_in_space": cm.slices_in_space,
        "reasons": {int(r): r.text for r in Reason},
        "slices": [
            {
                "label": s.label,
                "held": [
                    float(np.rad2deg(v)) if cm.names[i] == "yaw" else v
                    for i, v in zip(cm.held_axes, s.held, strict=True)
                ],
                "cost": s.cost,
                "reason": s.reason,
            }
            for s in cm.slices
        ],
    }


def _cycle(c: Cycle) -> dict[str, Any]:
    return {
        "label": c.label,
        **reports.base_record(c.base),
        "configuration": c.configuration,
        "time_s": c.time_s,
        "move": c.move,
        "q": c.q,
        "qd": c.qd,
        "torque_nm": c.torque_nm,
        "power_w": c.power_w,
        "tool_xyz": c.tool_xyz,
    }
