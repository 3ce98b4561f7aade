"""Search spaces: MATLAB-style ranges and grid bookkeeping."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from baseplace.search import SearchSpace, parse_range


def test_paper_range_has_201_values():
    # docs/conventions.md: "-1:0.01:1 has 201 values" (the paper's 4E+4 is 201**2 = 40,401).
    v = parse_range("-1:0.01:1")
    assert v.size == 201
    assert v[0] == -1.0 and v[-1] == 1.0 and v[100] == 0.0
    assert v[130] == 0.3  # the float nearest 0.3, not 0.30000000000000004
    assert np.all(np.diff(v) > 0)


def test_inclusive_end_survives_floating_point():
    np.testing.assert_array_equal(parse_range("0:0.1:0.3"), [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(parse_range("0:0.3:1"), [0.0, 0.3, 0.6, 0.9])  # stop not hit


def test_other_forms():
    np.testing.assert_array_equal(parse_range("0:5"), [0, 1, 2, 3, 4, 5])
    np.testing.assert_array_equal(parse_range("2:2"), [2.0])
    np.testing.assert_array_equal(parse_range("0.5"), [0.5])
    np.testing.assert_array_equal(parse_range(0), [0.0])
    np.testing.assert_array_equal(parse_range(-1.25), [-1.25])
    np.testing.assert_array_equal(parse_range(" -1 : 0.5 : 0 "), [-1.0, -0.5, 0.0])
    np.testing.assert_array_equal(parse_range("1:-0.5:0"), [0.0, 0.5, 1.0])  # MATLAB descending
    np.testing.assert_array_equal(parse_range([0.3, 0.1, 0.1]), [0.1, 0.3])


@pytest.mark.parametrize(
    "bad, words",
    [
        ("0:0:1", "zero"),
        ("1:0.1:0", "empty"),
        ("0:-0.1:1", "empty"),
        ("1:0", "empty"),
        ("nan", "finite"),
        ("0:nan:1", "finite"),
        ("0:0.1:inf", "finite"),
        ("a:1", "not a number"),
        ("1:2:3:4", "expected"),
        ("", "not a number"),
        (float("nan"), "finite"),
        ([], "no values"),
        ("0:1e-9:100", "more than"),
        ("1e400", "out of scale"),
        ("0:1e400:1e401", "out of scale"),
    ],
)
def test_bad_ranges_raise_clear_errors(bad, words):
    with pytest.raises(ValueError, match=words):
        parse_range(bad)


@given(
    start=st.integers(-500, 500),
    n=st.integers(0, 400),
    step=st.sampled_from(["0.01", "0.02", "0.05", "0.1", "0.25", "1", "0.001", "0.3"]),
)
def test_ranges_include_both_ends(start, n, step):
    # start and step as exact decimals: start = start/100, stop = start + n * step.
    from decimal import Decimal

    a = Decimal(start) / 100
    stop = a + n * Decimal(step)
    v = parse_range(f"{a}:{step}:{stop}")
    assert v.size == n + 1
    assert v[0] == float(a) and v[-1] == float(stop)
    if n:
        np.testing.assert_allclose(np.diff(v), float(step), rtol=1e-9, atol=1e-12)


def test_from_ranges_and_helpers():
    s = SearchSpace.from_ranges({"x": "-1:0.01:1", "y": "-1:0.01:1", "z": 0})
    assert s.names == ("x", "y", "z") and s.dims == 3
    assert s.shape == (201, 201, 1) and s.size == 40401
    np.testing.assert_array_equal(s.bases([[0, 200, 0], [100, 130, 0]]), [[-1, 1, 0], [0, 0.3, 0]])
    np.testing.assert_array_equal(s.nearest_indices([0.004, 0.006, 5.0]), [100, 101, 0])
    np.testing.assert_array_equal(s.nearest_indices([-7.0, 7.0, -1.0]), [0, 200, 0])
    np.testing.assert_array_equal(s.centre_indices(), [100, 100, 0])
    assert "201 values" in s.describe()


def test_yaw_is_given_in_degrees_and_stored_in_radians():
    s = SearchSpace.from_ranges({"x": 0, "y": 0, "z": 0, "yaw": "0:90:270"})
    assert s.names == ("x", "y", "z", "yaw")
    np.testing.assert_allclose(s.values[3], [0, np.pi / 2, np.pi, 1.5 * np.pi], rtol=1e-15)


def test_from_ranges_rejects_unknown_and_missing():
    with pytest.raises(ValueError, match="unknown coordinate"):
        SearchSpace.from_ranges({"x": 0, "y": 0, "z": 0, "zz": 1})
    with pytest.raises(ValueError, match="missing"):
        SearchSpace.from_ranges({"x": 0, "y": 0})
    with pytest.raises(ValueError, match="coordinate y"):
        SearchSpace.from_ranges({"x": 0, "y": "1:0", "z": 0})
    with pytest.raises(ValueError, match="increasing"):
        SearchSpace(("x", "y", "z"), (np.array([1.0, 0.0]), np.zeros(1), np.zeros(1)))


def test_indices_are_checked():
    s = SearchSpace.from_ranges({"x": "0:2", "y": "0:1", "z": 0})
    with pytest.raises(ValueError, match="out of the grid"):
        s.bases([[3, 0, 0]])
    with pytest.raises(ValueError, match="shape"):
        s.bases([[0, 0]])
    with pytest.raises(ValueError, match="integers"):
        s.bases([[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="out of the grid"):
        s.bases(np.array([[0, -1, 0]], dtype=np.intp))
    # other integer types take the converting path, to the same bases
    np.testing.assert_array_equal(s.bases(np.array([[2, 1, 0]], dtype=np.int32)), [[2.0, 1.0, 0.0]])
    with pytest.raises(ValueError, match="out of the grid"):
        s.bases(np.array([[0, 2, 0]], dtype=np.uint8))


def test_all_indices_enumerates_in_ravel_order():
    s = SearchSpace.from_ranges({"x": "0:4", "y": "0:2", "z": "0:0.5:1"})
    chunks = list(s.all_indices(chunk=7))
    assert all(len(c) <= 7 for c in chunks)
    idx = np.concatenate(chunks)
    assert idx.shape == (s.size, 3)
    np.testing.assert_array_equal(s.ravel(idx), np.arange(s.size))
    expected = np.array(list(np.ndindex(*s.shape)))
    np.testing.assert_array_equal(idx, expected)


@given(st.data())
def test_nearest_indices_inverts_bases(data):
    s = SearchSpace.from_ranges({"x": "-1:0.1:1", "y": "-0.5:0.05:0.5", "z": "0:0.2:1"})
    idx = np.array([data.draw(st.integers(0, n - 1)) for n in s.shape])
    np.testing.assert_array_equal(s.nearest_indices(s.bases(idx)), idx)
    np.testing.assert_array_equal(s.unravel(s.ravel(idx)), idx)
