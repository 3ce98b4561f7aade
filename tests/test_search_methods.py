"""The suite every search method in METHODS must pass (like optuna's sampler tests)."""

import numpy as np
import pytest
from search_helpers import Recorder, quadratic, tiny_space

from baseplace.search import METHODS, CachedObjective, SearchSpace, run_search

BUDGET = 120


def options(method, **extra):
    """Keyword arguments for run_search: the grid is exhaustive, so it gets budget=None."""
    kw = {"budget": None, "chunk": 100} if method == "grid" else {"budget": BUDGET}
    if method in ("pacs", "pacs-t"):
        kw["initial"] = [0.0, 0.0, 0.0]
    if method == "auto":  # the search it falls back to (its exhaustive path: test_search_auto)
        kw["max_exhaustive"] = 0
    kw.update(extra)
    return kw


def on_grid(space, bases):
    return all(np.all(np.isin(bases[..., i], v)) for i, v in enumerate(space.values))


@pytest.fixture(params=sorted(METHODS))
def method(request):
    return request.param


def test_bounds_budget_and_honest_counts(method):
    space = tiny_space()
    rec = Recorder(quadratic)
    r = run_search(method, rec, space, seed=1, **options(method))
    asked = rec.all()
    assert on_grid(space, asked) and on_grid(space, r.trace)
    assert on_grid(space, r.best_base)
    np.testing.assert_array_equal(space.bases(r.best_indices), r.best_base)
    distinct = np.unique(asked, axis=0)
    assert len(distinct) == len(asked)  # nothing is evaluated twice
    assert r.evaluations == len(asked)  # evaluations are counted honestly
    assert r.evaluations <= (space.size if method == "grid" else BUDGET)
    assert r.objective_calls == rec.calls
    assert r.method == method and r.success and r.seed == 1
    assert r.best_cost == quadratic(r.best_base[None])[0]
    assert len(r.history) == r.iterations and np.all(r.history[1:] <= r.history[:-1])
    assert r.history[-1] == r.best_cost and r.wall_s >= 0


def test_infeasible_is_never_best(method):
    space = tiny_space()
    rec = Recorder(quadratic)
    r = run_search(method, rec, space, seed=3, **options(method))
    costs = quadratic(rec.all())
    costs[np.isnan(costs)] = np.inf
    assert np.isfinite(r.best_cost) and r.best_cost == np.min(costs)
    assert r.best_base[0] >= -0.5 and r.best_base[1] <= 0.8  # outside the inf and NaN regions


def test_all_infeasible_is_handled(method):
    def nothing(b):
        out = np.full(len(b), np.inf)
        out[::2] = np.nan
        return out

    r = run_search(method, nothing, tiny_space(), seed=0, **options(method))
    assert not r.success and r.best_cost == np.inf
    assert np.all(np.isnan(r.best_base)) and "no feasible" in r.message


def test_same_seed_same_answer_different_seeds_differ(method):
    space = tiny_space()
    a = run_search(method, quadratic, space, seed=7, **options(method))
    b = run_search(method, quadratic, space, seed=7, **options(method))
    assert a.best_cost == b.best_cost and np.array_equal(a.best_indices, b.best_indices)
    np.testing.assert_array_equal(a.trace, b.trace)
    np.testing.assert_array_equal(a.history, b.history)
    if method != "grid":
        c = run_search(method, quadratic, space, seed=8, **options(method))
        assert not np.array_equal(a.trace, c.trace)


@pytest.mark.parametrize("how", ["return", "raise"])
def test_callback_can_stop_a_run(method, how):
    seen = []

    def callback(intermediate):
        seen.append(intermediate)
        if how == "raise":
            raise StopIteration
        return True

    full = run_search(method, quadratic, tiny_space(), seed=0, **options(method))
    r = run_search(method, quadratic, tiny_space(), seed=0, callback=callback, **options(method))
    assert len(seen) == 1 and seen[0].method == method
    assert r.iterations == 1 and r.evaluations < full.evaluations
    assert not r.success and "stopped" in r.message


def test_a_single_point_space(method):
    space = SearchSpace.from_ranges({"x": 0.5, "y": -0.5, "z": 0})
    kw = options(method)
    kw["budget"] = None if method == "grid" else 5
    r = run_search(method, quadratic, space, seed=0, **kw)
    assert r.evaluations == 1 and r.success
    np.testing.assert_array_equal(r.best_base, [0.5, -0.5, 0])


def test_registry_errors():
    with pytest.raises(ValueError, match="unknown search method 'aco'"):
        run_search("aco", quadratic, tiny_space())
    with pytest.raises(TypeError):
        run_search("random", quadratic, tiny_space(), batchsize=3)
    assert set(METHODS) == {"pacs", "pacs-t", "grid", "random", "de", "cmaes", "coarse-to-fine", "auto"}


def test_cache_counts_distinct_points_and_enforces_the_budget():
    space = tiny_space()
    rec = Recorder(quadratic)
    cache = CachedObjective(rec, space, budget=3)
    c1 = cache([[0, 0, 0], [15, 5, 1], [0, 0, 0]])
    assert cache.evaluations == 2 and rec.calls == 1 and c1[0] == c1[2] == np.inf
    c2 = cache([[15, 5, 1], [13, 5, 1], [14, 5, 1]])  # one repeat, two new, one fits
    assert cache.evaluations == 3 and cache.exhausted
    assert c2[0] == c1[1] and np.isfinite(c2[1]) and c2[2] == np.inf
    assert len(rec.all()) == 3
    np.testing.assert_array_equal(cache.evaluated_indices(), [[0, 0, 0], [15, 5, 1], [13, 5, 1]])
    with pytest.raises(ValueError, match="2 costs for 1 bases"):
        CachedObjective(lambda b: np.ones(2), space)([[1, 1, 1]])
    with pytest.raises(ValueError, match="-inf"):
        CachedObjective(lambda b: -np.full(len(b), np.inf), space)([[1, 1, 1]])


def test_callback_sees_every_iteration(method):
    seen = []
    r = run_search(method, quadratic, tiny_space(), seed=0, callback=seen.append, **options(method))
    assert len(seen) == r.iterations
    assert [s.iterations for s in seen] == list(range(1, r.iterations + 1))
    assert all(not s.success and s.message.startswith("running") for s in seen)
    assert [s.best_cost for s in seen] == list(r.history)


def test_an_intermediate_results_trace_stays_as_it_was_while_the_run_goes_on(method):
    seen = []
    r = run_search(method, quadratic, tiny_space(), seed=0, callback=seen.append, **options(method))
    for s in seen:  # the results themselves, kept while later iterations appended to the trace
        assert len(s.trace) <= len(r.trace)
        np.testing.assert_array_equal(s.trace, r.trace[: len(s.trace)])
    if method in ("pacs", "pacs-t"):  # the asked batches: one per iteration
        assert [len(s.trace) for s in seen] == list(range(1, r.iterations + 1))


def test_pacs_never_exceeds_the_budget_even_when_ants_explore():
    # q0 = 0: pure roulette, so nearly every ant is new; 10 iterations x 5 ants + the start > 50.
    r = run_search("pacs", quadratic, tiny_space(), budget=50, seed=0, q0=0.0)
    assert r.evaluations == 50 and "budget of 50" in r.message
