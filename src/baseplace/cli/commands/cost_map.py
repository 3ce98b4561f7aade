"""``baseplace map``: the cost at every base of the search space, as data and a figure."""

from __future__ import annotations

import argparse
import shutil
from typing import Any

import numpy as np

from ... import reports, study
from ...io.files import atomic_save_npz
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
    cost, choice = maps.cost(criterion)
    best_base, best_cost = maps.best(criterion)
    space = tf.space
    arrays: dict[str, Any] = {
        f"{name}_values": vals for name, vals in zip(space.names, space.values, strict=True)
    }
    arrays.update(
        cost=cost,
        feasible=maps.feasible.any(axis=0),
        reason=maps.any_reason(),
        configuration=np.where(np.isfinite(cost), choice, -1),
        configuration_labels=np.array(maps.labels),
        index_ed_j=maps.take(maps.index_ed, choice),
        energy_j=maps.take(maps.energy_j, choice),
        absolute_work_j=maps.take(maps.absolute_work_j, choice),
        critic_torque_nm=maps.take(maps.critic_torque_nm, choice),
        criterion=np.array(criterion.kind),
        gamma=np.array(criterion.gamma),
        human_base=tf.human_base(),
    )
    written = [str(atomic_save_npz(out / "map.npz", **arrays))]
    markers = [("Human base", tf.human_base())]
    if np.all(np.isfinite(best_base)):
        markers.append(("Exhaustive optimum", best_base))
    written += surface_figure(tf, maps, criterion, cost_words(criterion), markers, out, "map")
    evaluations, wall_s = maps.evaluations, maps.wall_s
    del maps  # memory maps of the sweep's files, whose data is in map.npz now
    shutil.rmtree(store, ignore_errors=True)
    feasible_share = float(np.isfinite(cost).mean())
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
