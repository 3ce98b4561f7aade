"""Exhaustive search against a brute-force loop."""

import numpy as np
import pytest
from search_helpers import quadratic, tiny_space

from baseplace.search import SearchSpace, run_search


def brute_force(objective, space):
    best, best_idx = np.inf, None
    costs = np.empty(space.shape)
    for idx in np.ndindex(*space.shape):
        base = np.array([[space.values[i][k] for i, k in enumerate(idx)]])
        c = float(objective(base)[0])
        c = np.inf if np.isnan(c) else c
        costs[idx] = c
        if c < best:
            best, best_idx = c, idx
    return best, best_idx, costs


@pytest.mark.parametrize("chunk", [1, 7, 8192])
def test_grid_equals_brute_force(chunk):
    space = SearchSpace.from_ranges({"x": "-1:0.25:1", "y": "-1:0.2:1", "z": "0:0.1:0.3"})
    best, best_idx, costs = brute_force(quadratic, space)
    r = run_search("grid", quadratic, space, budget=None, chunk=chunk)
    assert r.success and r.evaluations == space.size
    assert r.best_cost == best
    assert tuple(r.best_indices) == best_idx
    np.testing.assert_array_equal(r.cost_map, costs)
    np.testing.assert_array_equal(r.best_base, space.bases(np.array(best_idx)))
    assert r.objective_calls == -(-space.size // chunk)
    assert r.trace.shape == (0, 3)
    assert np.all(r.history[1:] <= r.history[:-1])


def test_grid_with_yaw():
    space = SearchSpace.from_ranges({"x": "0:1", "y": "0:1", "z": 0, "yaw": "0:90:270"})

    def objective(b):
        return 1 + b[:, 0] + np.abs(b[:, 3] - np.pi)

    r = run_search("grid", objective, space, budget=None)
    np.testing.assert_array_equal(r.best_indices, [0, 0, 0, 2])
    assert r.cost_map.shape == (2, 2, 1, 4)


def test_grid_refuses_large_spaces_and_small_budgets():
    space = SearchSpace.from_ranges({"x": "-1:0.001:1", "y": "-1:0.001:1", "z": "0:0.5:1"})
    with pytest.raises(ValueError, match="12012003 points"):
        run_search("grid", quadratic, space, budget=None)
    with pytest.raises(ValueError, match="1323 evaluations"):
        run_search("grid", quadratic, tiny_space(), budget=500)
    with pytest.raises(ValueError, match="max_points"):
        run_search("grid", quadratic, tiny_space(), budget=None, max_points=100)


def test_grid_stopped_by_callback_leaves_nan():
    r = run_search("grid", quadratic, tiny_space(), budget=None, chunk=100, callback=lambda r: True)
    assert not r.success and "stopped" in r.message
    assert r.evaluations == 100 and np.sum(~np.isnan(r.cost_map)) == 100


def test_an_intermediate_map_is_a_read_only_view_and_the_final_one_the_brute_force_map():
    space = SearchSpace.from_ranges({"x": "-1:0.25:1", "y": "-1:0.2:1", "z": "0:0.1:0.3"})
    _, _, costs = brute_force(quadratic, space)
    seen = []

    def look(r):
        seen.append(int(np.sum(~np.isnan(r.cost_map))))  # what it held when given
        assert not r.cost_map.flags.writeable
        with pytest.raises(ValueError):
            r.cost_map.flat[0] = 0.0

    r = run_search("grid", quadratic, space, budget=None, chunk=100, callback=look)
    assert seen == [min(100 * (i + 1), space.size) for i in range(len(seen))] and seen[-1] == space.size
    np.testing.assert_array_equal(r.cost_map, costs)
