"""The report's data against independent facts: the cycle reaches the task's points (FK of the IK
solutions), its power integrates to the evaluation's work, the map's slices are the exhaustive maps,
the recommendation is the exhaustive optimum, the warnings fire when they should; the page is one
self-contained file."""

from __future__ import annotations

import dataclasses
import json
import re
import sys
from pathlib import Path

import numpy as np
import plotly.offline
import pytest
from helpers import example_robot_data

import baseplace as bp
from baseplace import study
from baseplace.cli import main
from baseplace.io.taskfile import load_task_file
from baseplace.kernels.reasons import Reason
from baseplace.report import PLOT_IDS, render
from baseplace.report import page as page_module
from baseplace.report.page import plotly_javascript
from baseplace.search import SearchSpace
from baseplace.study.report_data import LIMIT_SHARE, TIE_DISTANCE_M, cost_map, distant_tie

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ARM = bp.load_robot("paper-arm")
TASK = bp.Task(moves=(bp.Move([1.2, 0.8, 0.6], [1.4, -0.6, 1.2], duration_s=1.0),))
PROBLEM = bp.PlacementProblem(
    ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.1:1", "y": "-1:0.1:1", "z": 0}), human=[0, 0, 0]
)


@pytest.fixture(scope="module")
def ur5e() -> study.PlacementProblem:
    """The UR5e palletizing example on a coarser grid with every yaw: four moves, a cell, slices."""
    tf = load_task_file(EXAMPLES / "ur5e_palletizing.yaml")
    space = SearchSpace.from_ranges({"x": "-0.6:0.1:0.6", "y": "-0.2:0.1:0.2", "z": 0.5, "yaw": "-180:90:90"})
    return dataclasses.replace(tf.problem, space=space)


@pytest.fixture(scope="module")
def ur5e_report(ur5e: study.PlacementProblem) -> study.Report:
    return study.build_report(ur5e, "grid")


def test_the_cycle_passes_through_every_task_point(
    ur5e: study.PlacementProblem, ur5e_report: study.Report
) -> None:
    report = ur5e_report
    points = study.task_points(ur5e.task)
    assert len(report.cycles) == 2  # the designer's base is feasible here
    for c in report.cycles:
        ends = [0, *np.flatnonzero(np.diff(c.move)) + 1]  # each move's first sample
        starts = c.tool_xyz[ends]
        np.testing.assert_allclose(starts, points[:-1], atol=1e-6)
        np.testing.assert_allclose(c.tool_xyz[-1], points[-1], atol=1e-6)


def test_the_cycle_power_integrates_to_the_evaluations_work(
    ur5e: study.PlacementProblem, ur5e_report: study.Report
) -> None:
    rec = ur5e_report.recommended
    fine = study.cycle(ur5e.robot, ur5e.task, rec, "fine", samples=4001)
    joints = rec.energy_joints
    work = sum(fine.energy_j(j) for j in joints)
    # the trapezoidal rule on 4001 samples against the evaluator's Gauss quadrature
    assert work == pytest.approx(float(rec.absolute_work_j[0]), rel=1e-3)
    # rest to rest, each joint's signed work per move is its share of the potential energy change
    for m in range(len(ur5e.task.moves)):
        at = fine.move == m
        signed = np.trapezoid(fine.power_w[at], fine.time_s[at], axis=0)
        np.testing.assert_allclose(
            signed, rec.move_work_j[0, m], atol=2e-3 * np.abs(rec.move_work_j[0]).max()
        )


def test_the_map_slices_are_the_exhaustive_maps(ur5e: study.PlacementProblem) -> None:
    maps = study.cost_maps(ur5e)
    cm = cost_map(maps, ur5e.criterion)
    cost, _ = maps.cost(ur5e.criterion)
    reason = maps.any_reason().reshape(cost.shape)
    assert cm.held_axes == (3,) and len(cm.slices) == cm.slices_in_space == 4
    for k, s in enumerate(cm.slices):
        np.testing.assert_array_equal(s.cost, cost[:, :, 0, k])
        np.testing.assert_array_equal(s.reason, reason[:, :, 0, k])
    best = np.unravel_index(int(np.argmin(cost)), cost.shape)
    assert cm.optimum_slice == best[3]
    assert {Reason(r) for s in cm.slices for r in np.unique(s.reason)} >= {Reason.FEASIBLE}
    for few in (
        cost_map(maps, ur5e.criterion, max_slices=2),
        cost_map(maps, ur5e.criterion, max_bases=2 * cost.shape[0] * cost.shape[1] + 1),
    ):
        assert len(few.slices) == 2 and few.slices[few.optimum_slice].held == (ur5e.space.values[3][best[3]],)


def test_the_recommendation_is_the_exhaustive_optimum_when_the_search_misses_it() -> None:
    report = study.build_report(PROBLEM, "random", budget=5, seed=1)
    maps = study.cost_maps(PROBLEM)
    base, best = maps.best(PROBLEM.criterion)
    assert report.recommended.cost[0] == pytest.approx(best)
    np.testing.assert_allclose(report.recommended.bases[0], base)
    assert report.recommended_by == "the exhaustive search"
    assert any("above the exhaustive optimum" in w for w in report.warnings)
    assert [r.strategy for r in report.rows] == ["Designer's base", "Random (index-ed)", "Exhaustive search"]
    assert report.saving.best_cost == pytest.approx(best)


def test_a_peak_near_its_rating_is_a_warning() -> None:
    first = study.build_report(PROBLEM, "grid")
    peak = first.recommended.peak_torque_nm[0]
    rated = np.where(peak > 1e-9, peak / 0.97, np.inf)  # every moving joint at 97% of its rating
    robot = dataclasses.replace(ARM, torque_limits=rated)
    report = study.build_report(dataclasses.replace(PROBLEM, robot=robot), "grid")
    np.testing.assert_allclose(report.recommended.bases[0], first.recommended.bases[0])
    near = [w for w in report.warnings if "of its rated torque" in w]
    assert len(near) == int(np.sum(peak > 1e-9)) and all("97.0%" in w for w in near)
    assert np.nanmax(report.torque_share) >= LIMIT_SHARE
    assert not any("of its rated" in w for w in first.warnings)  # the paper's arm has no ratings


def test_a_distant_base_of_nearly_the_same_cost_is_a_tie() -> None:
    space = SearchSpace.from_ranges({"x": "0:0.1:1", "y": 0, "z": 0})
    cost = np.linspace(10.0, 20.0, space.size)
    for near, far in ((10.05, None), (10.05, 10.05)):
        values = cost.copy()
        values[1] = near  # 0.1 m from the optimum: a neighbour in its valley, not a tie
        if far is not None:
            values[8] = far  # 0.8 m away
        maps = _maps(space, values)
        tie = distant_tie(maps, PROBLEM.criterion, space.bases(np.array([0, 0, 0])))
        if far is None:
            assert tie is None
        else:
            assert tie is not None and tie[0][0] == pytest.approx(0.8) and tie[1] == pytest.approx(0.005)
            assert np.linalg.norm(tie[0][:3]) >= TIE_DISTANCE_M


def _maps(space: SearchSpace, index_ed: np.ndarray) -> study.CostMaps:
    shape = (1, *space.shape)
    values = index_ed.reshape(shape)
    return study.CostMaps.of_arrays(
        space,
        ("only",),
        feasible=np.ones(shape, dtype=bool),
        reason=np.zeros(shape, dtype=np.int64),
        index_ed=values,
        energy_j=values,
        absolute_work_j=values,
        critic_torque_nm=values,
    )


def test_the_page_is_one_self_contained_file(tmp_path: Path) -> None:
    report = study.build_report(PROBLEM, "pacs", seed=0)
    page = render(report)
    for plot in PLOT_IDS:
        assert f'id="{plot}"' in page
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=|<img[^>]+src=\"?http", page)
    assert plotly_javascript() in page  # embedded in the head
    written = bp.write_report(report, tmp_path)
    assert sorted(Path(f).name for f in written) == ["report.html", "report.json"]
    document = json.loads((tmp_path / "report.json").read_text())
    assert document["recommended"]["base"] == pytest.approx(list(report.recommended.bases[0][:3]))
    assert document["cost_map"]["slices"][0]["cost"][0][0] is None  # infeasible corner: null, not 0
    assert len(document["cycles"]) == 2 and document["warnings"] == report.warnings


def test_the_page_embeds_the_partial_bundle_built_from_plotlys_own_plotly_js(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`make` builds plotly-bundle/'s pinned plotly.js: a page embeds it when the installed plotly
    ships that version (`make test`'s newest versions), and plotly's full bundle when it does not
    (the oldest versions, `make test-min`) or when nothing was built. (Run outside `make test`
    with nothing built, the first check fails: `make src/baseplace/report/plotly-partial.min.js`.)"""
    version = plotly.offline.get_plotlyjs_version()
    full = plotly.offline.get_plotlyjs()
    pinned = json.loads((ROOT / "plotly-bundle" / "package.json").read_text())["dependencies"]["plotly.js"]
    if version == pinned:
        embedded = plotly_javascript()
        assert embedded.startswith(f"/* plotly.js {version}: ") and len(embedded) < len(full) / 2
    else:
        assert plotly_javascript() == full
    other = tmp_path / "plotly-partial.min.js"
    other.write_text("/* plotly.js 0.0.1: the traces of plotly-bundle/entry.js */\nvar Plotly = {};\n")
    monkeypatch.setattr(page_module, "PARTIAL_BUNDLE", other)
    assert plotly_javascript() == full
    monkeypatch.setattr(page_module, "PARTIAL_BUNDLE", tmp_path / "not-built.js")
    assert plotly_javascript() == full


def test_report_command_writes_the_page_and_prints_the_recommendation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r"
    assert main(["report", str(EXAMPLES / "example3.yaml"), "--out", str(out), "--quiet", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    # the task file's method is the paper's PACS, which misses Example 3's optimum (23.03 J vs 21.02 J)
    assert printed["recommended"]["found_by"] == "the exhaustive search"
    assert any(w.startswith("PACS ended") for w in printed["warnings"])
    assert {Path(f).name for f in printed["files"]} == {"report.html", "report.json"}
    assert not (out / "report.sweep").exists()  # the exhaustive pass's store is cleared at the end
    assert (out / "report.html").stat().st_size < 10e6


def test_report_of_a_bad_task_file_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: paper-arm\nmoves: []\n")
    out = tmp_path / "r"
    assert main(["report", str(bad), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("baseplace: error:") and "bad.yaml" in err and "\n" not in err
    assert not (out / "report.html").exists()


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points (P, 3) to the segment a-b, written out from the projection."""
    ab = b - a
    t = np.clip(((points - a) @ ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
    return np.asarray(np.linalg.norm(points - (a + t[:, None] * ab), axis=1))


def test_a_urdf_arm_is_drawn_from_its_collision_geometry_inside_its_capsules() -> None:
    robot = bp.load_robot(str(example_robot_data("ur_description/urdf/ur5_robot.urdf")), tip="tool0")
    drawing = robot.drawing
    assert drawing is not None and len(drawing.triangles) > 100
    caps = robot.collision
    # each body's drawn vertices lie within that body's capsules: the capsule that holds a mesh holds
    # its convex hull, and the outline's vertices are averages of the hull's
    for body in np.unique(drawing.body):
        points = drawing.vertices[drawing.body == body]
        own = np.flatnonzero(caps.body == body)
        assert len(own), f"body {body} is drawn but has no capsule"
        inside = np.min(
            [_segment_distance(points, caps.a[c], caps.b[c]) - caps.radius[c] for c in own], axis=0
        )
        assert inside.max() <= 1e-9, f"body {body}: a drawn vertex {inside.max():.3g} m outside its capsules"
    # posed at the bodies' frames: a rigid motion of each body's vertices
    q = np.array([[0.3, -1.2, 1.0, -0.4, 0.8, 0.1]])
    frames = np.concatenate([np.eye(4)[None, None], robot.forward_kinematics(q).frames], axis=1)  # body 0
    posed = drawing.posed(frames)[0]
    for body in np.unique(drawing.body):
        at = drawing.body == body
        pose = frames[0, body]
        np.testing.assert_allclose(posed[at], drawing.vertices[at] @ pose[:3, :3].T + pose[:3, 3], atol=1e-12)


def test_the_maps_slider_steps_hold_every_slice(ur5e_report: study.Report) -> None:
    from baseplace.report.figures import DIGITS, cost_map_figure

    cm = ur5e_report.cost_map
    assert cm is not None and len(cm.slices) == 4
    fig = cost_map_figure(ur5e_report)
    steps = fig.layout.sliders[0].steps
    assert fig.layout.sliders[0].active == cm.optimum_slice
    for step, piece in zip(steps, cm.slices, strict=True):
        z = np.array(step.args[0]["z"][0], dtype=float)  # None (infeasible) becomes NaN
        expected = np.where(np.isfinite(piece.cost), piece.cost, np.nan).T
        np.testing.assert_allclose(z, expected, rtol=10.0 ** (1 - DIGITS), equal_nan=True)
        assert piece.label in step.args[1]["title.text"] and step.label == piece.label


def test_open_hands_the_page_to_the_web_browser(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    opened: list[str] = []
    monkeypatch.setattr("webbrowser.open", lambda url: opened.append(url) or True)
    task = tmp_path / "line.yaml"
    task.write_text(
        "robot: paper-arm\nmoves:\n  - {start: [1.2, 0.8, 0.6], goal: [1.4, -0.6, 1.2], duration: 1.0}\n"
        "human: [0, 0, 0]\nsearch: {x: '-1:0.5:1', y: '-1:0.5:1', z: 0}\n"
    )
    out = tmp_path / "r"
    assert main(["report", str(task), "--out", str(out), "--quiet", "--open"]) == 0
    assert opened == [(out / "report.html").resolve().as_uri()]


def test_a_report_stopped_in_its_exhaustive_pass_resumes_to_the_same_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # 201 x 101 bases: the exhaustive pass takes two steps, the first one stored before the stop
    # (one step per pass of the maps, not READ_AHEAD_STEPS, so that the stop is in the second)
    monkeypatch.setattr(sys.modules["baseplace.study.cost_maps"], "READ_AHEAD_STEPS", 1)
    problem = bp.PlacementProblem(
        ARM, TASK, SearchSpace.from_ranges({"x": "-1:0.01:1", "y": "-1:0.02:1", "z": 0}), human=[0, 0, 0]
    )
    step = study.sweep_chunk(ARM, TASK)

    def stop_in_the_second_step(done: int, total: int, note: str) -> None:
        if note == "bases evaluated" and done > step:  # the first step is on disk
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        study.build_report(
            problem, "random", budget=20, progress=stop_in_the_second_step, store=tmp_path / "s"
        )
    notes: list[str] = []
    resumed = study.build_report(
        problem, "random", budget=20, progress=lambda d, t, n: notes.append(n), store=tmp_path / "s"
    )
    assert notes.count("bases evaluated (resumed)") == 1
    whole = study.build_report(problem, "random", budget=20)
    assert resumed.cost_map is not None and whole.cost_map is not None
    np.testing.assert_array_equal(resumed.cost_map.slices[0].cost, whole.cost_map.slices[0].cost)
    np.testing.assert_array_equal(resumed.cost_map.slices[0].reason, whole.cost_map.slices[0].reason)
    np.testing.assert_array_equal(resumed.recommended.bases, whole.recommended.bases)
    assert resumed.warnings == whole.warnings
