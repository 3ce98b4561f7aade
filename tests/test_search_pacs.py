"""PACS (paper Fig. 3): pheromone rules by hand, reproducibility, and search quality."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from search_helpers import OPTIMUM, bowl, quadratic, small_space, tiny_space

from baseplace.kernels.pheromone import greatest_values, nth_greatest, roulette
from baseplace.search import (
    SearchSpace,
    global_pheromone_update,
    local_pheromone_update,
    run_search,
    select_value,
)
from baseplace.search import pacs as pacs_module


def test_pheromone_updates_follow_eqs_6_and_9_by_hand():
    # Three values of one coordinate. C0 = 100, so lambda0 = 1/C0 = 0.01 everywhere.
    tau = np.array([0.01, 0.01, 0.01])
    # Eq. 6, global update on value 2 with C_bs = 50, rho = 0.08:
    #   0.92 * 0.01 + 0.08 * (1/50) = 0.0092 + 0.0016 = 0.0108
    after_global = global_pheromone_update(tau, 2, 50.0, 0.08)
    np.testing.assert_allclose(after_global, [0.01, 0.01, 0.0108], rtol=1e-13)
    np.testing.assert_array_equal(tau, [0.01, 0.01, 0.01])  # the input is not modified
    # Eq. 9, local update on value 2 with xi = 0.1, lambda0 = 0.01:
    #   0.9 * 0.0108 + 0.1 * 0.01 = 0.00972 + 0.001 = 0.01072
    after_local = local_pheromone_update(after_global, 2, 0.01, 0.1)
    np.testing.assert_allclose(after_local, [0.01, 0.01, 0.01072], rtol=1e-13)
    # Eq. 6 again, value 0, C_bs = 40: 0.92 * 0.01 + 0.08 * 0.025 = 0.0092 + 0.002 = 0.0112
    again = global_pheromone_update(after_local, 0, 40.0, 0.08)
    np.testing.assert_allclose(again, [0.0112, 0.01, 0.01072], rtol=1e-13)
    # Eq. 9 on a value still at lambda0 leaves it exactly there (ties stay ties).
    assert local_pheromone_update(again, 1, 0.01, 0.1)[1] == 0.01


def test_select_value_exploits_with_random_ties_and_explores_proportionally():
    rng = np.random.default_rng(5)
    tau = np.array([1.0, 3.0, 3.0])
    greedy = [select_value(tau, 1.0, rng) for _ in range(400)]
    assert set(greedy) == {1, 2}  # argmax only, both tied values chosen
    assert 120 < greedy.count(1) < 280
    roulette = np.array([select_value(tau, 0.0, rng) for _ in range(7000)])
    freq = np.bincount(roulette, minlength=3) / roulette.size
    np.testing.assert_allclose(freq, [1 / 7, 3 / 7, 3 / 7], atol=0.02)  # Eq. 8, alpha = 1


# a few distinct levels, so that ties are common, as in a colony's first iterations
_levels = st.sampled_from([1e-3, 0.01, 0.0108, 0.01072, 0.25, 3.0])


@given(st.lists(_levels, min_size=1, max_size=40), st.floats(0.0, 1.0, exclude_max=True), st.data())
def test_compiled_picks_equal_numpys_reductions(values, u, data):
    # the pheromone kernels against numpy's own argmax, ties and cumulative sum (the reference
    # the kernels replaced): the same index, so a seeded run draws the same bases
    tau = np.array(values)
    ties = np.flatnonzero(tau == tau.max())
    assert greatest_values(tau) == (ties[0], ties.size)
    nth = data.draw(st.integers(0, ties.size - 1))
    assert nth_greatest(tau, nth) == ties[nth]
    cum = np.cumsum(tau)
    expected = min(int(np.searchsorted(cum, u * cum[-1], side="right")), tau.size - 1)
    assert roulette(tau, u) == expected


@pytest.mark.parametrize("tau", [np.zeros(0), np.array([0.01, np.nan, 0.02])])
@pytest.mark.parametrize("q0", [0.0, 1.0])  # the roulette and the greedy pick
def test_select_value_refuses_no_values_or_a_nan(tau, q0):
    with pytest.raises(ValueError, match="pheromone"):
        select_value(tau, q0, np.random.default_rng(0))


def test_run_replays_local_then_global_updates_by_hand():
    # One free coordinate with three values; cost 10, 5, 20 (x = 0, 1, 2); start at x = 0.
    space = SearchSpace.from_ranges({"x": "0:2", "y": 0, "z": 0})
    costs = {0.0: 10.0, 1.0: 5.0, 2.0: 20.0}

    def objective(b):
        return np.array([costs[v] for v in b[:, 0]])

    xi, rho = 0.1, 0.08
    r = run_search(
        "pacs",
        objective,
        space,
        seed=3,
        initial=[0, 0, 0],
        n_ants=2,
        max_iterations=3,
        xi=xi,
        rho=rho,
        q0=0.5,
    )
    lam0 = 1 / 10.0
    lam = [lam0] * 3
    best_x, best_c = 0, 10.0
    for it in range(3):
        picks = [int(v) for v in r.trace[it, :, 0]]
        for j in picks:  # Eq. 9 right after each pick
            lam[j] = (1 - xi) * lam[j] + xi * lam0
        k = int(np.argmin([costs[float(j)] for j in picks]))
        if costs[float(picks[k])] <= best_c:
            best_x, best_c = picks[k], costs[float(picks[k])]
        lam[best_x] = (1 - rho) * lam[best_x] + rho / best_c  # Eq. 6, Delta = 1 / C_bs
    np.testing.assert_allclose(r.info["pheromone"][0], lam, rtol=1e-12)
    assert r.best_base[0] == best_x and r.best_cost == best_c
    assert r.info["tau0"] == lam0 and r.info["initial_cost"] == 10.0


def test_defaults_are_the_papers():
    assert pacs_module.DEFAULTS == {
        "max_iterations": 100,
        "n_ants": 5,
        "q0": 0.7,
        "rho": 0.08,
        "xi": 0.1,
    }
    r = run_search("pacs", bowl, small_space(), seed=0, initial=[0, 0, 0])
    assert r.trace.shape == (100, 5, 3) and r.iterations == 100
    assert r.evaluations <= 500
    assert run_search("pacs", bowl, small_space(), budget=50, seed=0).trace.shape == (10, 5, 3)


def test_fixed_seed_is_bit_for_bit_reproducible_and_seeds_differ():
    a = run_search("pacs", quadratic, small_space(), seed=11, initial=[0, 0, 0])
    b = run_search("pacs", quadratic, small_space(), seed=11, initial=[0, 0, 0])
    c = run_search("pacs", quadratic, small_space(), seed=12, initial=[0, 0, 0])
    np.testing.assert_array_equal(a.trace, b.trace)
    np.testing.assert_array_equal(a.history, b.history)
    for ta, tb in zip(a.info["pheromone"], b.info["pheromone"], strict=True):
        np.testing.assert_array_equal(ta, tb)
    assert a.best_cost == b.best_cost and np.array_equal(a.best_indices, b.best_indices)
    assert not np.array_equal(a.trace, c.trace)


def test_pacs_finds_the_known_minimum():
    space = tiny_space()
    truth = run_search("grid", bowl, space, budget=None)
    found = [run_search("pacs", bowl, space, seed=s, initial=[0, 0, 0]) for s in range(10)]
    costs = np.array([r.best_cost for r in found])
    assert np.sum(costs == truth.best_cost) >= 8
    assert np.all(costs <= truth.best_cost * 1.02)
    assert all(r.success for r in found)
    # On the finer grid the exact optimum lies at OPTIMUM; PACS gets within 1%.
    fine = [run_search("pacs", bowl, small_space(), seed=s, initial=[0, 0, 0]) for s in range(5)]
    assert min(r.best_cost for r in fine) == 1.0
    assert max(r.best_cost for r in fine) <= 1.01
    best = min(fine, key=lambda r: r.best_cost)
    np.testing.assert_allclose(best.best_base, OPTIMUM, atol=1e-12)


def test_infeasible_start_is_reported_and_replaced():
    r = run_search("pacs", bowl, small_space(), seed=2, initial=[-0.9, 0.0, 0.0])
    assert "initial base" in r.message and "infeasible" in r.message
    assert r.success and np.isfinite(r.best_cost) and r.best_base[0] >= -0.5
    assert r.info["initial_cost"] == np.inf
    # lambda0 comes from the best feasible ant of the first iteration that had one.
    costs = np.array([bowl(ants) for ants in r.trace])
    first = int(np.flatnonzero(np.isfinite(costs).any(axis=1))[0])
    assert r.info["tau0"] == 1.0 / np.min(costs[first])
    assert np.all(np.isinf(r.history[:first]))


def test_nothing_feasible_fails_clearly():
    r = run_search("pacs", lambda b: np.full(len(b), np.inf), tiny_space(), seed=0)
    assert not r.success and r.best_cost == np.inf
    assert np.all(np.isnan(r.best_base)) and np.all(r.best_indices == -1)
    assert "no feasible base" in r.message


def test_bad_parameters_and_costs():
    with pytest.raises(ValueError, match="q0"):
        run_search("pacs", bowl, tiny_space(), q0=1.5)
    with pytest.raises(ValueError, match="smaller than one iteration"):
        run_search("pacs", bowl, tiny_space(), budget=3)
    with pytest.raises(ValueError, match="non-negative costs"):
        run_search("pacs", lambda b: -np.ones(len(b)), tiny_space())


def test_zero_costs_keep_pheromone_finite():
    # Signed energies can cancel to exactly zero (the paper's Example 5 has a line of such bases).
    def shifted(b):
        return bowl(b) - 1.0  # 0 at OPTIMUM

    r = run_search("pacs", shifted, small_space(), seed=0, initial=[0.3, -0.45, 0.0])
    assert r.success and r.best_cost == 0.0
    assert all(np.all(np.isfinite(t)) for t in r.info["pheromone"])
    np.testing.assert_allclose(r.best_base, OPTIMUM, atol=1e-12)
    zero_start = run_search("pacs", shifted, small_space(), seed=0, initial=OPTIMUM)
    assert zero_start.best_cost == 0.0 and np.isfinite(zero_start.info["tau0"])
    with pytest.raises(TypeError):
        run_search("pacs", bowl, tiny_space(), n_ant=3)  # misspelt


def test_pacs_t_is_pacs_under_another_name():
    a = run_search("pacs", bowl, tiny_space(), seed=4)
    b = run_search("pacs-t", bowl, tiny_space(), seed=4)
    assert b.method == "pacs-t" and a.method == "pacs"
    np.testing.assert_array_equal(a.trace, b.trace)
