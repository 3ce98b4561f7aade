"""How close does each search method get to the exhaustive optimum, budget by budget?

For every task the exhaustive search gives the true optimum on the grid; every method then runs
for several seeds at each budget of distinct evaluations, from the task's human base. Per group of
tasks, method and budget the table gives the median, 90th percentile and worst gap to the optimum
(%), the share of runs that hit the optimum, and the median number of distinct evaluations.
``auto`` runs with ``max_exhaustive=0`` (the exhaustive path off), so it is measured as the search
it falls back to, with the starts ``solve`` gives it (the bases beneath the task's targets); its
certificates are counted apart.

Tasks (choices ours, not the paper's):

- 2-D, paper arm: the paper's Examples 3, 4 and 5 (points from docs/conventions.md; Example 4's
  grid x, y in -2:0.02:2, z = 0, human base [0, 0, 0]), Example 3 under PACS-T (gamma = 1), and
  20 seeded random tasks: 1 or 2 moves of 1 s between 2 or 3 wrist points, each within reach
  (0.15 m to 1.95 m of the shoulder) from at least 70% of the grid x, y in -1:0.01:1, z = 0.
- 2-D, UR5e: 4 seeded random tasks of 2 or 3 tool poses pointing down, 0.3 m to 0.7 m from the
  grid's centre and 0.05 m to 0.5 m high, over x, y in -0.4:0.02:0.4 (1,681 bases).
- The shipped industrial examples (UR5e palletizing, UR10e machine tending, Puma 560 pick and
  place: x, y and yaw, with their cells), from their task files.
- 3-D, paper arm (about a million bases each): Example 1 (101^3 bases) and 72 seeded random
  tasks over x, y in -1:0.02:1, z in -0.5:0.01:0.5 (``--volume-tasks``), grouped by twelve in
  the order they were added: ``auto`` was tuned on Example 1 and c00-c03; c04-c11 were added
  to see how far that holds; c12-c23 were added and measured before the change they then led
  to (the volume's searches from the bases seen); c24-c35 were added after it, and then used
  to choose between two variants. c36-c47 were added next and measured before and after one
  change (DE stops in a valley it finds), which was made on a synthetic test and not tuned on
  them. c48-c59 were added after that and measured before anything was changed at 2,000
  evaluations; ``auto``'s default budget in a volume was then chosen on all 61 tasks. c60-c71
  were added last and measured as the code stood: they are the held-out set, until a change
  is chosen on them.

Every task also gets ``auto`` with no budget given (``dflt``: its default, 500 on a plane,
10,000 in a volume), as ``solve`` runs it.

Run ``python benchmarks/bench_search.py --jobs 2 --lookup`` (searches read the exhaustive cost map,
so that the run measures the searches, not the dynamics; over an hour on 2 cores, most of it
the exhaustive maps of the 73 volume tasks: about 20 minutes with those maps kept from an
earlier run), or ``--quick`` for a smoke run. ``--maps DIR`` keeps those maps in DIR and reads them
back on the next run, for the same tasks (delete DIR after a change to the evaluator or a
robot: the maps are then stale).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from baseplace import Criterion, Move, Task, load_robot
from baseplace.evaluate import make_objective
from baseplace.io.taskfile import load_task_file
from baseplace.search import SearchSpace, run_search
from baseplace.study.problem import beneath_targets

#: label -> (method, extra parameters). "pacs" is the paper's PACS (MaxIt = budget // n_a, so
#: repeats leave part of the distinct budget unspent).
METHODS: dict[str, tuple[str, dict]] = {
    "pacs": ("pacs", {}),
    "random": ("random", {}),
    "de": ("de", {}),
    "cmaes": ("cmaes", {}),
    "c2f": ("coarse-to-fine", {}),
    "auto": ("auto", {"max_exhaustive": 0}),
}
BUDGETS = (100, 250, 500, 1000, 2000)
#: The budget key of ``auto``'s runs with no budget given (its default: 500 on a plane, 10,000
#: in a volume), which every task gets too.
DEFAULT = 0
SHOULDER_M = 1.0  # paper-arm: the shoulder is 1 m above the base
REACH_M = (0.15, 1.95)  # kept inside the arm's 0..2 m reach from the shoulder
DOWN = np.diag([1.0, -1.0, -1.0])  # a tool pointing down: roll 180 deg


@dataclass(frozen=True)
class Case:
    name: str
    group: str
    points: tuple[tuple[float, ...], ...]
    ranges: tuple[tuple[str, str | float], ...]
    initial: tuple[float, float, float]
    criterion: str = "index-ed"
    gamma: float = 1.0
    robot: str = "paper-arm"
    file: str = ""  # a shipped task file instead of the fields above

    def problem(self) -> tuple[object, SearchSpace, np.ndarray, np.ndarray]:
        """The objective, the space, the human base and the bases beneath the targets (the
        starts ``solve`` gives ``auto``)."""
        if self.file:
            problem = load_task_file(EXAMPLES_DIR / self.file).problem
            objective = make_objective(problem.robot, problem.task, problem.criterion)
            return objective, problem.space, problem.human_base(), problem.search_starts()
        robot = load_robot(self.robot)
        objective = make_objective(robot, self.task(), Criterion(self.criterion, gamma=self.gamma))
        initial = np.array(self.initial)
        return objective, self.space(), initial, beneath_targets(self.task(), self.space(), initial)

    def task(self) -> Task:
        targets = [np.array(p) for p in self.points]
        if self.robot != "paper-arm":  # tool poses pointing down
            targets = [_pose(p) for p in targets]
        moves = tuple(Move(a, b) for a, b in zip(targets[:-1], targets[1:], strict=True))
        return Task(moves=moves)

    def space(self) -> SearchSpace:
        return SearchSpace.from_ranges(dict(self.ranges))


def _pose(point: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = DOWN
    pose[:3, 3] = point
    return pose


UNIT = (("x", "-1:0.01:1"), ("y", "-1:0.01:1"), ("z", 0.0))
CUBE = (("x", "-1:0.02:1"), ("y", "-1:0.02:1"), ("z", "-0.5:0.01:0.5"))
UR_SQUARE = (("x", "-0.4:0.02:0.4"), ("y", "-0.4:0.02:0.4"), ("z", 0.0))
EXAMPLES = (
    Case("ex3", "2-D paper arm", ((1.2, 0.8, 0.6), (1.4, -0.6, 1.2)), UNIT, (0.0, 0.0, 0.0)),
    Case(
        "ex3 pacs-t",
        "2-D paper arm",
        ((1.2, 0.8, 0.6), (1.4, -0.6, 1.2)),
        UNIT,
        (0.0, 0.0, 0.0),
        criterion="pacs-t",
        gamma=1.0,
    ),
    Case(
        "ex4",
        "2-D paper arm",
        ((0.8, 0.0, 1.0), (-0.8, 0.0, 1.15)),
        (("x", "-2:0.02:2"), ("y", "-2:0.02:2"), ("z", 0.0)),
        (0.0, 0.0, 0.0),
    ),
    Case("ex5", "2-D paper arm", ((0.5, -1.0, 1.0), (-0.5, 1.0, 1.0)), UNIT, (-0.5, -0.5, 0.0)),
)
EXAMPLES_DIR = Path(__file__).resolve().parents[1] / "examples"
INDUSTRIAL = tuple(
    Case(name.split("_")[0], "industrial examples", (), (), (0.0, 0.0, 0.0), file=f"{name}.yaml")
    for name in ("ur5e_palletizing", "ur10e_machine_tending", "puma560_pick_place")
)
EXAMPLE_1 = Case(
    "ex1",
    "3-D paper arm",
    ((0.2, -1.0, 0.8), (-1.0, 0.2, 1.3)),
    (("x", "-1:0.01:0"), ("y", "-1:0.01:0"), ("z", "-0.5:0.01:0.5")),
    (-0.4, -0.4, 0.0),
)


def reachable_fraction(point: np.ndarray, space: SearchSpace) -> float:
    """Share of the grid's (x, y) bases at z = 0 whose shoulder is within REACH_M of the point."""
    xx, yy = np.meshgrid(space.values[0], space.values[1], indexing="ij")
    d = np.sqrt((point[0] - xx) ** 2 + (point[1] - yy) ** 2 + (point[2] - SHOULDER_M) ** 2)
    return float(np.mean((d >= REACH_M[0]) & (d <= REACH_M[1])))


def random_cases(n: int, ranges: tuple, group: str, prefix: str, seed: int) -> list[Case]:
    """Paper-arm tasks whose every point is within reach from >= 70% of the grid at z = 0."""
    rng = np.random.default_rng(seed)
    space = SearchSpace.from_ranges(dict(UNIT))
    cases: list[Case] = []
    while len(cases) < n:
        n_points = int(rng.integers(2, 4))
        pts: list[np.ndarray] = []
        while len(pts) < n_points:
            r, phi = np.sqrt(rng.uniform(0, 1)) * 1.3, rng.uniform(-np.pi, np.pi)
            p = np.array([r * np.cos(phi), r * np.sin(phi), rng.uniform(0.3, 1.7)])
            if reachable_fraction(p, space) >= 0.7 and all(np.linalg.norm(p - q) > 0.3 for q in pts):
                pts.append(p)
        points = tuple(tuple(round(float(c), 3) for c in p) for p in pts)
        cases.append(Case(f"{prefix}{len(cases):02d}", group, points, ranges, (0.0, 0.0, 0.0)))
    return cases


def volume_cases(n: int) -> list[Case]:
    """Example 1 and ``n`` random 3-D tasks, grouped by twelve (see the module's description;
    Example 1 goes with the first twelve)."""
    if n < 0:
        raise ValueError(f"--volume-tasks must be >= 0, got {n}")
    label = [f"3-D c{k - k % 12:02d}-c{min(k - k % 12 + 11, n - 1):02d}" for k in range(n)]
    randoms = [replace(c, group=label[k]) for k, c in enumerate(random_cases(n, CUBE, "", "c", 99))]
    return [replace(EXAMPLE_1, group=label[0] if n else "3-D ex1"), *randoms]


def ur_cases(n: int, seed: int = 7) -> list[Case]:
    """UR5e tasks of tool poses pointing down around the grid's centre, drawn until the centre
    (the human base) can do the task."""
    rng = np.random.default_rng(seed)
    robot = load_robot("ur5e")
    cases: list[Case] = []
    while len(cases) < n:
        n_points = int(rng.integers(2, 4))
        pts: list[np.ndarray] = []
        while len(pts) < n_points:
            r, phi = rng.uniform(0.3, 0.7), rng.uniform(-np.pi, np.pi)
            p = np.array([r * np.cos(phi), r * np.sin(phi), rng.uniform(0.05, 0.5)])
            if all(np.linalg.norm(p - q) > 0.25 for q in pts):
                pts.append(p)
        points = tuple(tuple(round(float(c), 3) for c in p) for p in pts)
        case = Case(f"ur{len(cases):02d}", "2-D UR5e", points, UR_SQUARE, (0.0, 0.0, 0.0), robot="ur5e")
        objective = make_objective(robot, case.task(), Criterion("index-ed"))
        if np.isfinite(objective(np.zeros((1, 3)))[0]):
            cases.append(case)
    return cases


def lookup_objective(cost_map: np.ndarray, space: SearchSpace):
    """An objective that reads the exhaustive cost map (same costs, no dynamics)."""

    def objective(bases: np.ndarray) -> np.ndarray:
        return cost_map[tuple(space.nearest_indices(bases).T)]

    return objective


def exhaustive_map(case: Case, objective, space: SearchSpace, maps: Path | None) -> tuple[np.ndarray, float]:
    """The task's exhaustive cost map and the seconds it took; with ``maps``, read from
    ``maps/NAME.npz`` when an earlier run left it there for the same task (its definition and,
    for a shipped example, its file's text; the seconds are then that run's), otherwise
    computed and left there."""
    path = None if maps is None else maps / f"{case.name.replace(' ', '_')}.npz"
    fingerprint = repr(case) + ((EXAMPLES_DIR / case.file).read_text() if case.file else "")
    if path is not None and path.exists():
        with np.load(path) as saved:
            if str(saved["fingerprint"]) == fingerprint and saved["cost_map"].shape == space.shape:
                return saved["cost_map"], float(saved["grid_s"])
    exhaustive = run_search("grid", objective, space, budget=None, max_points=space.size)
    assert exhaustive.cost_map is not None
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        scratch = path.with_name(path.stem + ".partial.npz")
        np.savez(scratch, cost_map=exhaustive.cost_map, grid_s=exhaustive.wall_s, fingerprint=fingerprint)
        scratch.replace(path)  # a killed run leaves no half-written map behind
    return exhaustive.cost_map, exhaustive.wall_s


def run_case(
    case: Case, seeds: int, budgets: tuple[int, ...], lookup: bool = False, maps: Path | None = None
) -> dict:
    objective, space, initial, beneath = case.problem()
    cost_map, grid_s = exhaustive_map(case, objective, space, maps)
    # the first of ties, as the exhaustive search keeps it
    best = int(np.argmin(np.where(np.isfinite(cost_map), cost_map, np.inf)))
    opt = float(cost_map.ravel()[best])
    feasible_costs = cost_map[np.isfinite(cost_map)]
    median = float(np.median(feasible_costs)) if feasible_costs.size else np.nan
    # Gaps are relative to the optimum, unless it is below 1% of the grid's median feasible cost,
    # as signed energies can cancel (Example 5, c03): then relative to that 1%, so that a base of
    # 0.05 J beside an optimum of 0.02 J does not count as 150% off.
    scale = max(opt, 0.01 * median)
    human = float(objective(space.bases(space.nearest_indices(initial))[None])[0])
    search_objective = lookup_objective(cost_map, space) if lookup else objective
    runs: dict[tuple[str, int], list[tuple[float, int, float, str]]] = {}
    for budget in budgets:
        for label, (method, params) in METHODS.items():
            for seed in range(seeds):
                r = run_search(
                    method,
                    search_objective,
                    space,
                    budget=budget,
                    seed=seed,
                    initial=initial,
                    **params,
                    **({"starts": beneath} if method == "auto" else {}),
                )
                runs.setdefault((label, budget), []).append(_scored(r, opt, scale))
    for seed in range(seeds):
        r = run_search(
            "auto", search_objective, space, seed=seed, initial=initial, starts=beneath, **METHODS["auto"][1]
        )
        runs.setdefault(("auto", DEFAULT), []).append(_scored(r, opt, scale))
    return {
        "case": case,
        "optimum": opt,
        "optimum_base": space.bases(space.unravel(np.int64(best))),
        "human": human,
        "scale": scale,
        "feasible": float(np.mean(np.isfinite(cost_map))),
        "grid_s": grid_s,
        "grid_points": space.size,
        "runs": runs,
    }


def _scored(r, optimum: float, scale: float) -> tuple[float, int, float, str]:
    """A run's gap [%], distinct evaluations, wall time [s] and certificate."""
    gap = 100.0 * (r.best_cost - optimum) / scale if np.isfinite(r.best_cost) else np.inf
    return gap, r.evaluations, r.wall_s, r.certificate


def print_tasks(results: list[dict]) -> None:
    print(
        f"{'task':12s} {'robot':9s} {'bases':>9s} {'feasible':>8s} {'grid s':>7s} {'optimum':>10s} "
        f"{'at base':>24s} {'human gap':>9s}"
    )
    for res in results:
        c = res["case"]
        hum = res["human"]
        hgap = 100 * (hum - res["optimum"]) / res["scale"] if np.isfinite(hum) else np.inf
        base = np.array2string(res["optimum_base"], precision=2, separator=", ")
        robot = c.file.split("_")[0] if c.file else c.robot
        print(
            f"{c.name:12s} {robot:9s} {res['grid_points']:9d} {100 * res['feasible']:7.1f}% "
            f"{res['grid_s']:7.2f} {res['optimum']:10.3f} {base:>24s} {hgap:8.1f}%"
            + (
                "  (gaps relative to 1% of the median feasible cost)"
                if res["scale"] != res["optimum"]
                else ""
            )
        )


def print_summary(results: list[dict], budgets: tuple[int, ...], seeds: int) -> None:
    groups: dict[str, list[dict]] = {}
    for res in results:
        groups.setdefault(res["case"].group, []).append(res)
    print(f"\n{seeds} seeds per task, method and budget; gap = (best - optimum) / optimum")
    head = (
        f"{'group':22s} {'method':7s} {'budget':>6s} {'runs':>5s} {'median':>8s} {'p90':>8s} "
        f"{'worst':>8s} {'hit':>5s} {'evals':>6s} {'wall s':>7s}"
    )
    print(head)
    print("-" * len(head))
    for group, members in groups.items():
        label = f"{group} ({len(members)})"
        for budget in (*budgets, DEFAULT):
            for method in METHODS if budget != DEFAULT else ("auto",):
                rows = [r for res in members for r in res["runs"][(method, budget)]]
                gaps = np.array([r[0] for r in rows])
                evals = np.array([r[1] for r in rows])
                wall = np.array([r[2] for r in rows])
                print(
                    f"{label:22s} {method:7s} {_budget(budget):>6s} {len(gaps):5d} {np.median(gaps):7.2f}% "
                    f"{np.percentile(gaps, 90):7.2f}% {np.max(gaps):7.2f}% "
                    f"{100 * np.mean(gaps <= 1e-9):4.0f}% {np.median(evals):6.0f} {np.median(wall):7.3f}"
                )
            print()
    print("auto's certificates (share of runs; 'agree': both searches ended at the certified base):")
    for group, members in groups.items():
        for budget in (*budgets, DEFAULT):
            rows = [r for res in members for r in res["runs"][("auto", budget)]]
            kinds: dict[str, list[float]] = {}
            for gap, _, _, cert in rows:
                kind = "agree" if "agree" in cert else ("local" if "local" in cert else cert)
                kinds.setdefault(kind, []).append(gap)
            text = ", ".join(
                f"{k} {100 * len(v) / len(rows):.0f}% (worst gap {max(v):.2f}%)"
                for k, v in sorted(kinds.items())
            )
            print(f"  {group:22s} {_budget(budget):>7s}: {text}")


def _budget(budget: int) -> str:
    return "dflt" if budget == DEFAULT else str(budget)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 examples, 2 random tasks, 2 seeds, 2 budgets")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per method (default 10)")
    parser.add_argument("--random-tasks", type=int, default=None, help="2-D paper-arm ones (default 20)")
    parser.add_argument("--budgets", default=None, help="comma-separated (default 100,250,500,1000,2000)")
    parser.add_argument("--no-3d", action="store_true", help="leave out the million-base tasks")
    parser.add_argument("--volume-tasks", type=int, default=72, help="random 3-D ones (default 72)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (tasks in parallel)")
    parser.add_argument(
        "--lookup",
        action="store_true",
        help="searches read the exhaustive cost map instead of simulating (fast; wall times "
        "then measure the search alone)",
    )
    parser.add_argument(
        "--maps",
        type=Path,
        default=None,
        help="folder that keeps the exhaustive cost maps between runs (read when there, else written)",
    )
    args = parser.parse_args(argv)
    seeds = args.seeds or (2 if args.quick else 10)
    budgets = (
        tuple(int(b) for b in args.budgets.split(","))
        if args.budgets
        else ((250, 500) if args.quick else BUDGETS)
    )
    n_random = args.random_tasks if args.random_tasks is not None else (2 if args.quick else 20)
    cases = [c for c in EXAMPLES if not (args.quick and c.name in ("ex3 pacs-t", "ex4"))]
    cases += random_cases(n_random, UNIT, "2-D paper arm", "r", 2024)
    cases += ur_cases(1 if args.quick else 4)
    cases += [] if args.quick else list(INDUSTRIAL)
    if not (args.no_3d or args.quick):
        cases += volume_cases(args.volume_tasks)
    t0 = time.perf_counter()
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            futures = [pool.submit(run_case, c, seeds, budgets, args.lookup, args.maps) for c in cases]
            results = [f.result() for f in futures]
    else:
        results = [run_case(c, seeds, budgets, args.lookup, args.maps) for c in cases]
    print_tasks(results)
    print_summary(results, budgets, seeds)
    if args.lookup:
        print("(--lookup: searches read the exhaustive cost map; wall times exclude the dynamics)")
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
