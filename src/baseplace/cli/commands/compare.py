"""``baseplace compare`` (the paper's Table 2 with notes and figures) and ``baseplace demo``."""

from __future__ import annotations

import argparse
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

from ... import reports, study
from ...io.files import atomic_write_text
from ...io.taskfile import TaskFile, TaskFileError, parse_task_text
from ..output import Progress, emit
from .figures import compare_figures
from .report import report_and_print
from .shared import (
    check_reachable,
    files_text,
    load,
    make_progress,
    out_dir,
    search_settings,
    sweep_folder,
    task_line,
    task_summary,
    write_json,
)

DEMO_EXAMPLE = "example3.yaml"


def cmd_compare(args: argparse.Namespace) -> int:
    tf = load(args)
    return compare_and_report(args, tf, out_dir(args))


def compare_and_report(args: argparse.Namespace, tf: TaskFile, out: Path | None) -> int:
    problem = tf.problem
    check_reachable(args, problem, tf.criterion.with_kind("index-ed"))
    current: list[Progress] = []

    def progress(label: str) -> Progress:
        if current:
            current[-1].done()
        current.append(make_progress(args, label))
        return current[-1]

    # the exhaustive pass streams into OUT/compare.sweep (run again after a stop, it resumes), or
    # without --out a temporary folder: memory stays bounded whatever the space's size
    with study.connect(getattr(args, "dask", None)) as remote, sweep_folder(out, "compare.sweep") as store:
        comparison = study.compare(
            problem,
            **search_settings(args, tf),
            max_grid=args.max_grid,
            progress=progress,
            remote=remote,
            store=store,
        )
        if current:
            current[-1].done()
    rows = [
        reports.row_record(
            r.strategy, r.base, r.evaluation, r.evaluations, r.wall_s, r.note, r.criterion.label
        )
        for r in comparison.rows
    ]
    notes = _compare_notes(tf, rows, comparison)
    document: dict[str, Any] = {
        "task": task_summary(tf),
        "rows": rows,
        "runs": [reports.search_record(r.result) for r in comparison.runs],
        "notes": notes,
    }
    table = reports.format_table(reports.TABLE_HEADER, reports.comparison_rows(rows))
    text = "\n".join([task_line(tf), "", table, "", *(f"- {n}" for n in notes)])
    written: list[str] = []
    if out is not None:
        write_json(out, "compare.json", document, written)
        written.append(str(atomic_write_text(out / "compare.txt", text + "\n")))
        written += compare_figures(tf, comparison, out)
        del comparison  # its maps read the sweep's files, removed next
        shutil.rmtree(out / "compare.sweep", ignore_errors=True)
    emit(args, {**document, "files": written}, text + files_text(written))
    return 0


def _compare_notes(tf: TaskFile, rows: list[dict[str, Any]], comparison: study.Comparison) -> list[str]:
    notes = []
    human = comparison.human
    if not tf.human_given:
        notes.append("Human base: the search space's centre (the task file gives none).")
    if not human.feasible:
        why = human.evaluation.reason_text(0, tf.robot.joint_names) if human.evaluation else "not evaluated"
        notes.append(f"The human base is infeasible: {why}.")
    searched = [r for r in comparison.rows if r.kind == study.SEARCH and r.feasible]
    if human.feasible and human.evaluation is not None:
        verdicts = []
        for row in searched:
            assert row.evaluation is not None
            change = study.improvement(row.criterion, human.evaluation, row.evaluation)
            verdicts.append(f"{row.strategy} {'yes' if change.beats_human else 'NO'}")
        notes.append("Beats the human base on its own criterion: " + "; ".join(verdicts) + ".")
    pacs_t = [r for r in searched if r.method == "pacs-t"]
    if len(pacs_t) >= 2:
        torques = ", ".join(
            f"{float(r.evaluation.critic_torque_nm[0]):.1f} (gamma={r.criterion.gamma:g})"
            for r in pacs_t
            if r.evaluation is not None
        )
        notes.append(f"PACS-T max critic torque [N m]: {torques}.")
    zero = [
        (row, record)
        for row, record in zip(comparison.rows[1:], rows[1:], strict=True)
        if row.feasible and record["energy_j"] is not None and record["energy_j"] < 1e-6
    ]
    if zero:
        row, record = zero[0]
        notes.append(
            f"{row.strategy} needs (almost) no net work at {reports.format_base(record['base'])}: "
            "signed work cancels when the joints end where they started (e.g. task points at equal "
            "height seen from a base on their bisector); criterion energy: absolute counts the work a "
            "drive really spends."
        )
    if comparison.maps_note:
        notes.append(comparison.maps_note[0].upper() + comparison.maps_note[1:] + ".")
    else:
        notes.append("Optimum rows: the exhaustive search of every base, one shared pass for all criteria.")
    notes.append(_energy_note(tf))
    return notes


def _energy_note(tf: TaskFile) -> str:
    """What "Energy" means in this table: it follows the task's criterion."""
    joints = tf.criterion.energy_joints or tf.robot.energy_joints
    names = ", ".join(str(j + 1) for j in joints)
    critic = tf.criterion.critic_joint if tf.criterion.critic_joint is not None else tf.robot.critic_joint
    if tf.criterion.energy == "absolute":
        what = f"the work the drives spend, sum of the integral of |tau q'| over joints {names}"
    else:
        what = f"the paper's Eq. 5, sum of |signed work| over joints {names}"
    return f"Energy is {what}; tau_critic is joint {critic + 1}'s torque; see docs/conventions.md."


def cmd_demo(args: argparse.Namespace) -> int:
    text = resources.files("baseplace").joinpath("examples", DEMO_EXAMPLE).read_text(encoding="utf-8")
    try:
        tf = parse_task_text(text, name=DEMO_EXAMPLE)
    except TaskFileError:  # the packaged example is ours: a failure here is a bug
        raise
    args.seed = None
    args.budget = None
    args.max_grid = study.DEFAULT_MAX_GRID
    out = out_dir(args, default="out/demo")
    assert out is not None
    status = compare_and_report(args, tf, out)
    if not args.json:  # one JSON document: the comparison's
        print()
    # the page a designer opens, written beside the figures
    return status or report_and_print(args, tf, out, "auto", show=not args.json)
