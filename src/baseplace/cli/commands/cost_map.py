"""``baseplace map``: the cost at every base of the search space, as data and a figure."""

from __future__ import annotations

import argparse
import shutil
from collections.abc import Iterator
from typing import Any

import numpy as np

from ... import reports, study
from ...io.files import atomic_save_npz_blocks
from ...model.task import Criterion
from ..output import emit
from .figures import surface_figure
from .shared import (
    check_reachable,
    criterion_from_args,
    files_text,
    load,
    make_progress,
    out_dir,
    task_line,
    task_summary,
)


def cmd_map(args: argparse.Namespace) -> int:
    tf = load(args)
    criterion = criterion_from_args(args, tf)
    problem = tf.problem
    study.check_grid_size(problem, args.max_grid)
    check_reachable(args, problem, criterion)
    out = out_dir(args, default="out/map")
    assert out is not None
    store = out / "map.sweep"  # the sweep streams here: run again after a stop, it resumes
    with study.connect(args.dask) as remote:
        progress = make_progress(args, "exhaustive map")
        maps = study.cost_maps(problem, criterion, progress, remote=remote, store=store)
        progress.done()
    best_base, best_cost = maps.best(criterion)
    space = tf.space
    arrays: dict[str, Any] = {
        f"{name}_values": vals for name, vals in zip(space.names, space.values, strict=True)
    }
    arrays.update(
        configuration_labels=np.array(maps.labels),
        criterion=np.array(criterion.kind),
        gamma=np.array(criterion.gamma),
        human_base=tf.human_base(),
    )
    count = _Count()
    columns = _per_base(maps, criterion, count)
    written = [str(atomic_save_npz_blocks(out / "map.npz", space.shape, columns, scratch=store, **arrays))]
    markers = [("Human base", tf.human_base())]
    if np.all(np.isfinite(best_base)):
        markers.append(("Exhaustive optimum", best_base))
    written += surface_figure(tf, maps, criterion, cost_words(criterion), markers, out, "map")
    evaluations, wall_s = maps.evaluations, maps.wall_s
    del maps  # they read the sweep's files, whose data is in map.npz now
    shutil.rmtree(store, ignore_errors=True)
    feasible_share = count.feasible / space.size
    document = {
        "task": task_summary(tf),
        "criterion": criterion.kind,
        "gamma": criterion.gamma,
        "shape": list(space.shape),
        "evaluations": evaluations,
        "wall_s": wall_s,
        "feasible_fraction": feasible_share,
        **{("best_" + k): v for k, v in reports.base_record(best_base).items()},
        "best_cost": best_cost,
        "files": written,
    }
    text = "\n".join(
        [
            task_line(tf),
            f"{criterion.label} at all {space.size:,} bases in {wall_s:.1f} s; "
            f"{100 * feasible_share:.1f}% of them can do the task",
            f"Optimum: O_B = {reports.format_base(best_base)}, {criterion.label} = {best_cost:.6g}",
        ]
    )
    emit(args, document, text + files_text(written))
    return 0


def cost_words(criterion: Criterion) -> str:
    """A criterion's name and unit on an axis or a colour bar."""
    return {
        "index-ed": "index-ed [J]",
        "energy": "energy E_t [J]",
        "absolute-work": "absolute work [J]",
        "peak-torque": "max |tau_critic| [N m]",
    }.get(criterion.kind, f"PACS-T cost E_t·max|τ_critic|^{criterion.gamma:g} [J·(N m)^{criterion.gamma:g}]")


class _Count:
    """Bases counted while the map is written."""

    feasible = 0


def _per_base(maps: study.CostMaps, criterion: Criterion, count: _Count) -> Iterator[dict[str, np.ndarray]]:
    """The per-base arrays of ``map.npz``, a block of bases at a time (so that a map of any size
    is written in bounded memory); counts the feasible bases into ``count``."""
    for block in maps.blocks(criterion):
        finite = np.isfinite(block.cost)
        count.feasible += int(finite.sum())
        yield {
            "cost": block.cost,
            "feasible": np.asarray(block.columns["feasible"].any(axis=0)),
            "reason": block.any_reason(),
            "configuration": np.where(finite, block.choice, -1).astype(np.int64),
            "index_ed_j": block.chosen("index_ed"),
            "energy_j": block.chosen("energy_j"),
            "absolute_work_j": block.chosen("absolute_work_j"),
            "critic_torque_nm": block.chosen("critic_torque_nm"),
        }
