"""The command line end to end: subprocesses on the shipped examples and on broken task files,
and in-process ``main(argv)`` calls for the rest (faster: no interpreter start-up)."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import COARSE_TASK
from numpy.testing import assert_allclose

from baseplace.cli import main
from baseplace.evaluate import evaluate
from baseplace.io.taskfile import TaskFileError, load_task_file

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE3 = ROOT / "examples" / "example3.yaml"

COARSE = COARSE_TASK


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "baseplace.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )


@pytest.fixture
def coarse(tmp_path: Path) -> Path:
    """Example 3 on a 0.1 m grid: 21 x 21 = 441 bases."""
    path = tmp_path / "coarse.yaml"
    path.write_text(COARSE)
    return path


def run_main(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


# ---------------------------------------------------------------------------------------------
# evaluate


def test_evaluate_json_agrees_with_the_python_api() -> None:
    proc = cli("evaluate", str(EXAMPLE3), "--base", "-0.5", "-0.13", "0", "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    tf = load_task_file(EXAMPLE3)
    ev = evaluate(tf.robot, tf.task, np.array([[-0.5, -0.13, 0.0]]), tf.criterion)
    assert doc["base"] == [-0.5, -0.13, 0.0]
    assert doc["feasible"] is True and doc["reason"] == "feasible"
    for key in ("energy_j", "index_ed", "critic_torque_nm", "pacs_t", "absolute_work_j"):
        assert_allclose(doc[key], getattr(ev, key)[0], rtol=1e-12, err_msg=key)
    assert_allclose(doc["peak_torque_nm"], ev.peak_torque_nm[0], rtol=1e-12)
    assert_allclose(doc["joint_work_j"], ev.move_work_j[0].sum(axis=0), rtol=1e-12, atol=1e-12)
    assert doc["configuration"] == ev.labels[ev.configuration[0]]


def test_evaluate_text_accepts_negative_numbers_in_every_form(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run_main(capsys, "evaluate", str(EXAMPLE3), "--base", "-5e-1", "-1.3e-1", "0")
    assert status == 0
    assert "[-0.5 -0.13 0]" in out and "index-ed" in out
    status, out, _ = run_main(capsys, "evaluate", str(EXAMPLE3), "--base=-0.5,-0.13,0,30", "--json")
    assert status == 0
    doc = json.loads(out)
    assert doc["base"] == [-0.5, -0.13, 0.0] and doc["yaw_deg"] == pytest.approx(30.0)


def test_evaluate_reports_why_a_base_is_infeasible(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run_main(capsys, "evaluate", str(EXAMPLE3), "--base", "-1", "-1", "0", "--json")
    assert status == 0
    doc = json.loads(out)
    assert doc["feasible"] is False and "out of reach" in doc["reason"]
    assert doc["energy_j"] is None and doc["cost"] is None  # JSON null, not NaN


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--base", "-0.5", "-0.13"], "expected 3 numbers"),
        (["--base", "nan", "0", "0"], "finite"),
        ([], "--base"),
    ],
)
def test_bad_base_arguments(capsys: pytest.CaptureFixture[str], args: list[str], needle: str) -> None:
    status, out, err = run_main(capsys, "evaluate", str(EXAMPLE3), *args)
    assert status == 2 and out == ""
    assert err.startswith("baseplace: error: ") and needle in err and err.count("\n") == 1


# ---------------------------------------------------------------------------------------------
# solve


def test_solve_json_by_subprocess(coarse: Path) -> None:
    proc = cli("solve", str(coarse), "--budget", "60", "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    for key in ("method", "best_base", "best_cost", "evaluations", "wall_s", "history", "human", "best"):
        assert key in doc, key
    # auto, the default: a 441-base space is searched whole, whatever the budget
    assert doc["method"] == "auto" and doc["certificate"] == "exact (exhaustive)"
    assert doc["evaluations"] == 441 and doc["why"].startswith("exhaustive: ")
    assert doc["best_cost"] == pytest.approx(doc["best"]["index_ed"], rel=1e-12)
    assert doc["best_cost"] < doc["human"]["index_ed"]
    history = [h for h in doc["history"] if h is not None]  # None: nothing feasible yet (inf)
    assert history == sorted(history, reverse=True)  # best so far never rises


@pytest.mark.parametrize(
    "method", ["pacs", "pacs-t", "grid", "random", "de", "cmaes", "coarse-to-fine", "auto"]
)
def test_solve_every_method(capsys: pytest.CaptureFixture[str], coarse: Path, method: str) -> None:
    extra = ["--max-exhaustive", "0"] if method == "auto" else []
    status, out, _ = run_main(
        capsys, "solve", str(coarse), "--method", method, "--budget", "40", "--json", *extra
    )
    assert status == 0
    doc = json.loads(out)
    assert doc["method"] == method
    assert doc["best"]["feasible"] is True
    if method == "grid":
        assert doc["evaluations"] == 441
    else:
        assert doc["evaluations"] <= 40
    assert doc["criterion"] == ("pacs-t" if method == "pacs-t" else "index-ed")


def test_solve_same_seed_same_answer(capsys: pytest.CaptureFixture[str], coarse: Path) -> None:
    answers = []
    for _ in range(2):
        status, out, _ = run_main(capsys, "solve", str(coarse), "--budget", "40", "--seed", "3", "--json")
        assert status == 0
        answers.append(json.loads(out)["best_base"])
    assert answers[0] == answers[1]


def test_solve_gamma_means_pacs_t_and_text_shows_both_bases(
    capsys: pytest.CaptureFixture[str], coarse: Path
) -> None:
    status, out, _ = run_main(capsys, "solve", str(coarse), "--budget", "40", "--gamma", "2")
    assert status == 0
    assert "PACS-T (gamma=2)" in out and "Human base" in out and "Best found" in out


def test_solve_writes_files_atomically(
    capsys: pytest.CaptureFixture[str], coarse: Path, tmp_path: Path
) -> None:
    out_dir = tmp_path / "solve"
    status, _, _ = run_main(capsys, "solve", str(coarse), "--budget", "40", "--out", str(out_dir), "--quiet")
    assert status == 0
    names = sorted(p.name for p in out_dir.iterdir())
    for stem in ("convergence", "torques", "arm3d"):
        assert f"{stem}.png" in names and f"{stem}.svg" in names
    assert "solve.json" in names
    assert not [n for n in names if n.endswith(".tmp")]
    json.loads((out_dir / "solve.json").read_text())


def test_grid_refuses_a_large_space(capsys: pytest.CaptureFixture[str], coarse: Path) -> None:
    status, out, err = run_main(capsys, "solve", str(coarse), "--method", "grid", "--max-grid", "100")
    assert status == 2 and out == ""
    assert "441 bases" in err and "coarse.yaml: search:" in err


def test_debug_re_raises(coarse: Path) -> None:
    with pytest.raises(TaskFileError):
        main(["solve", str(coarse.with_name("absent.yaml")), "--debug"])


# ---------------------------------------------------------------------------------------------
# compare, map, demo


def test_compare_table_and_figures(capsys: pytest.CaptureFixture[str], coarse: Path, tmp_path: Path) -> None:
    out_dir = tmp_path / "cmp"
    status, out, _ = run_main(
        capsys, "compare", str(coarse), "--budget", "40", "--out", str(out_dir), "--json"
    )
    assert status == 0
    doc = json.loads(out)
    strategies = [r["strategy"] for r in doc["rows"]]
    gammas = ("gamma=0", "gamma=1", "gamma=2", "gamma=4")
    assert strategies == (
        ["Human", "PACS", "Auto (index-ed)"]
        + [f"PACS-T, {g}" for g in gammas]
        + ["Optimum, index-ed"]
        + [f"Optimum, {g}" for g in gammas]
    )
    rows = {r["strategy"]: r for r in doc["rows"]}
    assert rows["Optimum, index-ed"]["index_ed"] <= rows["PACS"]["index_ed"] + 1e-9
    assert rows["Optimum, gamma=0"]["energy_j"] <= rows["PACS-T, gamma=0"]["energy_j"] + 1e-9
    assert rows["Optimum, index-ed"]["evaluations"] == 441
    # auto searched the 441 bases whole: the optimum's row, exactly
    assert rows["Auto (index-ed)"]["index_ed"] == rows["Optimum, index-ed"]["index_ed"]
    for r in doc["rows"]:
        assert {"base", "index_ed", "energy_j", "critic_torque_nm", "evaluations", "wall_s"} <= set(r)
    names = {p.name for p in out_dir.iterdir()}
    for stem in ("surface_index-ed", "surface_energy", "convergence", "convergence_all", "torques", "arm3d"):
        assert {f"{stem}.png", f"{stem}.svg"} <= names, stem
    assert {"compare.json", "compare.txt"} <= names


def test_compare_text_has_the_paper_columns(capsys: pytest.CaptureFixture[str], coarse: Path) -> None:
    status, out, _ = run_main(capsys, "compare", str(coarse), "--budget", "30", "--quiet")
    assert status == 0
    header = out.splitlines()[2]
    for column in (
        "Strategy",
        "O_B [m]",
        "Index-ed",
        "Energy [J]",
        "max τ_critic [N·m]",
        "evals",
        "wall [s]",
    ):
        assert column in header


def test_map_writes_data_and_figure(capsys: pytest.CaptureFixture[str], coarse: Path, tmp_path: Path) -> None:
    out_dir = tmp_path / "map"
    status, out, _ = run_main(capsys, "map", str(coarse), "--out", str(out_dir), "--json")
    assert status == 0
    doc = json.loads(out)
    data = np.load(out_dir / "map.npz")
    assert data["cost"].shape == (21, 21, 1)
    infeasible = ~data["feasible"]
    assert infeasible.any() and np.all(np.isinf(data["cost"][infeasible]))  # never zero
    assert np.isnan(data["index_ed_j"][infeasible]).all()
    i = np.unravel_index(np.argmin(data["cost"]), data["cost"].shape)
    assert doc["best_cost"] == pytest.approx(float(data["cost"][i]))
    tf = load_task_file(coarse)
    ev = evaluate(tf.robot, tf.task, np.array([doc["best_base"]]), tf.criterion)
    assert_allclose(ev.cost[0], doc["best_cost"], rtol=1e-12)
    assert (out_dir / "map.png").stat().st_size > 10_000 and (out_dir / "map.svg").exists()


def test_demo_runs_from_the_package(tmp_path: Path) -> None:
    proc = cli("demo", "--out", str(tmp_path / "demo"), "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Optimum, index-ed" in proc.stdout and "PACS-T, gamma=4" in proc.stdout
    assert "Auto (index-ed)" in proc.stdout
    assert proc.stderr == ""  # no warning (auto's history starts at inf: the figure copes)
    assert (tmp_path / "demo" / "surface_index-ed.png").exists()


# ---------------------------------------------------------------------------------------------
# robots, export-urdf


def test_robots_json(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run_main(capsys, "robots", "--json")
    assert status == 0
    robots = {r["name"]: r for r in json.loads(out)["robots"]}
    assert robots["paper-arm"]["joints"] == 6 and robots["paper-arm"]["critic_joint"] == 2


def test_export_urdf(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    target = tmp_path / "arm.urdf"
    status, _, _ = run_main(capsys, "export-urdf", "paper-arm", "-o", str(target))
    assert status == 0 and target.read_text().lstrip().startswith("<?xml")
    status, _, err = run_main(capsys, "export-urdf", "no-such-arm")
    assert status == 2 and "unknown robot" in err


# ---------------------------------------------------------------------------------------------
# broken task files, by subprocess: exit 2, one line naming file and field, no traceback


def _broken(text_edit: tuple[str, str] | None = None, append: str = "") -> str:
    text = COARSE
    if text_edit is not None:
        assert text_edit[0] in text
        text = text.replace(*text_edit)
    return text + append


BROKEN_CLI = {
    "malformed": ("robot: paper-arm\nmoves: [\n", "line 3"),
    "missing field": (_broken(("    duration: 1.0\n", "")), "moves[0].duration"),
    "unknown field": (_broken(append="speed: 3\n"), "speed: unknown field"),
    "unknown robot": (_broken(("paper-arm", "kuka-kr16")), "robot: unknown robot"),
    "unreachable": (_broken(("[1.2, 0.8, 0.6]", "[9, 0.8, 0.6]")), "search: no base can do this task"),
    "nan": (_broken(("[1.2, 0.8, 0.6]", "[1.2, .nan, 0.6]")), "moves[0].start"),
    "zero duration": (_broken(("duration: 1.0", "duration: 0")), "moves[0].duration: expected 0.001 to"),
    "negative duration": (_broken(("duration: 1.0", "duration: -1")), "moves[0].duration: expected 0.001"),
    "zero step": (_broken(('x: "-1:0.1:1"', 'x: "-1:0:1"')), "search.x"),
    "grid too large": (_broken(('x: "-1:0.1:1"', 'x: "-1:1e-12:1"')), "search.x"),
}


@pytest.mark.parametrize("case", sorted(BROKEN_CLI))
def test_broken_task_file_by_subprocess(tmp_path: Path, case: str) -> None:
    text, needle = BROKEN_CLI[case]
    path = tmp_path / f"{case.replace(' ', '_')}.yaml"
    path.write_text(text)
    # --quiet: on a busy machine the reach check of "unreachable" passes 1 s and shows progress
    proc = cli("solve", str(path), "--budget", "20", "--quiet")
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"baseplace: error: {path}: "), lines[0]
    assert needle in lines[0], lines[0]


def test_missing_file_by_subprocess(tmp_path: Path) -> None:
    proc = cli("evaluate", str(tmp_path / "absent.yaml"), "--base", "0", "0", "0")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip() == f"baseplace: error: {tmp_path / 'absent.yaml'}: no such file"


def test_space_too_large_for_the_grid_by_subprocess(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text(
        COARSE.replace('x: "-1:0.1:1"', 'x: "-1:0.0001:1"').replace('y: "-1:0.1:1"', 'y: "-1:0.0001:1"')
    )
    proc = cli("solve", str(path), "--method", "grid", "--quiet")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "400,040,001 bases" in proc.stderr and proc.stderr.count("\n") == 1


@pytest.mark.parametrize("broken", sorted(BROKEN_CLI))
def test_broken_task_file_in_process(capsys: pytest.CaptureFixture[str], tmp_path: Path, broken: str) -> None:
    text, needle = BROKEN_CLI[broken]
    path = tmp_path / "t.yaml"
    path.write_text(text)
    for command in (
        ["evaluate", str(path), "--base", "0", "0", "0"],
        ["compare", str(path)],
        ["map", str(path)],
    ):
        status, out, err = run_main(capsys, *command, "--quiet")  # no progress of a slow check
        if broken == "unreachable" and command[0] == "evaluate":
            assert status == 0  # evaluating one base is fine: it reports the base as infeasible
            continue
        assert status == 2 and out == "", (command, err)
        assert needle in err and err.count("\n") == 1


def loaded_by(argv: list[str], modules: tuple[str, ...]) -> tuple[list[str], str]:
    """Which of ``modules`` a fresh interpreter has imported after ``baseplace ARGV``, and what
    the command printed."""
    code = (
        "import sys\n"
        "from baseplace.cli import main\n"
        f"assert main({argv!r}) == 0\n"
        f"print(sorted(m for m in {modules!r} if m in sys.modules))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    *printed, loaded = run.stdout.strip().splitlines()
    return ast.literal_eval(loaded), "\n".join(printed)


def test_help_loads_no_compiled_kernels() -> None:
    """``baseplace --help`` builds the parser from the tables of names and defaults alone: numba,
    scipy and the study layer (about half a second of imports) load only for a real command."""
    modules = ("numba", "scipy", "baseplace.study", "baseplace.kernels.distance")
    assert loaded_by(["--help"], modules)[0] == []


def test_robots_loads_neither_the_task_file_schema_nor_the_study_layer() -> None:
    """``baseplace robots`` needs the robot models alone: each command loads its own module, so
    the task file's pydantic schema and the study layer (a third of its start-up) stay out."""
    modules = ("pydantic", "baseplace.io.taskfile", "baseplace.study", "baseplace.search.auto")
    loaded, printed = loaded_by(["robots", "--json"], modules)
    assert loaded == []
    assert '"ur5e"' in printed  # and it listed the robots
