"""The study layer as a Python user meets it: what the CLI does, in a few lines of the library."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import COARSE_TASK, example_robot_data

import baseplace as bp
from baseplace import study
from baseplace.cli import main
from baseplace.evaluate import make_objective
from baseplace.io.taskfile import load_task_file
from baseplace.search import METHODS, CachedObjective, SearchSpace, Strategy, run_search
from baseplace.search.strategy import drive

README = Path(__file__).resolve().parents[1] / "README.md"
ARM = bp.load_robot("paper-arm")
TASK = bp.Task(moves=(bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),))
SPACE = SearchSpace.from_ranges({"x": "-1:0.1:1", "y": "-1:0.1:1", "z": 0})
PROBLEM = bp.PlacementProblem(ARM, TASK, SPACE, human=[0, 0, 0])


@pytest.fixture
def coarse(tmp_path: Path) -> Path:
    path = tmp_path / "coarse.yaml"
    path.write_text(COARSE_TASK)
    return path


def test_the_readme_python_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks, "the README has no Python example"
    namespace: dict[str, object] = {}
    monkeypatch.chdir(tmp_path)  # it writes out/report/
    exec(compile(blocks[0], "README.md", "exec"), namespace)  # noqa: S102 (our own README)
    assert (tmp_path / "out" / "report" / "report.html").is_file()
    table = namespace["table"]
    assert isinstance(table, study.Comparison)
    # the searched rows beat the human base on the paper's Example 3 (a claim of the paper)
    human = table.human.evaluation
    assert human is not None
    for row in table.rows[1:]:
        assert row.evaluation is not None
        assert study.improvement(row.criterion, human, row.evaluation).beats_human


def test_compare_from_python_is_what_the_cli_prints(coarse: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", str(coarse), "--json", "--quiet"]) == 0
    printed = json.loads(capsys.readouterr().out)["rows"]
    table = study.compare(PROBLEM)
    assert [r.strategy for r in table.rows] == [r["strategy"] for r in printed]
    for row, record in zip(table.rows, printed, strict=True):
        np.testing.assert_array_equal(row.base, record["base"])
        assert row.evaluation is not None
        assert float(row.evaluation.index_ed[0]) == record["index_ed"]


def test_exhaustive_optima_are_the_grid_search_optima() -> None:
    # two independent routes: the maps' per-configuration minimum, and the exhaustive search over
    # the evaluator's cost under each criterion (auto configuration)
    maps = study.cost_maps(PROBLEM)
    for kind, gamma in [("index-ed", 1.0), ("energy", 1.0), ("pacs-t", 2.0), ("peak-torque", 1.0)]:
        criterion = bp.Criterion(kind, gamma=gamma)
        base, cost = maps.best(criterion)
        grid = run_search("grid", make_objective(ARM, TASK, criterion), SPACE, budget=None)
        np.testing.assert_array_equal(base, grid.best_base)
        assert cost == pytest.approx(grid.best_cost, rel=1e-12)
        full, _ = maps.cost(criterion)
        np.testing.assert_allclose(full.ravel(), grid.cost_map.ravel(), rtol=1e-12)


def test_comparison_finds_rows_by_criterion_not_by_label() -> None:
    table = study.compare(PROBLEM, gammas=(0.0, 3.0), budget=60)
    energy = PROBLEM.criterion.with_kind("pacs-t", 0.0)
    optimum = table.optimum(energy)
    assert optimum is not None and optimum.kind == study.OPTIMUM
    run = table.search("pacs-t", energy)
    assert run is not None and run.criterion.gamma == 0.0
    assert table.search("pacs-t", PROBLEM.criterion.with_kind("pacs-t", 1.0)) is None
    # the optimum under gamma = 0 is the cheapest base by energy E_t of every base
    maps = table.maps
    assert maps is not None
    assert optimum.evaluation is not None
    assert float(optimum.evaluation.energy_j[0]) == pytest.approx(np.nanmin(maps.energy_j), rel=1e-12)


def test_surface_slice_is_the_cost_map_through_the_optimum() -> None:
    space = SearchSpace.from_ranges({"x": "-1:0.25:1", "y": "-1:0.25:1", "z": "0:0.2:0.4"})
    problem = bp.PlacementProblem(ARM, TASK, space)
    maps = study.cost_maps(problem)
    cost, _ = maps.cost(problem.criterion)
    best, _ = maps.best(problem.criterion)
    cut = study.surface_slice(maps, problem.criterion, [("far", np.array([0.0, 0.0, 0.4]))])
    assert cut is not None and cut.axes == (0, 1)
    k = int(np.argmin(np.abs(space.values[2] - best[2])))
    np.testing.assert_array_equal(cut.cost, cost[:, :, k])
    assert cut.held == {2: best[2]} and cut.at_optimum == (2,)
    assert cut.markers[0].off_slice == ((2,) if best[2] != 0.4 else ())
    one_axis = SearchSpace.from_ranges({"x": "-1:0.5:1", "y": 0, "z": 0})
    assert (
        study.surface_slice(study.cost_maps(bp.PlacementProblem(ARM, TASK, one_axis)), bp.Criterion()) is None
    )


def test_criterion_refuses_contradictory_arguments(coarse: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert bp.Criterion("absolute-work").energy == "absolute"
    assert bp.Criterion("index-ed").energy == "signed"
    with pytest.raises(ValueError, match="absolute-work"):
        bp.Criterion("absolute-work", energy="signed")
    # moving to absolute-work switches the energy; moving away keeps it
    assert bp.Criterion("index-ed", energy="signed").with_kind("absolute-work").energy == "absolute"
    assert bp.Criterion("absolute-work").with_kind("pacs-t", 2.0).energy == "absolute"
    text = coarse.read_text() + "criterion: {name: absolute-work, energy: signed}\n"
    coarse.write_text(text)
    assert main(["evaluate", str(coarse), "--base", "0", "0", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "criterion" in err[0] and "absolute-work" in err[0]


def test_criterion_cost_follows_each_definition() -> None:
    ev = PROBLEM.evaluate([[0.5, 0.8, 0.0], [0.0, 0.0, 0.0]])
    by_hand = {
        "index-ed": np.sqrt(np.sum(ev.joint_energy_j[:, :3] ** 2, axis=-1)),
        "energy": np.sum(ev.joint_energy_j[:, :3], axis=-1),
        "peak-torque": ev.peak_torque_nm[:, 1],
        "pacs-t": np.sum(ev.joint_energy_j[:, :3], axis=-1) * ev.peak_torque_nm[:, 1] ** 1.5,
    }
    for kind, expected in by_hand.items():
        criterion = bp.Criterion(kind, gamma=1.5)
        got = criterion.cost(ev.index_ed, ev.energy_j, ev.critic_torque_nm)
        np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_ik_solvers_say_what_they_can_do(tmp_path: Path) -> None:
    from baseplace.io.urdf import load_urdf, save_urdf

    ur = bp.load_robot("ur5e")
    assert not ARM.ik.accepts_poses and not ARM.ik.is_numeric
    assert ur.ik.accepts_poses and not ur.ik.is_numeric
    path = tmp_path / "ur5e.urdf"
    save_urdf(ur, path)
    from_urdf = load_urdf(path)  # recognised: the built-in's closed form
    assert not from_urdf.ik.is_numeric and from_urdf.ik.accepts_poses
    panda = load_urdf(example_robot_data("panda_description/urdf/panda.urdf"), tip="panda_link8")
    assert panda.ik.is_numeric and panda.ik.accepts_poses
    with pytest.raises(ValueError, match="wrist centre"):
        ARM.with_tool(np.eye(3), [0, 0, 0.1])


def test_a_bad_method_parameter_is_a_one_line_error(coarse: Path, capsys: pytest.CaptureFixture[str]) -> None:
    coarse.write_text(coarse.read_text() + "method: {name: pacs, ants: 10, budget: 5}\n")
    assert main(["solve", str(coarse)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"baseplace: error: {coarse}: method: budget 5 is smaller than one iteration of 10 ants"]


def test_the_method_table_is_what_the_task_file_accepts(
    coarse: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    owners = [name for name, m in METHODS.items() if "q0" in m.parameters]
    assert owners == ["pacs", "pacs-t"]
    coarse.write_text(coarse.read_text() + "method: {name: de, q0: 0.5}\n")
    assert main(["solve", str(coarse)]) == 2
    assert "q0 apply to pacs and pacs-t only, not to de" in capsys.readouterr().err
    for name, method in METHODS.items():
        budget = None if method.exhaustive else 30  # auto: the portfolio, not the whole space
        run = study.run_method(PROBLEM, name, budget=budget, params={"max_exhaustive": 0})
        assert run.result.method == name and run.label.startswith(method.label)
        assert run.result.evaluations <= (SPACE.size if method.exhaustive else 30)


def test_a_zero_cost_human_base_has_no_percentage(coarse: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # the wrist joints of the paper's arm do no work: every base costs exactly 0 J
    coarse.write_text(coarse.read_text() + "criterion: {name: energy, joints: [4, 5, 6]}\n")
    assert main(["solve", str(coarse), "--method", "random", "--budget", "20"]) == 0
    out = capsys.readouterr().out
    assert "0 at the best base vs 0 at the human base." in out
    change = study.Improvement(bp.Criterion("energy"), 0.0, 0.0)
    assert change.saving == 0.0 and change.saving_percent is None and not change.beats_human
    assert study.Improvement(bp.Criterion(), np.inf, 3.0).saving_percent is None


class _OneRow(Strategy):
    """A strategy that writes only ``ask``: the row of the grid at x = 0.5 m, ten points at a time."""

    def __init__(self, space: SearchSpace):
        self.space, self.next = space, 0
        self.row = int(space.ravel(np.array([15, 0, 0])))

    def ask(self) -> np.ndarray:
        flat = np.arange(self.next, min(self.next + 10, self.space.shape[1])) + self.row
        self.next += flat.size
        return self.space.unravel(flat)


def test_a_strategy_writes_only_what_it_does_differently() -> None:
    cache = CachedObjective(make_objective(ARM, TASK), SPACE, budget=15)
    result = drive(_OneRow(SPACE), cache, method="one-row", seed=None, callback=None, max_iterations=10)
    assert result.evaluations == 15 and result.message == "budget of 15 distinct evaluations spent"
    flat = np.arange(15) + int(SPACE.ravel(np.array([15, 0, 0])))
    costs = make_objective(ARM, TASK)(SPACE.bases(SPACE.unravel(flat)))
    assert np.isfinite(costs).any()
    assert result.best_cost == np.min(costs) and result.info == {} and result.success


def test_task_file_and_python_problems_agree(coarse: Path) -> None:
    problem = load_task_file(coarse).problem
    assert problem.source == str(coarse)
    np.testing.assert_array_equal(problem.human_base(), PROBLEM.human_base())
    assert problem.space.shape == SPACE.shape
    centre = bp.PlacementProblem(
        ARM, TASK, SearchSpace.from_ranges({"x": "0:0.1:1", "y": 0, "z": 0, "yaw": "0:90:90"})
    )
    assert not centre.human_given
    np.testing.assert_allclose(centre.human_base(), [0.5, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="human base"):
        bp.PlacementProblem(ARM, TASK, SPACE, human=[0, 0])


def test_auto_is_given_the_bases_beneath_every_target() -> None:
    """``solve``'s ``auto`` starts from the bases beneath each distinct target (points and poses
    alike), at heights spread over the space's z, with the designer's yaw."""
    pose = np.eye(4)
    pose[:3, 3] = [0.3, -0.5, 1.0]
    a, b = [1.2, 0.8, 0.6], [1.4, -0.6, 1.2]
    points = bp.Task(moves=(bp.Move(a, b), bp.Move(b, a)))
    poses = bp.Task(moves=(bp.Move(pose, np.eye(4)),))
    space = SearchSpace.from_ranges(
        {"x": "-1:0.1:1", "y": "-1:0.1:1", "z": "-0.5:0.05:0.5", "yaw": "-90:90:90"}
    )
    for task, targets in ((points, [a, b]), (poses, [pose[:3, 3], [0.0, 0.0, 0.0]])):
        problem = bp.PlacementProblem(ARM, task, space, human=[0, 0, 0, np.pi / 2])
        starts = problem.search_starts()
        assert starts.shape == (len(targets) * 11, 4)
        assert {tuple(np.round(s[:2], 9)) for s in starts} == {tuple(np.round(t[:2], 9)) for t in targets}
        for t in targets:
            beneath = starts[np.all(np.isclose(starts[:, :2], t[:2]), axis=1)]
            np.testing.assert_allclose(beneath[:, 2], np.linspace(-0.5, 0.5, 11), atol=1e-12)
        np.testing.assert_array_equal(starts[:, 3], np.pi / 2)
    flat = bp.PlacementProblem(ARM, points, SPACE, human=[0, 0, 0]).search_starts()
    np.testing.assert_array_equal(flat, [[*a[:2], 0.0], [*b[:2], 0.0]])
    run = study.run_method(
        bp.PlacementProblem(ARM, points, SPACE, human=[0, 0, 0]),
        "auto",
        budget=60,
        params={"max_exhaustive": 0},
    )
    assert run.result.info["starts"] == 2
