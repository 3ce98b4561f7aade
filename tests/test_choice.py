"""The compiled configuration choice against the rule written out in numpy (as the evaluator had
it before the kernel), on random tables with every reason, ties, NaN and infinite excesses."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from baseplace.kernels.choice import choose_configurations
from baseplace.kernels.reasons import Reason


def choice_by_numpy(masked, reason, speed_excess, torque_excess):
    cheapest = np.argmin(masked, axis=1)
    any_ok = (reason == Reason.FEASIBLE).any(axis=1)
    stage = np.where(reason == Reason.NOT_FINITE, -1, reason)
    furthest = stage == stage.max(axis=1)[:, None]
    excess = np.where(
        reason == Reason.VELOCITY_LIMIT,
        speed_excess,
        np.where(reason == Reason.TORQUE_LIMIT, torque_excess, 0.0),
    )
    closest = np.argmin(np.where(furthest, np.nan_to_num(excess, nan=np.inf), np.inf), axis=1)
    return np.where(any_ok, cheapest, closest), any_ok


_excess = st.sampled_from([0.5, 1.2, 1.2, 3.0, np.inf, np.nan])


@settings(max_examples=300)
@given(st.integers(1, 6), st.integers(1, 8), st.data())
def test_the_compiled_choice_is_the_numpy_rule(n_bases: int, k: int, data) -> None:
    shape = (n_bases, k)
    reason = np.array(
        data.draw(st.lists(st.sampled_from(list(Reason)), min_size=n_bases * k, max_size=n_bases * k))
    )
    reason = reason.astype(np.int64).reshape(shape)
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
