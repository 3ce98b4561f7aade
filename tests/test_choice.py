"""The compiled reasons and configuration choice against the rules written out in numpy (as the
evaluator had them before the kernels), on random tables with every reason, ties, NaN and
infinite values."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import choice_by_numpy, reasons_by_numpy
from hypothesis import given, settings
from hypothesis import strategies as st

from baseplace.kernels.choice import choose_configurations, most_basic_failures, rated_limit_reason
from baseplace.kernels.reasons import Reason


def _codes(data, size: int) -> np.ndarray:
    return np.array(
        data.draw(st.lists(st.sampled_from(list(Reason)), min_size=size, max_size=size)), dtype=np.int64
    )


_excess = st.sampled_from([0.5, 1.2, 1.2, 3.0, np.inf, -np.inf, -1.7976931348623157e308, np.nan])


@settings(max_examples=300)
@given(st.integers(1, 6), st.integers(1, 8), st.data())
def test_the_compiled_choice_is_the_numpy_rule(n_bases: int, k: int, data) -> None:
    shape = (n_bases, k)
    reason = _codes(data, n_bases * k).reshape(shape)
    # equal costs are common, so that the first of equal ones must be kept
    cost = np.array(
        data.draw(st.lists(st.sampled_from([1.0, 2.0, 2.0, 5.0]), min_size=reason.size, max_size=reason.size))
    )
    masked = np.where(reason == Reason.FEASIBLE, cost.reshape(shape), np.inf)
    speed = np.array(data.draw(st.lists(_excess, min_size=reason.size, max_size=reason.size))).reshape(shape)
    torque = np.array(data.draw(st.lists(_excess, min_size=reason.size, max_size=reason.size))).reshape(shape)
    choice = np.empty(n_bases, dtype=np.intp)
    any_ok = np.empty(n_bases, dtype=np.bool_)
    choose_configurations(masked, reason, speed, torque, choice, any_ok)
    expected_choice, expected_ok = choice_by_numpy(masked, reason, speed, torque)
    np.testing.assert_array_equal(any_ok, expected_ok)
    np.testing.assert_array_equal(choice, expected_choice)


@settings(max_examples=200)
@given(st.integers(1, 5), st.integers(1, 6), st.integers(1, 4), st.data())
def test_a_configuration_fails_at_its_most_basic_failure_over_the_cycle(n_bases, n_points, k, data) -> None:
    # about half the points feasible, so that both all-feasible and mixed cycles occur
    codes = _codes(data, n_bases * n_points * k)
    keep = np.array(data.draw(st.lists(st.booleans(), min_size=codes.size, max_size=codes.size)))
    point_reasons = np.where(keep, codes, int(Reason.FEASIBLE)).reshape(n_bases, n_points, k)
    failed = point_reasons != Reason.FEASIBLE
    first = np.where(failed, point_reasons, np.iinfo(np.int64).max).min(axis=1)
    expected = np.where(failed.any(axis=1), first, int(Reason.FEASIBLE))
    out = np.empty((n_bases, k), dtype=np.int64)
    most_basic_failures(point_reasons, out)
    np.testing.assert_array_equal(out, expected)


_value = st.sampled_from([0.3, 1.0, 1.7, np.inf, -np.inf, np.nan])


@settings(max_examples=200)
@given(st.integers(1, 5), st.integers(1, 6), st.data())
def test_rated_limits_and_non_finite_criteria_are_checked_in_order(n_bases, k, data) -> None:
    shape = (n_bases, k)
    # reach and range failures already there, as the IK leaves them
    reason = np.where(
        np.array(data.draw(st.lists(st.booleans(), min_size=n_bases * k, max_size=n_bases * k))),
        int(Reason.FEASIBLE),
        _codes(data, n_bases * k),
    ).reshape(shape)
    speed, torque, cost, index_ed, pacs_t = (
        np.array(data.draw(st.lists(_value, min_size=reason.size, max_size=reason.size))).reshape(shape)
        for _ in range(5)
    )
    expected, _ = reasons_by_numpy(reason, speed, torque, cost, index_ed, pacs_t)
    got = np.array(
        [
            [
                rated_limit_reason(
                    reason[b, c], speed[b, c], torque[b, c], cost[b, c], index_ed[b, c], pacs_t[b, c]
                )
                for c in range(k)
            ]
            for b in range(n_bases)
        ]
    )
    np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize(
    "speed",
    [[-np.finfo(float).max, -np.inf], [np.inf, np.finfo(float).max], [np.nan, np.inf], [2.0, np.nan]],
)
def test_extreme_excesses_rank_as_nan_to_num_ranks_them(speed) -> None:
    # ties that random tables seldom draw: -inf and -max are one rank, as are inf and max
    reason = np.full((1, 2), int(Reason.VELOCITY_LIMIT), dtype=np.int64)
    masked, speed = np.full((1, 2), np.inf), np.array([speed])
    choice, any_ok = np.empty(1, dtype=np.intp), np.empty(1, dtype=np.bool_)
    choose_configurations(masked, reason, speed, np.zeros((1, 2)), choice, any_ok)
    assert choice[0] == choice_by_numpy(masked, reason, speed, np.zeros((1, 2)))[0][0]
