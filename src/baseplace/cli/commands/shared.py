"""What every command does alike: its output folder, progress, criterion, and printing the result."""

from __future__ import annotations

import argparse
import os
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ... import reports, study
from ...io.files import atomic_write_text
from ...io.taskfile import TaskFile, load_task_file
from ...model.task import Criterion
from ...study import InputError, PlacementProblem
from ..output import Progress


@contextmanager
def sweep_folder(out: Path | None, name: str) -> Iterator[Path]:
    """The folder an exhaustive pass streams its sweep into, so that memory stays bounded
    whatever the space's size: ``OUT/name``, where a stopped run resumes (the caller removes it
    once the results are saved), or without ``--out`` a temporary folder, removed at the end."""
    if out is not None:
        yield out / name
        return
    with tempfile.TemporaryDirectory(prefix="baseplace-") as scratch:
        yield Path(scratch) / name


def make_progress(args: argparse.Namespace, label: str) -> Progress:
    """A progress indicator on stderr, silent with ``--quiet``."""
    return Progress(label, enabled=not args.quiet)


def check_out(out: str | None) -> None:
    """Refuse an ``--out`` that cannot take the results, before anything is computed: empty, an
    existing file, or inside a folder this process cannot write to."""
    if out is None:
        return
    if not out.strip():
        raise InputError("--out", "", "expected a folder name, got an empty one")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError("--out", "", f"{out} exists and is not a folder")
    existing = path
    while not existing.exists():  # the folder is made when the first file is written
        existing = existing.parent
    if not existing.is_dir():
        raise InputError("--out", "", f"{existing} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError("--out", "", f"cannot write into {existing} (permission denied)")


@contextmanager
def working(args: argparse.Namespace, label: str) -> Iterator[None]:
    """Progress lines for a step that reports none of its own (reading a task file of thousands
    of moves, the reachability check), from a background thread; silent with ``--quiet`` and
    for a step shorter than a second."""
    progress = make_progress(args, label)
    stop = threading.Event()

    def beat() -> None:
        while not stop.wait(0.5):
            progress(0, 0)

    thread = threading.Thread(target=beat, name="baseplace-progress", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
        progress.done()


def load(args: argparse.Namespace) -> TaskFile:
    """The command's task file, read with progress."""
    with working(args, f"reading {args.task}"):
        return load_task_file(args.task)


def check_reachable(args: argparse.Namespace, problem: PlacementProblem, criterion: Criterion) -> None:
    """:func:`study.check_reachable`, with progress."""
    with working(args, "looking for a base that can do the task"):
        study.check_reachable(problem, criterion)


def out_dir(args: argparse.Namespace, default: str | None = None) -> Path | None:
    """``--out`` (else ``default``) as a folder that exists; None when neither is given."""
    out = args.out if args.out is not None else default
    if out is None:
        return None
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError("--out", "", f"{out} exists and is not a folder")
    path.mkdir(parents=True, exist_ok=True)
    return path


def criterion_from_args(args: argparse.Namespace, tf: TaskFile, method: str = "") -> Criterion:
    """The criterion to minimise: the task file's, overridden by ``--criterion`` and ``--gamma``;
    ``pacs-t`` for the PACS-T method or when a gamma is given."""
    criterion = tf.criterion
    kind: str | None = getattr(args, "criterion", None)
    gamma: float | None = getattr(args, "gamma", None)
    if kind is not None:
        criterion = criterion.with_kind(kind)
    if method == "pacs-t" or (gamma is not None and criterion.kind != "pacs-t"):
        criterion = criterion.with_kind("pacs-t")
    if gamma is not None:
        criterion = criterion.with_kind(criterion.kind, gamma)
    return criterion


def search_settings(args: argparse.Namespace, tf: TaskFile) -> dict[str, Any]:
    """Seed, budget and method parameters of a search: the task file's, ``--seed``,
    ``--budget`` and ``--max-exhaustive`` taking precedence."""
    seed = getattr(args, "seed", None)
    budget = getattr(args, "budget", None)
    params = dict(tf.method.params)
    if getattr(args, "max_exhaustive", None) is not None:
        params["max_exhaustive"] = args.max_exhaustive
    return {
        "seed": tf.method.seed if seed is None else seed,
        "budget": tf.method.budget if budget is None else budget,
        "params": params,
    }


def task_summary(tf: TaskFile) -> dict[str, Any]:
    """The task's description at the head of every JSON document."""
    return {
        "file": str(tf.path),
        "robot": tf.robot.name,
        "moves": len(tf.task.moves),
        "profile": tf.task.profile,
        "payload_kg": tf.task.payload_kg,
        "search_space": tf.space.describe(),
        "search_bases": tf.space.size,
        **{("human_" + k): v for k, v in reports.base_record(tf.human_base()).items()},
    }


def task_line(tf: TaskFile) -> str:
    """The task's description on the first line of every text output."""
    moves = len(tf.task.moves)
    return (
        f"Task {tf.name}: {tf.robot.name}, {moves} move{'s' if moves != 1 else ''} ({tf.task.profile}), "
        f"search {tf.space.describe()} ({tf.space.size:,} bases)"
    )


def write_json(out: Path | None, name: str, document: dict[str, Any], written: list[str]) -> None:
    """Write ``document`` as ``out/name`` and add the file to ``written`` (nothing when ``out`` is None)."""
    if out is not None:
        written.append(str(atomic_write_text(out / name, reports.dumps(document) + "\n")))


def files_text(written: list[str]) -> str:
    """The line naming the files written, to end a text output with (empty when there are none)."""
    return ("\nWrote " + ", ".join(written)) if written else ""
