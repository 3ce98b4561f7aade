"""The short-axis reductions equal numpy's own, NaN and all (a property test), on both of their
paths: numpy's reduction for small arrays and elementwise passes for large ones."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from baseplace.kernels import short_axes
from baseplace.kernels.short_axes import all_along, largest

shapes = hnp.array_shapes(min_dims=1, max_dims=4, min_side=1, max_side=5)
floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


def check_all(values: np.ndarray, flags: np.ndarray, axis: int) -> None:
    np.testing.assert_array_equal(largest(values, axis), values.max(axis))
    np.testing.assert_array_equal(all_along(flags, axis), flags.all(axis))


@settings(max_examples=60)
@given(data=st.data(), shape=shapes, passes=st.booleans())
def test_reductions_equal_numpys(data: st.DataObject, shape: tuple[int, ...], passes: bool) -> None:
    values = data.draw(hnp.arrays(np.float64, shape, elements=floats))
    flags = data.draw(hnp.arrays(np.bool_, shape))
    axis = data.draw(st.integers(-len(shape), len(shape) - 1))
    small = short_axes.SMALL
    short_axes.SMALL = -1 if passes else small  # every array through the elementwise passes
    try:
        check_all(values, flags, axis)
    finally:
        short_axes.SMALL = small


@pytest.mark.parametrize("axis", [0, 1, 2, -1])
def test_a_chunk_sized_array(axis: int) -> None:
    rng = np.random.default_rng(0)
    values = rng.normal(size=(2000, 4, 6))
    values[rng.random(values.shape) < 0.01] = np.nan
    assert values.size > short_axes.SMALL
    check_all(values, values > 0.5, axis)


def test_the_input_is_left_alone() -> None:
    values = np.arange(12_000.0).reshape(3, 4_000)
    before = values.copy()
    largest(values, 0)
    np.testing.assert_array_equal(values, before)
