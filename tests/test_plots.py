"""Figures: every plot function draws plain data and saves PNG and SVG atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from baseplace import plots


def _map() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x = np.linspace(-1, 1, 31)
    y = np.linspace(-1, 1, 21)
    X, Y = np.meshgrid(x, y, indexing="ij")
    cost = 20 + 30 * (X - 0.3) ** 2 + 10 * Y**2
    cost[X < -0.5] = np.inf  # infeasible strip
    cost[0, 0] = np.nan
    return x, y, cost


def _check_saved(figure: Figure, folder: Path, stem: str) -> None:
    written = plots.save(figure, folder, stem)
    assert written == [str(folder / f"{stem}.png"), str(folder / f"{stem}.svg")]
    png = (folder / f"{stem}.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000
    assert (folder / f"{stem}.svg").read_text().lstrip().startswith("<?xml")
    assert not list(folder.glob("*.tmp"))


def test_cost_map_hatches_infeasible_bases(tmp_path: Path) -> None:
    x, y, cost = _map()
    figure = plots.plot_cost_map(
        x,
        y,
        cost,
        cost_label="index-ed [J]",
        markers=[("Human", [0.0, 0.0]), ("PACS", [0.3, 0.0]), ("none found", [np.nan, np.nan])],
        title="test map",
    )
    contour = figure.axes[1]
    labels = [t.get_text() for t in figure.legends[0].get_texts()]  # one legend below the panels
    assert any(label.startswith("Human") for label in labels)
    assert any("infeasible" in label for label in labels)
    assert not any(label.startswith("none found") for label in labels)  # a NaN base is not drawn
    assert contour.get_xlabel() == "x [m]" and contour.get_ylabel() == "y [m]"
    _check_saved(figure, tmp_path, "map")


def test_cost_map_without_feasible_bases(tmp_path: Path) -> None:
    x, y, _ = _map()
    figure = plots.plot_cost_map(x, y, np.full((31, 21), np.inf), title="nothing reachable")
    assert "no feasible base" in figure.axes[0].texts[0].get_text()
    _check_saved(figure, tmp_path, "empty")


def test_search_progress_and_convergence(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    history = np.minimum.accumulate(rng.uniform(20, 40, 30))
    path = rng.uniform(-1, 1, (30, 3))
    path[:, 2] = 0.0
    trace = rng.uniform(-1, 1, (30, 5, 3))
    trace[..., 2] = 0.0
    figure = plots.plot_search_progress(
        history, path, trace, ("x", "y", "z"), cost_label="index-ed [J]", initial_cost=45.0
    )
    assert figure.axes[0].get_xlabel() == "iteration"
    legend = [t.get_text() for t in figure.axes[1].get_legend().get_texts()]
    assert legend == ["x [m]", "y [m]", "z [m] (fixed)"]
    _check_saved(figure, tmp_path, "progress")
    figure = plots.plot_convergence([("a", np.r_[1.0, history / 45]), ("b", np.ones(5))], ylabel="relative")
    _check_saved(figure, tmp_path, "convergence")


def test_torque_profiles_share_a_scale(tmp_path: Path) -> None:
    t = np.linspace(0, 1, 50)
    tau = np.stack([np.sin(2 * np.pi * t) * (j + 1) * 10 for j in range(6)], axis=-1)
    figure = plots.plot_torque_profiles(
        [("PACS", t, tau), ("other", t, 2 * tau)], (0, 1, 2), 1, tuple(f"joint{j + 1}" for j in range(6))
    )
    left, right = figure.axes[:2]
    assert left.get_ylim() == right.get_ylim()
    assert left.get_ylabel() == "joint torque [N·m]" and left.get_xlabel() == "time [s]"
    assert any("critic" in t.get_text() for t in left.get_legend().get_texts())
    _check_saved(figure, tmp_path, "torques")


def test_arm_3d(tmp_path: Path) -> None:
    arm = np.array(
        [[[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0.2]], [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0.2]]]
    )
    path = np.stack([np.linspace(1, 0, 20), np.linspace(0, 1, 20), np.full(20, 0.2)], axis=-1)
    figure = plots.plot_arm_3d(
        [("Human", [0, 0, 0], arm, path)], np.array([[1, 0, 0.2], [0, 1, 0.2]]), title="arm"
    )
    ax = figure.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
    _check_saved(figure, tmp_path, "arm")


def test_save_leaves_no_partial_file_on_failure(tmp_path: Path) -> None:
    figure = plots.plot_convergence([("a", np.ones(3))])
    with pytest.raises(ValueError):
        plots.save(figure, tmp_path, "bad", formats=("not-a-format",))
    assert list(tmp_path.iterdir()) == []


def test_matplotlib_stays_inside_plots() -> None:
    root = Path(__file__).resolve().parents[1] / "src" / "baseplace"
    offenders = [
        str(p.relative_to(root))
        for p in root.rglob("*.py")
        if "plots" not in p.parts and "matplotlib" in p.read_text(encoding="utf-8")
    ]
    assert offenders == []


def test_torque_profile_follows_each_moves_payload() -> None:
    """The static torque at a pick (loaded) and at the following rest (empty) differ by the
    payload's gravity moment: the figure must not plot every move loaded."""
    import baseplace as bp
    from baseplace.evaluate import evaluate
    from baseplace.study import torque_profile

    arm = bp.load_robot("paper-arm")
    a, b = [1.5, 0.0, 1.0], [0.0, 1.5, 1.0]  # both 1.5 m out at shoulder height
    task = bp.Task((bp.Move(a, b, payload_kg=5.0), bp.Move(b, a, payload_kg=0.0)), configuration="front-up")
    ev = evaluate(arm, task, np.zeros((1, 3)))
    profile = torque_profile(arm, task, ev, "test", samples=11)
    end_loaded, start_empty = profile.torque_nm[10, 1], profile.torque_nm[11, 1]
    # at rest the shoulder holds the payload 1.5 m out: 5 kg * 9.81 m/s^2 * 1.5 m
    np.testing.assert_allclose(end_loaded - start_empty, 5.0 * 9.81 * 1.5, rtol=1e-9)
