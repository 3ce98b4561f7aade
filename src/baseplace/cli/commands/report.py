"""``baseplace report``: the interactive page (the cost map, the cell in 3-D, the cycle, the table)."""

from __future__ import annotations

import argparse
import shutil
import webbrowser
from pathlib import Path

from ... import reports, study
from ...io.taskfile import TaskFile
from ..output import emit
from .shared import (
    check_reachable,
    criterion_from_args,
    files_text,
    load,
    make_progress,
    out_dir,
    search_settings,
    task_line,
    task_summary,
)

DEFAULT_OUT = "out/report"


def cmd_report(args: argparse.Namespace) -> int:
    tf = load(args)
    out = out_dir(args, default=DEFAULT_OUT)
    assert out is not None
    return report_and_print(args, tf, out, args.method or tf.method.name)


def report_and_print(
    args: argparse.Namespace, tf: TaskFile, out: Path, method: str, show: bool = True
) -> int:
    """Build the report of ``tf`` with ``method``, write it into ``out`` and print its summary
    (unless not ``show``)."""
    problem = tf.problem
    criterion = criterion_from_args(args, tf, method)
    check_reachable(args, problem, criterion)
    # the exhaustive passes stream into OUT/report.sweep: run again after a stop, they resume
    store = out / "report.sweep"
    progress = make_progress(args, f"report: {study.method_label(method, criterion)} and the map")
    with study.connect(getattr(args, "dask", None)) as remote:  # the exhaustive pass's chunks
        report = study.build_report(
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
    from ...report import report_document, write_report  # plotly loads only for a report

    written = write_report(report, out)
    document = report_document(report)
    rec = document["recommended"]
    saving = (
        "" if rec["saving_percent"] is None else f", {rec['saving_percent']:.1f}% below the designer's base"
    )
    lines = [
        task_line(tf),
        f"Recommended base: {reports.format_base(report.recommended.bases[0])}, {rec['configuration']}, "
        f"{criterion.label} {rec['cost']:.6g} {criterion.unit}{saving} (found by {rec['found_by']})",
        *(f"Warning: {w}" for w in report.warnings),
    ]
    del report  # its maps read the sweep's files, removed next
    shutil.rmtree(store, ignore_errors=True)
    if getattr(args, "open", False):
        webbrowser.open((out / "report.html").resolve().as_uri())
    summary = {"task": task_summary(tf), **{k: document[k] for k in ("recommended", "warnings", "table")}}
    if show:
        emit(args, {**summary, "files": written}, "\n".join(lines) + files_text(written))
    return 0
