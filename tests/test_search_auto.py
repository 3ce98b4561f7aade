"""coarse-to-fine and auto against the exhaustive optimum, and auto's certificates checked on the
exhaustive cost map (the claim "local optimum within r grid steps" must be true)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import MINIMAL_TASK
from hypothesis import given, settings
from hypothesis import strategies as st
from search_helpers import quadratic, small_space

from baseplace.search import AUTO_DEFAULT_BUDGETS, CachedObjective, SearchSpace, run_search
from baseplace.search.auto import APART, _search_apart, check_radius, default_budget
from baseplace.search.local import TRACE_STEP, Prober, trace_valley
from baseplace.search.result import EXACT, NOT_CONFIRMED, ParameterError


def valley(bases: np.ndarray) -> np.ndarray:
    """A narrow valley along the diagonal x = y (what the placement optima look like), its
    minimum 2.0 at the grid point (0.36, 0.36, ...), with a shallower basin far off it and an
    infeasible corner."""
    b = np.asarray(bases, dtype=float)
    along, across = (b[:, 0] + b[:, 1]) / np.sqrt(2), (b[:, 0] - b[:, 1]) / np.sqrt(2)
    cost = 2.0 + 0.5 * (along - 0.36 * np.sqrt(2)) ** 2 + 400.0 * across**2
    cost = np.minimum(cost, 2.3 + 3.0 * np.sum((b[:, :2] - [-0.7, 0.6]) ** 2, axis=1))
    if b.shape[1] > 2:
        cost = cost + 0.8 * (b[:, 2] - 0.1) ** 2
    cost[(b[:, 0] > 0.8) & (b[:, 1] < -0.8)] = np.inf
    return cost


HOLE = np.array([0.42, -0.34])


def hole(bases: np.ndarray) -> np.ndarray:
    """A broad basin (2.3 at best, far off) and the optimum, 2.0 at HOLE, in a cone only 0.05 m
    across: what the bases beneath a target look like to a lattice of a 0.02 m grid."""
    b = np.asarray(bases, dtype=float)
    broad = 2.3 + 3.0 * np.sum((b[:, :2] - [-0.7, 0.6]) ** 2, axis=1)
    r = np.linalg.norm(b[:, :2] - HOLE, axis=1)
    return np.where(r < 0.05, 2.0 + 4.0 * r, broad)


FOOT = np.array([0.24, -0.36])


def face(bases: np.ndarray) -> np.ndarray:
    """A broad basin whose lowest point, 2.3, is on the bottom face (z = -0.5) above FOOT, and the
    optimum, 2.0, on the top face straight above it, in a column 0.04 m deep and narrower than a
    grid step (3 bases of the test's grid): what a pedestal's best height at the top of its
    range looks like."""
    b = np.asarray(bases, dtype=float)
    broad = 2.3 + np.sum((b[:, :2] - FOOT) ** 2, axis=1) + 0.5 * (b[:, 2] + 0.5)
    column = (np.abs(b[:, :2] - FOOT).max(axis=1) < 0.03) & (b[:, 2] >= 0.46)
    return np.where(column, 2.0, broad)


def two_valleys(bases: np.ndarray) -> np.ndarray:
    """Two thin valleys through the whole height of :func:`volume`, along which the cost nearly
    vanishes (30 per metre from the valley's line, as an absolute signed work is near its zero):
    a winding one holding the optimum where it passes nearest a grid node, and a straight one
    whose floor (0.08) is cheaper than most of the first's nodes. What one of the benchmark's
    million-base tasks looks like (its optimum 0.019 J, its second valley 0.068 J)."""
    b = np.asarray(bases, dtype=float)
    h = b[:, 2] + 0.5  # 0 to 1 up the space
    winding = np.hypot(b[:, 0] - (-0.3037 + 0.7 * h + 0.15 * np.sin(3 * h)), b[:, 1] - (-0.4911 + 0.2 * h))
    straight = np.hypot(b[:, 0] - (-0.8913 + 0.6 * h * h), b[:, 1] - (0.8877 - 0.5 * h))
    return np.minimum(30.0 * winding, 0.08 + 30.0 * straight)


def volume() -> SearchSpace:
    """101 x 101 x 101 bases."""
    return SearchSpace.from_ranges({"x": "-1:0.02:1", "y": "-1:0.02:1", "z": "-0.5:0.01:0.5"})


def plane_space() -> SearchSpace:
    """101 x 101 bases at z = 0."""
    return SearchSpace.from_ranges({"x": "-1:0.02:1", "y": "-1:0.02:1", "z": 0.0})


def exhaustive(objective, space: SearchSpace):
    return run_search("grid", objective, space, max_points=space.size)


def neighbourhood_is_no_better(cost_map: np.ndarray, best: np.ndarray, radius: int) -> bool:
    """Every base within Chebyshev ``radius`` of ``best`` costs at least what it does."""
    box = tuple(slice(max(i - radius, 0), i + radius + 1) for i in best)
    return bool(np.nanmin(cost_map[box]) >= cost_map[tuple(best)])


@pytest.mark.parametrize("seed", range(5))
def test_coarse_to_fine_finds_the_optimum_of_a_diagonal_valley(seed: int) -> None:
    space = plane_space()
    truth = exhaustive(valley, space)
    found = run_search("coarse-to-fine", valley, space, budget=500, seed=seed)
    assert found.evaluations <= 500
    assert found.best_cost == truth.best_cost
    np.testing.assert_array_equal(found.best_indices, truth.best_indices)


def test_starts_find_a_narrow_basin_the_lattice_misses() -> None:
    """Given a start one grid step off the cone (and one far from it), every seed ends at the
    exhaustive optimum; without it, most seeds end in the broad basin."""
    space = plane_space()
    truth = exhaustive(hole, space)
    np.testing.assert_allclose(truth.best_base[:2], HOLE)
    starts = np.array([[0.44, -0.35, 0.0], [-0.9, 0.9, 0.0]])
    missed = 0
    for seed in range(6):
        found = run_search("auto", hole, space, seed=seed, max_exhaustive=0, starts=starts)
        assert found.evaluations <= 500 and found.info["starts"] == 2
        assert found.info["why"].startswith(
            "coarse-to-fine (first from the cheapest 2 of the 2 starts given)"
        )
        np.testing.assert_array_equal(found.best_indices, truth.best_indices)
        assert neighbourhood_is_no_better(truth.cost_map, found.best_indices, 2)
        missed += run_search("auto", hole, space, seed=seed, max_exhaustive=0).best_cost > truth.best_cost
    assert missed >= 3


def test_many_starts_take_at_most_a_tenth_of_the_budget() -> None:
    """The first lattice goes in three batches; the fourth is the starts, at most a tenth of the
    budget left (but 3)."""
    space = plane_space()
    starts = np.column_stack([np.linspace(-1, 1, 1000), np.linspace(1, -1, 1000), np.zeros(1000)])
    seen: list[int] = []
    found = run_search(
        "auto",
        valley,
        space,
        budget=300,
        seed=0,
        max_exhaustive=0,
        starts=starts,
        callback=lambda r: seen.append(r.evaluations),
    )
    assert found.evaluations <= 300 and found.info["starts"] == 1000
    lattice, with_starts = seen[2], seen[3]
    assert 3 <= with_starts - lattice <= (300 - lattice) // 10


A_NODE, B_NODE = np.array([20, 20, 20]), np.array([70, 70, 70])


def two_bowls(bases: np.ndarray) -> np.ndarray:
    """Round basins of :func:`volume` at the nodes A_NODE (1.0) and B_NODE (0.5, the optimum)."""
    b = np.asarray(bases, dtype=float)
    a, bb = (volume().bases(node[None, :])[0] for node in (A_NODE, B_NODE))
    return np.minimum(1.0 + 50 * np.sum((b - a) ** 2, axis=1), 0.5 + 50 * np.sum((b - bb) ** 2, axis=1))


def test_the_budget_left_searches_from_a_cheap_base_seen_far_from_the_best() -> None:
    """What DE can leave in a volume: the best base checked in the wrong basin, and a base seen
    6 grid steps from the optimum (dearer than the best). The budget left searches from there."""
    space = volume()
    truth = exhaustive(two_bowls, space)
    np.testing.assert_array_equal(truth.best_indices, B_NODE)
    probe = Prober(CachedObjective(two_bowls, space, 1000), lambda: False)
    box = np.concatenate([probe.offsets(r, ring=True) for r in (1, 2)])
    probe.costs(np.concatenate([A_NODE[None, :], probe.around(A_NODE, box)]))
    seen = B_NODE + [APART + 1, 0, 0]
    assert probe.cache.best_cost == 1.0 < probe.costs(seen[None, :])[0]  # dearer than A's best
    record = {"flat": int(space.ravel(A_NODE))}
    info = {"coarse_to_fine": record, "de": record}
    certificate = _search_apart(probe, 2, info, "before", reserve=len(box))
    assert probe.cache.best_cost == truth.best_cost
    np.testing.assert_array_equal(space.unravel(np.int64(probe.cache.best_flat)), B_NODE)
    assert certificate == "local optimum within 2 grid steps; the two searches ended at different bases"


@pytest.mark.parametrize("starts", [np.zeros((2, 2)), np.array([[0.1, np.nan, 0.0]]), np.zeros(3)])
def test_starts_of_the_wrong_shape_or_not_finite_are_refused(starts: np.ndarray) -> None:
    with pytest.raises(ParameterError, match="starts"):
        run_search("auto", hole, plane_space(), max_exhaustive=0, starts=starts)


@pytest.mark.parametrize("method", ["coarse-to-fine", "auto"])
def test_same_seed_same_result_bit_for_bit(method: str) -> None:
    space = small_space()
    runs = [
        run_search(method, quadratic, space, budget=300, seed=11, max_exhaustive=0)
        if method == "auto"
        else run_search(method, quadratic, space, budget=300, seed=11)
        for _ in range(2)
    ]
    a, b = runs
    assert a.best_cost == b.best_cost and a.certificate == b.certificate
    np.testing.assert_array_equal(a.trace, b.trace)  # every base, in the same order
    np.testing.assert_array_equal(a.history, b.history)
    other = run_search(
        method, quadratic, space, budget=300, seed=12, **({"max_exhaustive": 0} if method == "auto" else {})
    )
    assert not np.array_equal(other.trace, a.trace)  # the seed does choose something


def test_auto_searches_a_small_space_whole_and_says_so() -> None:
    space = plane_space()
    truth = exhaustive(valley, space)
    found = run_search("auto", valley, space, seed=0)  # a fast objective: the rate covers 10,201
    assert found.certificate == EXACT and found.evaluations == space.size
    assert found.info["path"] == "exhaustive" and found.info["why"].startswith("exhaustive: ")
    assert found.info["rate_bases_per_s"] > 0
    np.testing.assert_array_equal(found.cost_map, truth.cost_map)
    assert found.best_cost == truth.best_cost


def test_auto_given_a_limit_below_the_space_runs_the_portfolio() -> None:
    space = plane_space()
    truth = exhaustive(valley, space)
    found = run_search("auto", valley, space, seed=0, max_exhaustive=space.size - 1)
    assert found.info["path"] == "portfolio" and found.info["rate_bases_per_s"] is None
    assert found.info["why"].endswith("more than --max-exhaustive 10200")
    assert found.evaluations <= default_budget(space) == 500
    assert found.best_cost == truth.best_cost
    assert found.certificate.startswith("local optimum within 2 grid steps")
    assert {"coarse_to_fine", "de"} <= set(found.info)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_an_optimum_on_the_far_face_of_a_volume_is_found(seed: int) -> None:
    space = SearchSpace.from_ranges({"x": "-1:0.04:1", "y": "-1:0.04:1", "z": "-0.5:0.02:0.5"})
    truth = exhaustive(face, space)
    assert truth.best_cost == 2.0 and np.sum(truth.cost_map == 2.0) == 3  # of 132,651 bases
    found = run_search("auto", face, space, budget=2000, seed=seed, max_exhaustive=0)
    assert found.best_cost == truth.best_cost
    assert found.info["valleys_traced"] == 0  # its cost vanishes nowhere: nothing traced


@pytest.fixture(scope="module")
def two_valleys_truth():
    return exhaustive(two_valleys, volume())


@pytest.mark.parametrize("seed", range(4))
def test_the_best_node_of_a_thin_valley_is_found_by_tracing_it(seed: int, two_valleys_truth) -> None:
    # before the valleys were traced, 1 of 10 seeds found it (the others ended 0.03-0.13 above)
    found = run_search("auto", two_valleys, volume(), budget=2000, seed=seed, max_exhaustive=0)
    assert found.info["valleys_traced"] >= 2  # the straight one, whose floor is cheaper, too
    assert found.best_cost == two_valleys_truth.best_cost
    np.testing.assert_array_equal(found.best_indices, two_valleys_truth.best_indices)


def test_a_volume_given_no_budget_gets_the_larger_default(two_valleys_truth) -> None:
    """In a volume ``auto`` spends more than the 2,000 evaluations of our target there (the
    default is :data:`AUTO_DEFAULT_BUDGETS`), and a plane keeps its 500."""
    found = run_search("auto", two_valleys, volume(), seed=0, max_exhaustive=0)
    assert 2000 < found.evaluations <= AUTO_DEFAULT_BUDGETS[3] == default_budget(volume())
    assert found.best_cost == two_valleys_truth.best_cost
    assert default_budget(plane_space()) == AUTO_DEFAULT_BUDGETS[2] < found.evaluations


def test_a_valley_that_de_finds_is_traced(two_valleys_truth, monkeypatch) -> None:
    """With coarse-to-fine reduced to its first lattice, which rarely passes near a thin valley,
    DE is the one that finds the valley: it stops there and leaves the budget to the traces.
    (27 of these 30 seeds find the optimum; 13 did before DE stopped in a valley.)"""
    from baseplace.search import coarse_to_fine

    monkeypatch.setattr(coarse_to_fine, "search", lambda *args, **kwargs: None)
    hits = 0
    for seed in range(30):
        found = run_search("auto", two_valleys, volume(), budget=2000, seed=seed, max_exhaustive=0)
        hits += found.best_cost == two_valleys_truth.best_cost
    assert hits >= 22


def test_a_trace_finds_the_cheapest_node_along_its_valley(two_valleys_truth) -> None:
    space = volume()
    cost_map = two_valleys_truth.cost_map
    probe = Prober(CachedObjective(two_valleys, space), lambda: False)
    start = np.array([70, 34, 90])  # the winding valley's node nearest its line at z = 0.4 m
    assert cost_map[tuple(start)] < 0.4 and two_valleys_truth.best_indices[2] < 50  # far below
    best, best_cost, nodes = trace_valley(probe, start, float(cost_map[tuple(start)]), limit=1.0)
    heights = nodes[:, 2]
    assert heights[0] == 0 and heights[-1] == 100  # the whole height, to both edges, ascending
    assert np.all(np.diff(heights[1:-1]) == TRACE_STEP)
    assert best_cost == two_valleys_truth.best_cost  # the winding valley holds the optimum
    assert probe.cache.evaluations < 600  # of 1,030,301


def test_a_trace_holds_the_yaw_it_starts_at(two_valleys_truth) -> None:
    space = SearchSpace.from_ranges(
        {"x": "-1:0.02:1", "y": "-1:0.02:1", "z": "-0.5:0.01:0.5", "yaw": "-90:90:90"}
    )

    def turned(bases: np.ndarray) -> np.ndarray:
        return two_valleys(bases[:, :3]) + 0.01 * np.abs(bases[:, 3])  # yaw 0 is the cheapest

    probe = Prober(CachedObjective(turned, space), lambda: False)
    start = np.array([70, 34, 90, 1])  # yaw 0
    _, best_cost, nodes = trace_valley(probe, start, float(turned(space.bases(start[None]))[0]), limit=1.0)
    assert np.all(nodes[:, 3] == 1) and nodes[0, 2] == 0 and nodes[-1, 2] == 100
    assert best_cost == two_valleys_truth.best_cost
    evaluated = probe.cache.evaluated_indices()
    assert np.all(evaluated[:, 3] == 1)  # not even the box around the start turns


def test_a_budget_too_small_for_the_check_is_not_confirmed() -> None:
    found = run_search("auto", valley, plane_space(), budget=40, seed=0, max_exhaustive=0)
    assert found.evaluations <= 40 and found.certificate == NOT_CONFIRMED


def test_auto_on_the_paper_arm_reaches_the_exhaustive_optimum(tmp_path: Path) -> None:
    """A real task (Example 3, 40,401 bases): with the exhaustive path off, each seed's answer is
    the exhaustive optimum, and its certificate holds on the exhaustive cost map."""
    from baseplace.evaluate import make_objective
    from baseplace.io.taskfile import load_task_file

    (tmp_path / "ex3.yaml").write_text(MINIMAL_TASK)
    problem = load_task_file(tmp_path / "ex3.yaml").problem
    objective = make_objective(problem.robot, problem.task, problem.criterion)
    truth = exhaustive(objective, problem.space)
    for seed in range(3):
        found = run_search("auto", objective, problem.space, seed=seed, max_exhaustive=0)
        assert found.evaluations <= 500
        assert found.best_cost == truth.best_cost
        assert found.certificate.startswith("local optimum within 2 grid steps")
        assert neighbourhood_is_no_better(truth.cost_map, found.best_indices, 2)


@settings(max_examples=25)
@given(
    centre=st.tuples(st.floats(-0.9, 0.9), st.floats(-0.9, 0.9), st.floats(0.0, 0.5)),
    tilt=st.floats(-3.0, 3.0),
    seed=st.integers(0, 2**31),
    budget=st.integers(30, 400),
    starts=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-1, 1)), max_size=12),
)
def test_a_certificate_is_true_on_the_exhaustive_map(centre, tilt, seed, budget, starts) -> None:
    """Whatever the landscape, budget and starts (on the grid or off it): at most ``budget``
    evaluations, and when auto certifies a local optimum, nothing within the radius on the
    exhaustive map is cheaper."""
    space = small_space()

    def landscape(bases: np.ndarray) -> np.ndarray:
        b = np.asarray(bases, dtype=float)
        cost = (
            1.0 + np.sum((b - centre) ** 2, axis=1) + tilt * 0.1 * np.sin(7 * b[:, 0]) * np.cos(5 * b[:, 1])
        )
        cost[b[:, 0] + b[:, 1] > 1.5] = np.inf
        return cost

    truth = exhaustive(landscape, space)
    found = run_search(
        "auto",
        landscape,
        space,
        budget=budget,
        seed=seed,
        max_exhaustive=0,
        starts=np.reshape(starts, (-1, 3)),
    )
    assert found.evaluations <= budget
    assert found.best_cost >= truth.best_cost
    if found.certificate.startswith("local optimum"):
        assert neighbourhood_is_no_better(truth.cost_map, found.best_indices, check_radius(space))
    if "agree" in found.certificate:
        assert found.info["coarse_to_fine"]["cost"] == found.info["de"]["cost"] == found.best_cost


@pytest.mark.parametrize("method", ["coarse-to-fine", "auto"])
def test_a_callback_stops_the_run(method: str) -> None:
    seen: list[object] = []

    def stop_at_the_third(intermediate: object) -> bool:
        seen.append(intermediate)
        return len(seen) >= 3

    extra = {"max_exhaustive": 0} if method == "auto" else {}
    found = run_search(method, valley, plane_space(), budget=500, seed=0, callback=stop_at_the_third, **extra)
    assert not found.success and "callback" in found.message and len(seen) == 3


def test_max_exhaustive_from_the_task_file_and_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    from helpers import COARSE_TASK

    from baseplace.cli import main

    task = tmp_path / "coarse.yaml"
    task.write_text(COARSE_TASK + "method: {name: auto, max_exhaustive: 0, budget: 60}\n")
    assert main(["solve", str(task), "--json", "--quiet"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["evaluations"] <= 60 and doc["why"].endswith("more than --max-exhaustive 0")
    assert main(["solve", str(task), "--json", "--quiet", "--max-exhaustive", "441"]) == 0
    doc = json.loads(capsys.readouterr().out)  # the command line wins
    assert doc["certificate"] == EXACT and doc["evaluations"] == 441
    assert main(["solve", str(task), "--max-exhaustive", "-1"]) == 2
    assert "expected a number of bases >= 0" in capsys.readouterr().err
    task.write_text(COARSE_TASK + "method: {name: pacs, max_exhaustive: 10}\n")
    assert main(["solve", str(task)]) == 2
    err = capsys.readouterr().err.strip()
    assert "max_exhaustive apply to auto only, not to pacs" in err and len(err.splitlines()) == 1


@pytest.mark.parametrize("x", ["0", "0:0.5:0.5", "-1:0.5:1"])
def test_a_tiny_space_is_searched_whole(x: str) -> None:
    space = SearchSpace.from_ranges({"x": x, "y": 0.0, "z": 0.0})
    found = run_search("auto", valley, space, seed=0)
    assert found.certificate == EXACT and found.evaluations == space.size
