"""Text, table and JSON forms of evaluations and search results.

Records are plain dicts of floats, lists and strings (``None`` for a value that does not exist, such
as the energy of an infeasible base), so that ``json.dumps`` writes standard JSON. Angles a person
reads are in degrees (``yaw_deg``); everything else is SI.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .evaluation import Evaluation
from .model.robot import RobotModel
from .search import SearchResult


def jsonable(value: Any) -> Any:
    """Numpy scalars and arrays to Python numbers and lists; NaN and inf to None."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        f = float(value)
        return f if math.isfinite(f) else None
    return value


def dumps(document: Mapping[str, Any]) -> str:
    """One JSON document, indented, with NaN and inf written as null."""
    return json.dumps(jsonable(document), indent=2, allow_nan=False)


def base_record(base: Sequence[float] | np.ndarray) -> dict[str, Any]:
    """``{"base": [x, y, z], "yaw_deg": ...}`` (yaw only when the base has one)."""
    arr = np.asarray(base, dtype=float).ravel()
    out: dict[str, Any] = {"base": arr[:3].tolist()}
    if arr.size == 4:
        out["yaw_deg"] = float(np.rad2deg(arr[3]))
    return out


def format_base(base: Sequence[float] | np.ndarray) -> str:
    """``[0.51 0.81 0]`` (and ``yaw 30 deg``), the paper's way of writing O_B."""
    arr = np.asarray(base, dtype=float).ravel()
    if not np.all(np.isfinite(arr)):
        return "none found"
    text = "[" + " ".join(f"{v:.4g}" for v in _clean(arr[:3])) + "]"
    if arr.size == 4:
        text += f" yaw {np.rad2deg(arr[3]):.4g} deg"
    return text


def _clean(values: np.ndarray) -> np.ndarray:
    out = np.round(values, 10)
    out[out == 0] = 0.0  # no "-0"
    return out


def evaluation_record(ev: Evaluation, i: int, robot: RobotModel) -> dict[str, Any]:
    """Everything about base ``i`` of an evaluation, as JSON-ready data.

    Keys: base (and yaw_deg), feasible, reason, configuration, criterion, gamma, cost, energy_j,
    index_ed, absolute_work_j, joint_work_j (per joint: signed work summed over the moves [J]),
    joint_energy_j (per joint energy entering E_t [J]), move_work_j (per move, per joint [J]),
    peak_torque_nm (per joint), peak_rate_deg_s (per joint), critic_joint (1-based),
    critic_torque_nm, pacs_t, energy_joints (1-based), joint_names; with a cell, clearance_m (the
    smallest distance between a link and anything along the cycle), clearance_at_least (it is
    a lower bound) and nearest (where).
    """
    feasible = bool(ev.feasible[i])
    conf = int(ev.configuration[i])
    clearance = float(ev.clearance_m[i]) if ev.geometry_names else math.nan
    checked = (
        {}
        if math.isnan(clearance)
        else {
            "clearance_m": clearance,
            "clearance_at_least": bool(ev.clearance_at_least[i]),
            "nearest": ev.contact_text(i, "to"),
        }
    )
    return {
        **checked,
        **base_record(ev.bases[i]),
        "feasible": feasible,
        "reason": ev.reason_text(i, robot.joint_names),
        "configuration": ev.labels[conf] if conf >= 0 else None,
        "criterion": ev.criterion.kind,
        "gamma": ev.criterion.gamma,
        "cost": float(ev.cost[i]),
        "energy_j": float(ev.energy_j[i]),
        "index_ed": float(ev.index_ed[i]),
        "absolute_work_j": float(ev.absolute_work_j[i]),
        "joint_work_j": ev.move_work_j[i].sum(axis=0),
        "joint_energy_j": ev.joint_energy_j[i],
        "move_work_j": ev.move_work_j[i],
        "peak_torque_nm": ev.peak_torque_nm[i],
        "peak_rate_deg_s": np.rad2deg(ev.peak_rate[i]),
        "critic_joint": ev.critic_joint + 1,
        "critic_torque_nm": float(ev.critic_torque_nm[i]),
        "pacs_t": float(ev.pacs_t[i]),
        "energy_joints": [j + 1 for j in ev.energy_joints],
        "joint_names": list(robot.joint_names),
    }


def _num(value: float | None, digits: int = 4) -> str:
    if value is None or not math.isfinite(value):
        return "—"
    return f"{value:.{digits}f}"


def format_evaluation(record: Mapping[str, Any], title: str) -> str:
    """A readable block for one evaluated base."""
    return format_evaluations([record], [title])


def format_evaluations(records: Sequence[Mapping[str, Any]], titles: Sequence[str]) -> str:
    """Evaluated bases side by side, one column each (e.g. the human base beside the best found)."""
    first = records[0]
    ej = ", ".join(str(j) for j in first["energy_joints"])

    def column(r: Mapping[str, Any]) -> list[str]:
        base = format_base(list(r["base"]) + _yaw(r))
        if not r["feasible"]:
            return [base, "infeasible"]
        cells = [
            base,
            str(r["configuration"]),
            _num(r["index_ed"]),
            _num(r["energy_j"]),
            _num(r["absolute_work_j"]),
            _num(r["critic_torque_nm"]),
            f"{r['pacs_t']:.6g}",
        ]
        cells += [
            f"{_num(w)} / {_num(p, 1)} / {_num(v, 0)}"
            for w, p, v in zip(r["joint_work_j"], r["peak_torque_nm"], r["peak_rate_deg_s"], strict=True)
        ]
        return cells

    labels = [
        "O_B [m]",
        "configuration",
        f"index-ed [J] (joints {ej})",
        f"energy E_t [J] (joints {ej})",
        "absolute work [J]",
        f"max |tau_critic| [N m] (joint {first['critic_joint']})",
        f"PACS-T cost (gamma={first['gamma']:g})",
    ]
    labels += [
        f"joint {j + 1}: work [J] / peak |tau| [N m] / peak speed [deg/s]"
        for j in range(len(first["joint_work_j"]))
    ]
    columns = [column(r) for r in records]
    width = max(len(x) for x in labels)
    col_w = [max(len(t), *(len(c) for c in col)) for t, col in zip(titles, columns, strict=True)]
    lines = ["  ".join([" " * width, *(t.rjust(w) for t, w in zip(titles, col_w, strict=True))]).rstrip()]
    for i, label in enumerate(labels):
        cells = [col[i] if i < len(col) else "" for col in columns]
        if not any(cells):
            continue
        lines.append(
            "  ".join([label.ljust(width), *(c.rjust(w) for c, w in zip(cells, col_w, strict=True))])
        )
    for t, r in zip(titles, records, strict=True):
        if not r["feasible"]:
            lines.append(f"{t}: infeasible, {r['reason']}")
        elif "clearance_m" in r:
            where = f": {r['nearest']}" if r["nearest"] else ""
            bound = "at least " if r["clearance_at_least"] else ""
            lines.append(f"{t}: smallest clearance {bound}{r['clearance_m']:.3f} m{where}")
    return "\n".join(lines)


def _yaw(record: Mapping[str, Any]) -> list[float]:
    return [math.radians(record["yaw_deg"])] if "yaw_deg" in record else []


def search_record(result: SearchResult) -> dict[str, Any]:
    """A search's answer and cost: method, best_base (and best_yaw_deg), best_cost, evaluations,
    wall_s, iterations, history (best-so-far cost per iteration), message, success, seed,
    certificate (how the optimum is known) and, for ``auto``, why it chose its path."""
    base = base_record(result.best_base)
    out: dict[str, Any] = {
        "method": result.method,
        "best_base": base["base"],
        "best_cost": result.best_cost,
        "evaluations": result.evaluations,
        "wall_s": result.wall_s,
        "iterations": result.iterations,
        "history": result.history,
        "message": result.message,
        "success": result.success,
        "seed": result.seed,
        "certificate": result.certificate,
    }
    if "why" in result.info:
        out["why"] = result.info["why"]
    if "yaw_deg" in base:
        out["best_yaw_deg"] = base["yaw_deg"]
    return out


TABLE_HEADER = ("Strategy", "O_B [m]", "Index-ed", "Energy [J]", "max τ_critic [N·m]", "evals", "wall [s]")


def comparison_rows(rows: Sequence[Mapping[str, Any]]) -> list[tuple[str, ...]]:
    """Table cells from row records (see :func:`row_record`)."""
    cells: list[tuple[str, ...]] = []
    for r in rows:
        cells.append(
            (
                str(r["strategy"]),
                format_base(r["base"] + ([math.radians(r["yaw_deg"])] if "yaw_deg" in r else [])),
                _num(r["index_ed"]),
                _num(r["energy_j"]),
                _num(r["critic_torque_nm"]),
                f"{r['evaluations']:,}",
                f"{r['wall_s']:.2f}",
            )
        )
    return cells


def row_record(
    strategy: str,
    base: np.ndarray,
    ev: Evaluation | None,
    evaluations: int,
    wall_s: float,
    note: str,
    criterion: str,
) -> dict[str, Any]:
    """One row of the comparison table as data."""
    has = ev is not None and bool(ev.feasible[0])
    return {
        "strategy": strategy,
        "criterion": criterion,
        **base_record(base),
        "feasible": has,
        "index_ed": float(ev.index_ed[0]) if has and ev is not None else None,
        "energy_j": float(ev.energy_j[0]) if has and ev is not None else None,
        "critic_torque_nm": float(ev.critic_torque_nm[0]) if has and ev is not None else None,
        "configuration": ev.labels[int(ev.configuration[0])] if has and ev is not None else None,
        "evaluations": int(evaluations),
        "wall_s": float(wall_s),
        "note": note,
    }


def format_table(header: Sequence[str], cells: Sequence[Sequence[str]], left: int = 1) -> str:
    """A plain-text table: the first ``left`` columns left-aligned, the others right-aligned."""
    widths = [max(len(header[c]), *(len(row[c]) for row in cells)) for c in range(len(header))]

    def line(row: Sequence[str]) -> str:
        parts = [row[c].ljust(widths[c]) if c < left else row[c].rjust(widths[c]) for c in range(len(row))]
        return "  ".join(parts).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(header), rule, *(line(r) for r in cells)])
