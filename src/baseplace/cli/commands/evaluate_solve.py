"""``baseplace evaluate`` (every criterion at one base) and ``baseplace solve`` (one search)."""

from __future__ import annotations

import argparse
import shutil
from typing import Any

import numpy as np

from ... import reports, study
from ...evaluation import Evaluation
from ...search import METHODS
from ..output import emit
from .figures import solve_figures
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


def cmd_evaluate(args: argparse.Namespace) -> int:
    tf = load(args)
    base = np.array(args.base, dtype=float)
    if base.size == 4:
        base[3] = np.deg2rad(base[3])
    criterion = criterion_from_args(args, tf)
    ev = tf.problem.evaluate(base, criterion)
    record = reports.evaluation_record(ev, 0, tf.robot)
    document = {"task": task_summary(tf), **record}
    written: list[str] = []
    write_json(out_dir(args), "evaluate.json", document, written)
    text = task_line(tf) + "\n" + reports.format_evaluation(record, "Base")
    emit(args, {**document, "files": written}, text + files_text(written))
    return 0


def cmd_solve(args: argparse.Namespace) -> int:
    tf = load(args)
    problem = tf.problem
    method = args.method or tf.method.name
    criterion = criterion_from_args(args, tf, method)
    if METHODS[method].exhaustive:
        study.check_grid_size(problem, args.max_grid)
    elif args.dask is not None:
        why = f"only the exhaustive search runs on Dask: add --method grid (this run's is {method})"
        raise study.InputError("--dask", "", why)
    check_reachable(args, problem, criterion)
    human = problem.evaluate(problem.human_base(), criterion)
    out = out_dir(args)
    # an exhaustive search streams into OUT/solve.sweep (run again after a stop, it resumes), or
    # without --out a temporary folder: memory stays bounded whatever the space's size
    with study.connect(args.dask) as remote, sweep_folder(out, "solve.sweep") as folder:
        store = folder if METHODS[method].exhaustive else None
        progress = make_progress(args, study.method_label(method, criterion))
        result = study.run_method(
            problem,
            method,
            criterion,
            **search_settings(args, tf),
            max_grid=args.max_grid,
            progress=progress,
            remote=remote,
            store=store,
        )
        progress.done()
    if result.evaluation is None:
        raise study.InputError(
            str(tf.path),
            "search",
            f"{result.label} found no feasible base in {result.result.evaluations} evaluations "
            f"({result.result.message}); try a larger --budget or --method grid",
        )
    human_rec = reports.evaluation_record(human, 0, tf.robot)
    best_rec = reports.evaluation_record(result.evaluation, 0, tf.robot)
    document: dict[str, Any] = {
        "task": task_summary(tf),
        "criterion": criterion.kind,
        "gamma": criterion.gamma,
        **reports.search_record(result.result),
        "human": human_rec,
        "best": best_rec,
    }
    written: list[str] = []
    if out is not None:
        write_json(out, "solve.json", document, written)
        written += solve_figures(tf, result, human, out)
    if store is not None:
        shutil.rmtree(store, ignore_errors=True)
    res = result.result
    text = "\n".join(
        [
            task_line(tf),
            f"{result.label} minimising {criterion.label}, seed {res.seed}: {res.evaluations} evaluations "
            f"in {res.wall_s:.2f} s, {res.iterations} iterations ({res.message})",
            *([f"auto chose {res.info['why']}"] if "why" in res.info else []),
            f"Optimum: {res.certificate}",
            "",
            reports.format_evaluations(
                [human_rec, best_rec],
                ["Human base" + ("" if tf.human_given else " (search centre)"), "Best found"],
            ),
            "",
            _improvement(study.improvement(criterion, human, result.evaluation), human),
        ]
    )
    emit(args, {**document, "files": written}, text + files_text(written))
    return 0


def _improvement(change: study.Improvement, human: Evaluation) -> str:
    label = change.criterion.label
    h, b = change.human_cost, change.best_cost
    if not np.isfinite(h):
        return f"The human base is infeasible ({human.reason_text(0)}); the best base found costs {b:.6g}."
    percent = change.saving_percent
    if percent is None:  # a human base that costs nothing: no proportion to state
        return f"{label}: {b:.6g} at the best base vs {h:.6g} at the human base."
    word = "lower" if percent >= 0 else "higher"
    return f"{label}: {b:.6g} at the best base vs {h:.6g} at the human base ({abs(percent):.1f}% {word})."
