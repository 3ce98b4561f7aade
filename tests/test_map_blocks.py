"""The cost maps read a block at a time (so that a space of any size is read in bounded memory)
give what the whole arrays give, computed here with plain numpy; the sweep's files and a
``map.npz`` written block by block are what ``numpy.load`` reads back."""

from __future__ import annotations

import math
import sys
import tempfile
import zipfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from helpers import COARSE_TASK, MINIMAL_TASK
from hypothesis import given, settings
from hypothesis import strategies as st

import baseplace as bp
from baseplace import study
from baseplace.cli import main
from baseplace.io.taskfile import load_task_file
from baseplace.kernels.reasons import Reason
from baseplace.search import SearchSpace
from baseplace.study.figure_data import plane_lattice
from baseplace.study.files import atomic_save_npz_blocks
from baseplace.study.report_data import TIE_DISTANCE_M, TIE_SHARE, cost_map, distant_tie
from baseplace.study.store import ARRAYS, BASE_BYTES

ARM = bp.load_robot("paper-arm")
TASK = bp.Task((bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),))
COST_MAPS = sys.modules["baseplace.study.cost_maps"]


@contextmanager
def blocks_of(bases: int, configurations: int) -> Iterator[None]:
    """Blocks of ``bases`` bases for maps of ``configurations``, for the ``with`` statement."""
    old = COST_MAPS.BLOCK_BYTES
    COST_MAPS.BLOCK_BYTES = bases * configurations * BASE_BYTES
    try:
        yield
    finally:
        COST_MAPS.BLOCK_BYTES = old


FIGURE_DATA = sys.modules["baseplace.study.figure_data"]


def _random_maps(rng: np.random.Generator, shape: tuple[int, ...], k: int) -> study.CostMaps:
    """Maps with infeasible configurations, whole infeasible bases and ties."""
    space = SearchSpace.from_ranges(
        {name: f"0:0.1:{0.1 * (n - 1):.1f}" if n > 1 else 0 for name, n in zip("xyz", shape, strict=True)}
    )
    full = (k, *space.shape)
    feasible = rng.random(full) < 0.7
    reason = np.where(feasible, 0, rng.choice([int(r) for r in Reason if r != 0], size=full))
    values = {
        name: np.where(feasible, rng.integers(1, 6, size=full).astype(float), np.nan)  # ties
        for name in ("index_ed", "energy_j", "absolute_work_j", "critic_torque_nm")
    }
    return study.CostMaps.of_arrays(
        space, tuple(f"c{i}" for i in range(k)), feasible=feasible, reason=reason, **values
    )


def _whole(maps: study.CostMaps, criterion: bp.Criterion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cost, configuration kept and reason of every base, from the whole arrays."""
    per = criterion.cost(maps.index_ed, maps.energy_j, maps.critic_torque_nm)
    masked = np.where(maps.feasible & np.isfinite(per), per, np.inf)
    choice = np.argmin(masked, axis=0)
    cost = np.take_along_axis(masked, choice[None], axis=0)[0]
    stage = np.where(maps.reason == Reason.NOT_FINITE, -1, maps.reason)
    reason = np.where(maps.feasible.any(axis=0), 0, stage.max(axis=0))
    return cost, choice, np.where(reason < 0, int(Reason.NOT_FINITE), reason)


CRITERIA = [bp.Criterion(), bp.Criterion("pacs-t", gamma=2.0), bp.Criterion("pacs-t", gamma=0.0)]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    shape=st.tuples(st.integers(1, 9), st.integers(1, 9), st.integers(1, 5)),
    k=st.integers(1, 4),
    block=st.integers(1, 40),
    which=st.integers(0, len(CRITERIA) - 1),
)
def test_blocks_give_what_the_whole_arrays_give(
    seed: int, shape: tuple[int, int, int], k: int, block: int, which: int
) -> None:
    rng = np.random.default_rng(seed)
    maps = _random_maps(rng, shape, k)
    criterion = CRITERIA[which]
    cost, choice, reason = _whole(maps, criterion)
    with blocks_of(block, k):  # many blocks, one base at a time up to the whole map
        got = list(maps.blocks(criterion))
        assert [b.start for b in got] == list(range(0, maps.space.size, block))
        np.testing.assert_array_equal(np.concatenate([b.cost for b in got]), cost.ravel())
        np.testing.assert_array_equal(np.concatenate([b.any_reason() for b in got]), reason.ravel())
        chosen = np.concatenate([b.chosen("energy_j") for b in got])
        np.testing.assert_array_equal(chosen, np.take_along_axis(maps.energy_j, choice[None], 0)[0].ravel())
        flat = maps.best_index(criterion)
        if np.isfinite(cost).any():
            assert flat == int(np.argmin(cost))  # the first in C order among equals
        else:
            assert flat is None and maps.best(criterion)[1] == math.inf
        picks = rng.integers(0, maps.space.size, size=(3, 4))  # any order, repeats
        at_cost, at_reason = maps.at(criterion, picks)
        np.testing.assert_array_equal(at_cost, cost.ravel()[picks])
        np.testing.assert_array_equal(at_reason, reason.ravel()[picks])
        held = [int(rng.integers(0, n)) for n in maps.space.shape]
        ((plane, why),) = maps.planes(criterion, (0, 1), [held])
        np.testing.assert_array_equal(plane, cost[:, :, held[2]])
        np.testing.assert_array_equal(why, reason[:, :, held[2]])


@pytest.mark.parametrize("seed", range(6))
def test_the_distant_tie_read_by_blocks_is_the_one_of_the_whole_map(seed: int) -> None:
    rng = np.random.default_rng(seed)
    maps = _random_maps(rng, (9, 9, 3), 2)
    criterion = bp.Criterion()
    cost, _, _ = _whole(maps, criterion)
    flat = cost.ravel()
    best = maps.space.bases(maps.space.unravel(np.int64(np.argmin(flat))))
    bases = maps.space.bases(maps.space.unravel(np.arange(flat.size)))
    lowest = flat.min()
    ok = (flat <= lowest * (1 + TIE_SHARE)) & (
        np.linalg.norm(bases[:, :3] - best[:3], axis=1) >= TIE_DISTANCE_M
    )
    with blocks_of(10, 2):
        tie = distant_tie(maps, criterion, best)
    if not ok.any():
        assert tie is None
    else:
        pick = int(np.flatnonzero(ok)[np.argmin(flat[ok])])
        assert tie is not None
        np.testing.assert_array_equal(tie[0], bases[pick])
        assert tie[1] == flat[pick] / lowest - 1


def test_the_sweeps_files_are_npy_files_that_numpy_reads(tmp_path: Path) -> None:
    problem = bp.PlacementProblem(
        ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.1:1", "y": "-1:0.1:1", "z": 0})
    )
    maps = study.cost_maps(problem, store=tmp_path / "sweep")
    whole = study.cost_maps(problem)
    for name in ARRAYS:
        on_disk = np.load(tmp_path / "sweep" / f"{name}.npy")
        np.testing.assert_array_equal(on_disk, getattr(whole, name).reshape(on_disk.shape), err_msg=name)
        np.testing.assert_array_equal(getattr(maps, name), getattr(whole, name), err_msg=name)
    assert np.load(tmp_path / "sweep" / "done.npy").all()


def test_a_store_with_a_file_of_the_wrong_size_is_damaged(tmp_path: Path) -> None:
    problem = bp.PlacementProblem(ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.5:1", "y": 0, "z": 0}))
    study.cost_maps(problem, store=tmp_path / "sweep")
    with open(tmp_path / "sweep" / "energy_j.npy", "r+b") as fh:
        fh.truncate(100)
    with pytest.raises(study.InputError, match="damaged"):
        study.cost_maps(problem, store=tmp_path / "sweep")


def test_an_npz_written_by_blocks_is_what_savez_writes(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    shape = (7, 11, 3)
    cost, flags = rng.random(shape), rng.random(shape) < 0.5
    pieces = [
        {"cost": cost.ravel()[i : i + 50], "flags": flags.ravel()[i : i + 50]}
        for i in range(0, cost.size, 50)
    ]
    path = atomic_save_npz_blocks(
        tmp_path / "m.npz", shape, pieces, labels=np.array(["a", "b"]), gamma=np.array(2.0)
    )
    np.savez_compressed(
        tmp_path / "reference.npz", labels=np.array(["a", "b"]), gamma=np.array(2.0), cost=cost, flags=flags
    )
    with np.load(path) as data, np.load(tmp_path / "reference.npz") as reference:
        assert data.files == reference.files == ["labels", "gamma", "cost", "flags"]
        for name in reference.files:
            assert data[name].dtype == reference[name].dtype and data[name].shape == reference[name].shape
            np.testing.assert_array_equal(data[name], reference[name])
    assert zipfile.is_zipfile(path) and not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_blocks_that_do_not_fill_the_shape_leave_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "m.npz"
    target.write_bytes(b"old")
    with pytest.raises(ValueError, match="do not fill"):
        atomic_save_npz_blocks(target, (4,), [{"cost": np.zeros(3)}])
    assert target.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["m.npz"]


def test_map_read_by_blocks_writes_the_whole_maps_arrays(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``map.npz`` from many small blocks: every array as from the whole maps in memory."""
    task = tmp_path / "task.yaml"
    task.write_text(MINIMAL_TASK)
    monkeypatch.setattr(COST_MAPS, "BLOCK_BYTES", 1_000 * 4 * BASE_BYTES)
    assert main(["map", str(task), "--quiet", "--out", str(tmp_path / "out")]) == 0
    tf = load_task_file(task)
    maps = study.cost_maps(tf.problem)
    criterion = tf.criterion
    cost, choice, reason = _whole(maps, criterion)
    with np.load(tmp_path / "out" / "map.npz") as data:
        np.testing.assert_array_equal(data["cost"], cost)
        np.testing.assert_array_equal(data["reason"], reason)
        np.testing.assert_array_equal(data["feasible"], maps.feasible.any(axis=0))
        np.testing.assert_array_equal(data["configuration"], np.where(np.isfinite(cost), choice, -1))
        for key, name in (
            ("index_ed_j", "index_ed"),
            ("energy_j", "energy_j"),
            ("absolute_work_j", "absolute_work_j"),
            ("critic_torque_nm", "critic_torque_nm"),
        ):
            np.testing.assert_array_equal(
                data[key], np.take_along_axis(getattr(maps, name), choice[None], 0)[0]
            )
            assert data[key].dtype == np.float64
        assert data["cost"].shape == tf.space.shape and np.isfinite(data["cost"]).any()
        assert (
            data["feasible"].dtype == np.bool_
            and data["reason"].dtype == data["configuration"].dtype == np.int64
        )
        assert set(data.files) == {
            "x_values",
            "y_values",
            "z_values",
            "configuration_labels",
            "criterion",
            "gamma",
            "human_base",
            "cost",
            "feasible",
            "reason",
            "configuration",
            "index_ed_j",
            "energy_j",
            "absolute_work_j",
            "critic_torque_nm",
        }


@settings(max_examples=200, deadline=None)
@given(n_a=st.integers(1, 3000), n_b=st.integers(1, 3000), data=st.data(), max_bases=st.integers(1, 300_000))
def test_a_thinned_plane_keeps_the_optimum_and_its_size(
    n_a: int, n_b: int, data: st.DataObject, max_bases: int
) -> None:
    keep_a, keep_b = data.draw(st.integers(0, n_a - 1)), data.draw(st.integers(0, n_b - 1))
    rows, columns, stride = plane_lattice(n_a, n_b, keep_a, keep_b, max_bases)
    assert keep_a in rows and keep_b in columns
    assert rows.size * columns.size <= max_bases or stride >= max(n_a, n_b)  # one base at least
    np.testing.assert_array_equal(np.diff(rows), stride)
    np.testing.assert_array_equal(np.diff(columns), stride)
    assert (
        rows[0] < stride and columns[0] < stride and rows[-1] >= n_a - stride and columns[-1] >= n_b - stride
    )
    if n_a * n_b <= max_bases:
        assert stride == 1
    elif stride > 1:  # not thinned more than needed: one step less would hold too many
        fewer = len(range(keep_a % (stride - 1), n_a, stride - 1)) * len(
            range(keep_b % (stride - 1), n_b, stride - 1)
        )
        assert fewer > max_bases


def test_a_plane_too_large_for_a_page_or_figure_is_thinned_through_the_optimum() -> None:
    rng = np.random.default_rng(3)
    maps = _random_maps(rng, (37, 23, 1), 2)
    criterion = bp.Criterion()
    cost, _, reason = _whole(maps, criterion)
    best = np.unravel_index(int(np.argmin(cost)), cost.shape)
    cm = cost_map(maps, criterion, max_bases=100)
    (only,) = cm.slices
    rows = np.arange(best[0] % cm.stride, 37, cm.stride)
    columns = np.arange(best[1] % cm.stride, 23, cm.stride)
    assert cm.stride == 4 and only.cost.size <= 100  # 3 gives 13 x 8 bases
    np.testing.assert_array_equal(only.cost, cost[np.ix_(rows, columns, [0])][:, :, 0])
    np.testing.assert_array_equal(only.reason, reason[np.ix_(rows, columns, [0])][:, :, 0])
    np.testing.assert_array_equal(cm.values_a, maps.space.values[0][rows])
    assert np.nanmin(only.cost) == cost.min()  # the optimum is drawn
    old = FIGURE_DATA.MAX_PLANE_BASES
    try:
        FIGURE_DATA.MAX_PLANE_BASES = 100
        cut = study.surface_slice(maps, criterion)
    finally:
        FIGURE_DATA.MAX_PLANE_BASES = old
    assert cut is not None and cut.stride == 4
    np.testing.assert_array_equal(cut.cost, only.cost)
    np.testing.assert_array_equal(cut.values_b, maps.space.values[1][columns])


@pytest.mark.parametrize(
    "names", [("energy_j", "critic_torque_nm"), ("index_ed", "absolute_work_j", "critic_torque_nm")]
)
@pytest.mark.parametrize("seed", range(4))
def test_the_front_merged_block_by_block_is_the_front_of_all_pairs(seed: int, names: tuple[str, ...]) -> None:
    from baseplace.study.fronts import OBJECTIVES, _exact_front, non_dominated

    rng = np.random.default_rng(seed)
    maps = _random_maps(rng, (9, 7, 3), 3)  # integer costs: many equal pairs
    k = len(maps.labels)
    whole = np.stack(
        [np.where(maps.feasible.reshape(k, -1), getattr(maps, n).reshape(k, -1), np.nan) for n in names],
        axis=-1,
    ).reshape(-1, len(names))
    expected = non_dominated(whole)
    keys = [next(key for key, (attr, _) in OBJECTIVES.items() if attr == n) for n in names]
    with blocks_of(17, 3):
        pairs, values = _exact_front(maps, keys)
    np.testing.assert_array_equal(pairs, expected)
    np.testing.assert_array_equal(values, whole[expected])


def test_pareto_streams_its_sweep_and_leaves_no_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    task = tmp_path / "task.yaml"
    task.write_text(COARSE_TASK)
    out = tmp_path / "out"
    assert main(["pareto", str(task), "--quiet", "--out", str(out)]) == 0
    assert (out / "pareto.json").is_file() and not (out / "pareto.sweep").exists()
    # without --out, in a temporary folder, removed at the end
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "scratch"))
    (tmp_path / "scratch").mkdir()
    assert main(["pareto", str(task), "--quiet"]) == 0
    assert list((tmp_path / "scratch").iterdir()) == []


# 201 x 101 bases: two steps of 16,384 bases (8 chunks of 2,048); a pass per step below
TWO_STEPS = bp.PlacementProblem(
    ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.01:1", "y": "-1:0.02:1", "z": 0})
)


def _stop_in_the_second_pass() -> Callable[[int, int, str], None]:
    """A progress callback that stops a sweep of 4 configurations in its second pass, once the
    first pass (step) is on disk."""
    calls: list[str] = []

    def stop(done: int, total: int, note: str) -> None:
        calls.append(note)
        if len(calls) == 6:
            raise KeyboardInterrupt

    return stop


def test_a_stopped_front_resumes_from_its_sweep(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(COST_MAPS, "READ_AHEAD_STEPS", 1)
    objectives = ["energy", "critic-torque"]
    with pytest.raises(KeyboardInterrupt):
        study.pareto_front(TWO_STEPS, objectives, progress=_stop_in_the_second_pass(), store=tmp_path / "s")
    assert np.load(tmp_path / "s" / "done.npy").tolist() == [True, False]
    notes: list[str] = []
    resumed = study.pareto_front(
        TWO_STEPS, objectives, progress=lambda d, t, n: notes.append(n), store=tmp_path / "s"
    )
    whole = study.pareto_front(TWO_STEPS, objectives)
    assert "bases evaluated (resumed)" in notes
    np.testing.assert_array_equal(resumed.bases, whole.bases)
    np.testing.assert_array_equal(resumed.values, whole.values)
    assert resumed.configurations == whole.configurations


def test_a_store_whose_unfinished_steps_hold_nan_resumes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Stores written by earlier versions filled the steps not done with NaN, not zeros."""
    monkeypatch.setattr(COST_MAPS, "READ_AHEAD_STEPS", 1)
    with pytest.raises(KeyboardInterrupt):
        study.cost_maps(TWO_STEPS, progress=_stop_in_the_second_pass(), store=tmp_path / "s")
    assert np.load(tmp_path / "s" / "done.npy").tolist() == [True, False]
    for name in ("index_ed", "energy_j", "absolute_work_j", "critic_torque_nm"):
        array = np.lib.format.open_memmap(tmp_path / "s" / f"{name}.npy", mode="r+")
        array[:, 16_384:] = np.nan  # the old blank, past the first step
        array.flush()
        del array
    resumed = study.cost_maps(TWO_STEPS, store=tmp_path / "s")
    whole = study.cost_maps(TWO_STEPS)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(resumed, name), getattr(whole, name), err_msg=name)


def test_a_stores_blocks_across_their_edges_give_the_whole_maps(tmp_path: Path) -> None:
    problem = bp.PlacementProblem(
        ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.05:1", "y": "-1:0.05:1", "z": "0:0.1:0.2"})
    )
    stored = study.cost_maps(problem, store=tmp_path / "s")
    criterion = bp.Criterion("pacs-t", gamma=1.0)
    cost, _, reason = _whole(study.cost_maps(problem), criterion)
    rng = np.random.default_rng(0)
    with blocks_of(37, 4):  # blocks that end inside rows and planes
        picks = rng.integers(0, problem.space.size, size=50)
        got_cost, got_reason = stored.at(criterion, picks)
        np.testing.assert_array_equal(got_cost, cost.ravel()[picks])
        np.testing.assert_array_equal(got_reason, reason.ravel()[picks])
        ((plane, why),) = stored.planes(criterion, (0, 1), [[0, 0, 2]])
        np.testing.assert_array_equal(plane, cost[:, :, 2])
        np.testing.assert_array_equal(why, reason[:, :, 2])
        assert stored.best_index(criterion) == int(np.argmin(cost))
    with pytest.raises(IndexError):
        stored.at(criterion, [problem.space.size])
