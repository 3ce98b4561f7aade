"""``baseplace pareto``: the trade-off front of two or three objectives, as data and a figure."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from ... import reports, study
from ...io.taskfile import TaskFile
from ...model.task import Criterion
from .. import signals
from ..output import emit
from .shared import (
    check_reachable,
    criterion_from_args,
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

#: PACS-T exponents whose answers are marked on the front.
GAMMAS = (0.0, 1.0, 2.0, 4.0)

#: Rows of the front the text output shows at most.
SHOWN = 20


def cmd_pareto(args: argparse.Namespace) -> int:
    tf = load(args)
    names = study.parse_objectives(args.objectives)
    problem = tf.problem
    criterion = criterion_from_args(args, tf)
    check_reachable(args, problem, criterion)
    settings = search_settings(args, tf)
    out = out_dir(args)
    with study.connect(args.dask) as remote, sweep_folder(out, "pareto.sweep") as store:
        progress = make_progress(args, "front")
        front = study.pareto_front(
            problem,
            names,
            criterion=criterion,
            max_grid=args.max_grid,
            budget=settings["budget"],
            seed=settings["seed"],
            progress=progress,
            remote=remote,
            store=store,
        )
        progress.done()
    shutil.rmtree(store, ignore_errors=True)
    keys = [study.OBJECTIVES[n][0] for n in names]
    points = [
        {
            **reports.base_record(base),
            "configuration": label,
            **{k: float(v) for k, v in zip(keys, row, strict=True)},
        }
        for base, label, row in zip(front.bases, front.configurations, front.values, strict=True)
    ]
    markers = _markers(tf, criterion, keys, settings)
    document: dict[str, Any] = {
        "task": task_summary(tf),
        "objectives": list(names),
        "exact": front.exact,
        "method": front.method,
        "evaluations": front.evaluations,
        "wall_s": front.wall_s,
        "front": points,
        "marked": [{"label": label, **record} for label, record in markers],
    }
    written: list[str] = []
    if out is not None:
        write_json(out, "pareto.json", document, written)
        written += _figure(tf, front, markers, keys, out)
    how = "exact: every (base, configuration) pair" if front.exact else "NSGA-II, not proven exact"
    shown = np.unique(np.linspace(0, len(points) - 1, min(len(points), SHOWN)).round().astype(int))
    table = reports.format_table(
        ("O_B [m]", "configuration", *(study.OBJECTIVES[n][1] for n in names)),
        [
            [
                reports.format_base(front.bases[i]),
                front.configurations[i],
                *(f"{v:.6g}" for v in front.values[i]),
            ]
            for i in shown
        ],
        left=2,
    )
    if len(shown) < len(points):
        table += (
            f"\n({len(shown)} of the {len(points)} points, evenly along the front; all of them in --json)"
        )
    text = "\n".join(
        [
            task_line(tf),
            f"Front of {' vs '.join(names)}: {len(points)} non-dominated (base, configuration) pairs "
            f"of {front.evaluations:,} evaluated in {front.wall_s:.1f} s ({how})",
            "",
            table,
        ]
    )
    emit(args, {**document, "files": written}, text + files_text(written))
    return 0


def _markers(
    tf: TaskFile, criterion: Criterion, keys: list[str], settings: dict[str, Any]
) -> list[tuple[str, dict[str, Any]]]:
    """The human base and PACS-T's answer at each of :data:`GAMMAS`, with their objectives."""
    problem = tf.problem
    marked = [("Human base", problem.evaluate(problem.human_base(), criterion))]
    for gamma in GAMMAS:
        run = study.run_method(
            problem,
            "pacs-t",
            criterion.with_kind("pacs-t", gamma),
            seed=settings["seed"],
            params=settings["params"],
        )
        if run.evaluation is not None:
            marked.append((f"PACS-T, gamma={gamma:g}", run.evaluation))
    shown = ("base", "yaw_deg", "configuration", "feasible", *keys)
    records = []
    for label, ev in marked:
        record = reports.evaluation_record(ev, 0, tf.robot)
        records.append((label, {k: record[k] for k in shown if k in record}))
    return records


def _figure(
    tf: TaskFile, front: study.Front, markers: list[tuple[str, dict[str, Any]]], keys: list[str], out: Path
) -> list[str]:
    with signals.deferred():  # the plotting library's imports (see signals.deferred)
        from ... import plots

    labels = [study.OBJECTIVES[n][1] for n in front.objectives]
    points = [(label, [r[k] if r["feasible"] else np.nan for k in keys]) for label, r in markers]
    figure = plots.plot_front(
        front.values, labels, points, title=f"{tf.name}: {' vs '.join(front.objectives)}", exact=front.exact
    )
    return plots.save(figure, out, "pareto")
