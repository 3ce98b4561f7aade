"""Trade-off fronts: the filter against brute force, the exact front against the exhaustive optima
of each objective alone and against a fresh evaluation of every point, and NSGA-II's front."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import COARSE_TASK
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import baseplace as bp
from baseplace import study
from baseplace.cli import main
from baseplace.search import SearchSpace

ARM = bp.load_robot("paper-arm")
TASK = bp.Task(moves=(bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),))
SPACE = SearchSpace.from_ranges({"x": "-1:0.1:1", "y": "-1:0.1:1", "z": 0})
PROBLEM = bp.PlacementProblem(ARM, TASK, SPACE, human=[0, 0, 0])


def dominated(row: np.ndarray, others: np.ndarray) -> bool:
    return bool(np.any(np.all(others <= row, axis=1) & np.any(others < row, axis=1)))


@settings(max_examples=60)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(1, 60), st.integers(2, 3)),
        elements=st.one_of(st.integers(0, 6).map(float), st.just(np.inf), st.just(np.nan)),
    )
)
def test_the_filter_keeps_exactly_the_non_dominated_rows(values: np.ndarray) -> None:
    kept = study.non_dominated(values)
    finite = values[np.all(np.isfinite(values), axis=1)]
    assert len(set(kept.tolist())) == len(kept)
    for i in kept:  # nothing finite dominates a kept row, and no two kept rows are equal
        assert np.all(np.isfinite(values[i])) and not dominated(values[i], finite)
    assert len(np.unique(values[kept], axis=0)) == len(kept)
    for row in finite:  # every finite row is dominated by, or equal to, a kept one
        assert dominated(row, values[kept]) or np.any(np.all(values[kept] == row, axis=1))


@pytest.mark.parametrize(
    "objectives", [("energy", "critic-torque"), ("index-ed", "absolute-work", "critic-torque")]
)
def test_the_exact_front_holds_each_objectives_optimum_and_evaluates_again(objectives) -> None:
    front = study.pareto_front(PROBLEM, objectives)
    assert front.exact and front.method == "exhaustive" and len(front.bases) >= 2
    maps = study.cost_maps(PROBLEM)
    assert front.evaluations == len(maps.labels) * SPACE.size
    # the front's best value of each objective is that objective's exhaustive optimum (absolute
    # work from a pass of its own: a map's energy is in its criterion's energy mode)
    minimised = {"energy": "energy", "index-ed": "index-ed", "absolute-work": "absolute-work"}
    minimised["critic-torque"] = "peak-torque"
    for j, name in enumerate(objectives):
        alone = bp.Criterion(minimised[name])
        _, best = study.cost_maps(PROBLEM, alone).best(alone)
        assert front.values[:, j].min() == pytest.approx(best, rel=1e-9)
    assert np.all(np.diff(front.values[:, 0]) >= 0)  # sorted along the first objective
    # every point, evaluated afresh at its base in its configuration, has the values shown
    for base, label, row in zip(front.bases, front.configurations, front.values, strict=True):
        ev = study.PlacementProblem(ARM, replace(TASK, configuration=label), SPACE).evaluate(base)
        assert ev.feasible[0]
        shown = [getattr(ev, study.OBJECTIVES[n][0])[0] for n in objectives]
        np.testing.assert_allclose(shown, row, rtol=1e-9, atol=1e-9)


def test_beyond_max_grid_nsga2_finds_a_front_of_real_points_reproducibly() -> None:
    exact = study.pareto_front(PROBLEM, ("energy", "critic-torque"))
    found = [
        study.pareto_front(PROBLEM, ("energy", "critic-torque"), max_grid=100, budget=400, seed=3)
        for _ in range(2)
    ]
    a, b = found
    assert not a.exact and a.method == "nsga-ii" and a.evaluations <= 400
    np.testing.assert_array_equal(a.values, b.values)  # same seed, same front
    assert a.configurations == b.configurations
    # no point of the found front beats the exact front: each is dominated by or on it
    for row in a.values:
        assert dominated(row, exact.values) or np.any(
            np.all(np.isclose(exact.values, row, rtol=1e-9), axis=1)
        )
    # and it gets near the exact front's ends
    assert a.values[:, 0].min() <= 1.05 * exact.values[:, 0].min()
    assert a.values[:, 1].min() <= 1.05 * exact.values[:, 1].min()


def test_pareto_json_and_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    task = tmp_path / "coarse.yaml"
    task.write_text(COARSE_TASK)
    out = tmp_path / "front"
    assert (
        main(
            [
                "pareto",
                str(task),
                "--objectives",
                "energy,critic-torque",
                "--json",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["objectives"] == ["energy", "critic-torque"] and doc["exact"] is True
    point = doc["front"][0]
    assert {"base", "configuration", "energy_j", "critic_torque_nm"} <= set(point)
    assert [m["label"] for m in doc["marked"]] == ["Human base"] + [
        f"PACS-T, gamma={g}" for g in (0, 1, 2, 4)
    ]
    for name in ("pareto.json", "pareto.png", "pareto.svg"):
        assert (out / name).stat().st_size > 0
    # every PACS-T answer is on the front or behind it, never ahead of an exact front
    front = np.array([[p["energy_j"], p["critic_torque_nm"]] for p in doc["front"]])
    for marked in doc["marked"][1:]:
        row = np.array([marked["energy_j"], marked["critic_torque_nm"]])
        assert dominated(row, front) or np.any(np.all(np.isclose(front, row, rtol=1e-9), axis=1))


@pytest.mark.parametrize(
    "objectives, message",
    [
        ("energy,speed", "unknown objective 'speed'"),
        ("energy", "expected two or three distinct objectives"),
        ("energy,energy", "expected two or three distinct objectives"),
    ],
)
def test_bad_objectives_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], objectives, message
) -> None:
    task = tmp_path / "coarse.yaml"
    task.write_text(COARSE_TASK)
    assert main(["pareto", str(task), "--objectives", objectives]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and "--objectives" in err[0]
