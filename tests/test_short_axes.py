"""The short-axis reductions equal numpy's own, NaN and all (a property test)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from baseplace.kernels.short_axes import all_along, any_along, largest, smallest

shapes = hnp.array_shapes(min_dims=1, max_dims=4, min_side=1, max_side=5)
floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=60, deadline=None)
@given(data=st.data(), shape=shapes)
def test_reductions_equal_numpys(data: st.DataObject, shape: tuple[int, ...]) -> None:
    values = data.draw(hnp.arrays(np.float64, shape, elements=floats))
    flags = data.draw(hnp.arrays(np.bool_, shape))
    axis = data.draw(st.integers(-len(shape), len(shape) - 1))
    np.testing.assert_array_equal(largest(values, axis), values.max(axis))
    np.testing.assert_array_equal(smallest(values, axis), values.min(axis))
    np.testing.assert_array_equal(any_along(flags, axis), flags.any(axis))
    np.testing.assert_array_equal(all_along(flags, axis), flags.all(axis))


def test_the_input_is_left_alone() -> None:
    values = np.arange(12.0).reshape(3, 4)
    before = values.copy()
    largest(values, 0)
    np.testing.assert_array_equal(values, before)
