"""How close does each search method get to the exhaustive optimum at 500 evaluations?

For the paper's Examples 3, 4 and 5 (points from docs/conventions.md) and 20 seeded random tasks, the
exhaustive search gives the true optimum on the grid; every method then runs for 20 seeds at a
budget of 500 distinct evaluations, starting from the task's human base. The table gives the
median and worst gap to the optimum (%), how often the optimum itself was found, the median
number of distinct evaluations and the median wall time.

Choices (ours, not the paper's):

- Example 4's grid is x, y in -2:0.02:2 (201 x 201, as the other examples), z = 0, and its human
  base [0, 0, 0] (midway between P_A and P_B, the "symmetry" placement the paper discusses).
- Example 3 is also run under PACS-T with gamma = 1 ("ex3 pacs-t"), where "pacs" is the PACS-T
  search (the same algorithm, another objective).
- Random tasks: 1 or 2 moves of 1 s between 2 or 3 wrist points, drawn (seeded) until every point
  is within reach (0.15 m to 1.95 m of the shoulder) from at least 70% of the grid
  x, y in -1:0.01:1, z = 0; the human base is the grid's centre [0, 0, 0].

Run ``python benchmarks/bench_search.py`` (about 10 minutes on 2 cores with ``--jobs 2``) or
``--quick`` for a smoke run (3 examples + 2 random tasks, 3 seeds).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from baseplace import Criterion, Move, Task, load_robot
from baseplace.evaluate import make_objective
from baseplace.search import SearchSpace, run_search

#: label -> (method, extra parameters). "pacs" is the paper's PACS (MaxIt = budget // n_a, so
#: repeats leave part of the distinct budget unspent); "pacs-all" keeps iterating until the distinct
#: budget is spent (or 2000 iterations, 20 times the paper's), to separate the algorithm from the
#: budget it uses.
METHODS: dict[str, tuple[str, dict]] = {
    "pacs": ("pacs", {}),
    "pacs-all": ("pacs", {"max_iterations": 2000}),
    "random": ("random", {}),
    "de": ("de", {}),
    "cmaes": ("cmaes", {}),
}
SHOULDER_M = 1.0  # paper-arm: the shoulder is 1 m above the base
REACH_M = (0.15, 1.95)  # kept inside the arm's 0..2 m reach from the shoulder


@dataclass(frozen=True)
class Case:
    name: str
    group: str
    points: tuple[tuple[float, ...], ...]
    ranges: tuple[tuple[str, str | float], ...]
    initial: tuple[float, float, float]
    criterion: str = "index-ed"
    gamma: float = 1.0

    def task(self) -> Task:
        moves = tuple(Move(a, b) for a, b in zip(self.points[:-1], self.points[1:], strict=True))
        return Task(moves=moves)

    def space(self) -> SearchSpace:
        return SearchSpace.from_ranges(dict(self.ranges))


UNIT = (("x", "-1:0.01:1"), ("y", "-1:0.01:1"), ("z", 0.0))
EXAMPLES = (
    Case("ex3", "ex3", ((1.2, 0.8, 0.6), (1.4, -0.6, 1.2)), UNIT, (0.0, 0.0, 0.0)),
    Case(
        "ex3 pacs-t",
        "ex3 pacs-t",
        ((1.2, 0.8, 0.6), (1.4, -0.6, 1.2)),
        UNIT,
        (0.0, 0.0, 0.0),
        criterion="pacs-t",
        gamma=1.0,
    ),
    Case(
        "ex4",
        "ex4",
        ((0.8, 0.0, 1.0), (-0.8, 0.0, 1.15)),
        (("x", "-2:0.02:2"), ("y", "-2:0.02:2"), ("z", 0.0)),
        (0.0, 0.0, 0.0),
    ),
    Case("ex5", "ex5", ((0.5, -1.0, 1.0), (-0.5, 1.0, 1.0)), UNIT, (-0.5, -0.5, 0.0)),
)


def reachable_fraction(point: np.ndarray, space: SearchSpace) -> float:
    """Share of the grid's bases whose shoulder is within REACH_M of the point."""
    xx, yy = np.meshgrid(space.values[0], space.values[1], indexing="ij")
    d = np.sqrt((point[0] - xx) ** 2 + (point[1] - yy) ** 2 + (point[2] - SHOULDER_M) ** 2)
    return float(np.mean((d >= REACH_M[0]) & (d <= REACH_M[1])))


def random_cases(n: int, seed: int = 2024) -> list[Case]:
    rng = np.random.default_rng(seed)
    space = SearchSpace.from_ranges(dict(UNIT))
    cases = []
    while len(cases) < n:
        n_points = int(rng.integers(2, 4))
        pts = []
        while len(pts) < n_points:
            r, phi = np.sqrt(rng.uniform(0, 1)) * 1.3, rng.uniform(-np.pi, np.pi)
            p = np.array([r * np.cos(phi), r * np.sin(phi), rng.uniform(0.3, 1.7)])
            if reachable_fraction(p, space) >= 0.7 and all(np.linalg.norm(p - q) > 0.3 for q in pts):
                pts.append(p)
        points = tuple(tuple(round(float(c), 3) for c in p) for p in pts)
        cases.append(Case(f"r{len(cases):02d}", "random", points, UNIT, (0.0, 0.0, 0.0)))
    return cases


def lookup_objective(cost_map: np.ndarray, space: SearchSpace):
    """An objective that reads the exhaustive cost map (same costs, no dynamics)."""

    def objective(bases: np.ndarray) -> np.ndarray:
        return cost_map[tuple(space.nearest_indices(bases).T)]

    return objective


def run_case(case: Case, seeds: int, budget: int, lookup: bool = False) -> dict:
    robot = load_robot("paper-arm")
    objective = make_objective(robot, case.task(), Criterion(case.criterion, gamma=case.gamma))
    space = case.space()
    exhaustive = run_search("grid", objective, space, budget=None)
    assert exhaustive.cost_map is not None
    opt = exhaustive.best_cost
    feasible_costs = exhaustive.cost_map[np.isfinite(exhaustive.cost_map)]
    median = float(np.median(feasible_costs))
    # Gaps are relative to the optimum, unless it is (near) zero, as signed energies can cancel
    # (Example 5): then relative to the grid's median feasible cost.
    scale = opt if opt > 1e-9 * median else median
    human = float(objective(space.bases(space.nearest_indices(np.array(case.initial)))[None])[0])
    runs: dict[str, list[tuple[float, int, float, float]]] = {m: [] for m in METHODS}
    saving = human - opt  # what the search can save over the human base
    search_objective = lookup_objective(exhaustive.cost_map, space) if lookup else objective
    for label, (method, params) in METHODS.items():
        for seed in range(seeds):
            r = run_search(
                method,
                search_objective,
                space,
                budget=budget,
                seed=seed,
                initial=np.array(case.initial),
                **params,
            )
            gap = 100.0 * (r.best_cost - opt) / scale if np.isfinite(r.best_cost) else np.inf
            missed = 100.0 * (r.best_cost - opt) / saving if saving > 0 else 0.0
            runs[label].append((gap, r.evaluations, r.wall_s, missed))
    return {
        "case": case,
        "optimum": opt,
        "optimum_base": exhaustive.best_base,
        "human": human,
        "scale": scale,
        "median": median,
        "feasible": float(np.mean(np.isfinite(exhaustive.cost_map))),
        "grid_s": exhaustive.wall_s,
        "grid_points": space.size,
        "runs": runs,
    }


def print_tasks(results: list[dict]) -> None:
    print(
        f"{'task':12s} {'points':>7s} {'feasible':>8s} {'grid s':>7s} {'optimum':>10s} "
        f"{'at base':>22s} {'human':>10s} {'human gap':>9s}"
    )
    for res in results:
        c = res["case"]
        hum = res["human"]
        hgap = 100 * (hum - res["optimum"]) / res["scale"] if np.isfinite(hum) else np.inf
        base = np.array2string(res["optimum_base"], precision=2, separator=", ")
        print(
            f"{c.name:12s} {res['grid_points']:7d} {100 * res['feasible']:7.1f}% "
            f"{res['grid_s']:7.2f} {res['optimum']:10.3f} {base:>22s} {hum:10.3f} {hgap:8.1f}%"
            + ("  (gaps relative to the median feasible cost)" if res["scale"] != res["optimum"] else "")
        )


def print_summary(results: list[dict], budget: int, seeds: int) -> None:
    groups: dict[str, list[dict]] = {}
    for res in results:
        groups.setdefault(res["case"].group, []).append(res)
    groups["all"] = [r for r in results if r["case"].criterion == "index-ed"]
    print(f"\nbudget {budget} distinct evaluations, {seeds} seeds per task and method")
    print(
        "gap: (best - optimum) / optimum; worst missed: (best - optimum) / (human - optimum), the "
        "share of the possible saving over the human base that the worst run left"
    )
    head = (
        f"{'group':12s} {'method':9s} {'runs':>5s} {'median gap':>10s} {'worst gap':>10s} "
        f"{'optimum hit':>11s} {'median evals':>12s} {'median wall s':>13s} {'worst missed':>12s}"
    )
    print(head)
    print("-" * len(head))
    for group, members in groups.items():
        for method in METHODS:
            rows = np.array([r for res in members for r in res["runs"][method]], dtype=float)
            gaps, evals, wall, missed = rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3]
            name = "pacs-t" if method == "pacs" and members[0]["case"].criterion == "pacs-t" else method
            label = f"{group} ({len(members)})" if len(members) > 1 else group
            print(
                f"{label:12s} {name:9s} {len(gaps):5d} {np.median(gaps):9.2f}% "
                f"{np.max(gaps):9.2f}% {100 * np.mean(gaps <= 1e-9):10.0f}% "
                f"{np.median(evals):12.0f} {np.median(wall):13.3f} {np.max(missed):11.1f}%"
            )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 examples, 2 random tasks, 3 seeds")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per method (default 20)")
    parser.add_argument("--random-tasks", type=int, default=None, help="default 20")
    parser.add_argument("--budget", type=int, default=500)
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (tasks in parallel)")
    parser.add_argument(
        "--lookup",
        action="store_true",
        help="searches read the exhaustive cost map instead of simulating (fast; wall times "
        "then measure the search alone)",
    )
    args = parser.parse_args(argv)
    seeds = args.seeds or (3 if args.quick else 20)
    n_random = args.random_tasks if args.random_tasks is not None else (2 if args.quick else 20)
    cases = [c for c in EXAMPLES if not (args.quick and c.criterion != "index-ed")]
    cases += random_cases(n_random)
    t0 = time.perf_counter()
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            futures = [pool.submit(run_case, c, seeds, args.budget, args.lookup) for c in cases]
            results = [f.result() for f in futures]
    else:
        results = [run_case(c, seeds, args.budget, args.lookup) for c in cases]
    print_tasks(results)
    print_summary(results, args.budget, seeds)
    if args.lookup:
        print("(--lookup: searches read the exhaustive cost map; wall times exclude the dynamics)")
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
