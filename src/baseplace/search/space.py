"""The discrete search space: a grid of candidate base positions (and optionally yaws)."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from functools import cached_property
from numbers import Real

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kernels import bounds

#: The coordinates a base placement can search over, in this order.
COORDINATES = ("x", "y", "z", "yaw")

#: Grid points per objective call of a search that walks the whole grid (the exhaustive search):
#: few enough calls that Python's overhead vanishes, each a progress step.
SWEEP_CHUNK = 8192

#: Largest number of values one text range may expand to.
MAX_RANGE_VALUES = 10_000_000
#: Largest number of bases a space may hold (its indices stay exact in int64 and float64).
MAX_SPACE_BASES = 10**15
#: Decimal exponents a number in a text range may have: 1e-12 to 1e12 (and 0).
_EXPONENTS = (-12, 12)

RangeSpec = str | float | int | Sequence[float] | NDArray[np.float64]


def _decimal(text: str, where: str) -> Decimal:
    try:
        value = Decimal(text.strip())
    except InvalidOperation:
        raise ValueError(f"range {where!r}: {text.strip()!r} is not a number") from None
    if not value.is_finite():
        raise ValueError(f"range {where!r}: {text.strip()!r} is not a finite number")
    if value != 0 and not _EXPONENTS[0] <= value.adjusted() <= _EXPONENTS[1]:
        raise ValueError(
            f"range {where!r}: {text.strip()[:40]!r} is out of scale (numbers from 1e{_EXPONENTS[0]} "
            f"to 1e{_EXPONENTS[1]}, or 0)"
        )
    return value


def parse_range(spec: RangeSpec) -> NDArray[np.float64]:
    """Parse a MATLAB-style range into a sorted array of discrete values.

    Parameters
    ----------
    spec : str, float, int or sequence of float
        ``"start:step:stop"`` (both ends included when the step reaches them),
        ``"start:stop"`` (step 1), a single number as text or as a number (one fixed value),
        or an explicit sequence of values.

    Returns
    -------
    values : ndarray, shape (n,)
        Sorted, distinct, finite values. Text ranges are computed in decimal arithmetic as
        ``start + k * step`` and only then converted to float, so ``"0:0.1:0.3"`` gives
        ``[0, 0.1, 0.2, 0.3]`` and ``"-1:0.01:1"`` exactly 201 values, each the float nearest to
        its decimal value (``0.3``, not ``0.30000000000000004``).

    Raises
    ------
    ValueError
        For a zero step, a step pointing away from ``stop``, an empty range, NaN or infinite
        values, or text that is not a range.
    """
    if isinstance(spec, str):
        return _parse_text(spec)
    if isinstance(spec, Real):
        arr = np.array([float(spec)])
    else:
        arr = np.asarray(spec, dtype=float).ravel()
    if arr.size == 0:
        raise ValueError("range: no values given")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"range: values must be finite, got {arr.tolist()}")
    return np.unique(arr)


def _parse_text(text: str) -> NDArray[np.float64]:
    parts = text.split(":")
    if len(parts) == 1:
        start = stop = _decimal(parts[0], text)
        step = Decimal(1)
    elif len(parts) == 2:
        start, stop = (_decimal(p, text) for p in parts)
        step = Decimal(1)
    elif len(parts) == 3:
        start, step, stop = (_decimal(p, text) for p in parts)
    else:
        raise ValueError(f"range {text!r}: expected 'start:step:stop', 'start:stop' or a number")
    if step == 0:
        raise ValueError(f"range {text!r}: the step must not be zero")
    if (stop - start) * step < 0:
        raise ValueError(
            f"range {text!r} is empty: the step {step} points away from stop {stop} (start {start})"
        )
    count = int((stop - start) / step) + 1  # int() truncates towards zero: stop is inclusive
    if count > MAX_RANGE_VALUES:
        raise ValueError(f"range {text!r} has {count} values, more than {MAX_RANGE_VALUES}")
    values = np.array([float(start + k * step) for k in range(count)])
    if not np.all(np.isfinite(values)):
        raise ValueError(f"range {text!r}: values must be finite in double precision")
    return np.unique(values)


@dataclass(frozen=True, eq=False)
class SearchSpace:
    """A rectangular grid of candidate bases: discrete values per coordinate.

    Attributes
    ----------
    names : tuple of str
        ``("x", "y", "z")`` or ``("x", "y", "z", "yaw")``.
    values : tuple of ndarray
        ``values[i]`` has shape (n_i,): the sorted discrete values of coordinate ``names[i]``
        ([m] for x, y, z; [rad] for yaw).
    """

    names: tuple[str, ...]
    values: tuple[NDArray[np.float64], ...]

    def __post_init__(self) -> None:
        names = tuple(self.names)
        if names not in (COORDINATES[:3], COORDINATES):
            raise ValueError(f"coordinates must be x, y, z and optionally yaw, got {names}")
        if len(self.values) != len(names):
            raise ValueError(f"{len(names)} coordinates but {len(self.values)} value arrays")
        values = []
        for name, vals in zip(names, self.values, strict=True):
            arr = np.array(vals, dtype=float).ravel()
            if arr.size == 0 or not np.all(np.isfinite(arr)):
                raise ValueError(f"coordinate {name}: needs at least one finite value")
            if np.any(np.diff(arr) <= 0):
                raise ValueError(f"coordinate {name}: values must be strictly increasing")
            if name == "yaw":
                if np.abs(arr).max() > np.deg2rad(bounds.ANGLE_DEG):
                    raise ValueError(f"coordinate yaw: expected angles within +-{bounds.ANGLE_DEG:g} deg")
            else:
                bounds.lengths_m(arr, f"coordinate {name}")
            arr.setflags(write=False)
            values.append(arr)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "values", tuple(values))
        size = math.prod(v.size for v in values)  # Python integers: no overflow
        if size > MAX_SPACE_BASES:
            raise ValueError(f"the space has {size:.3g} bases, more than {MAX_SPACE_BASES:.0e}")

    @classmethod
    def from_ranges(cls, ranges: Mapping[str, RangeSpec]) -> SearchSpace:
        """Build a space from one range per coordinate.

        Parameters
        ----------
        ranges : mapping
            Keys ``"x"``, ``"y"``, ``"z"`` (required, [m]) and ``"yaw"`` (optional, given in
            **degrees** and stored in radians); values as accepted by :func:`parse_range`.

        Examples
        --------
        >>> SearchSpace.from_ranges({"x": "-1:0.01:1", "y": "-1:0.01:1", "z": 0}).shape
        (201, 201, 1)
        """
        unknown = set(ranges) - set(COORDINATES)
        if unknown:
            raise ValueError(f"unknown coordinate(s) {sorted(unknown)}: expected {', '.join(COORDINATES)}")
        missing = [c for c in COORDINATES[:3] if c not in ranges]
        if missing:
            raise ValueError(f"missing range for coordinate(s) {', '.join(missing)}")
        names = COORDINATES if "yaw" in ranges else COORDINATES[:3]
        values = []
        for name in names:
            try:
                vals = parse_range(ranges[name])
            except ValueError as exc:
                raise ValueError(f"coordinate {name}: {exc}") from None
            values.append(np.deg2rad(vals) if name == "yaw" else vals)
        return cls(names, tuple(values))

    @property
    def dims(self) -> int:
        """Number of coordinates d (3 or 4)."""
        return len(self.names)

    # cached: a search asks for these at every step (PACS: thousands of times a run)
    @cached_property
    def shape(self) -> tuple[int, ...]:
        """Number of values per coordinate, ``(n_x, n_y, n_z[, n_yaw])``."""
        return tuple(v.size for v in self.values)

    @cached_property
    def size(self) -> int:
        """Number of grid points."""
        return math.prod(self.shape)

    @cached_property
    def _index_ends(self) -> NDArray[np.intp]:
        return np.array(self.shape, dtype=np.intp)

    def bases(self, indices: ArrayLike) -> NDArray[np.float64]:
        """Coordinates of grid points.

        Parameters
        ----------
        indices : array_like of int, shape (N, d) or (d,)
            Value index per coordinate.

        Returns
        -------
        bases : ndarray, shape (N, d) or (d,)
            ``bases[k, i] = values[i][indices[k, i]]``.
        """
        idx = self.check_indices(indices)
        out = np.empty(idx.shape, dtype=float)
        for i, vals in enumerate(self.values):
            out[..., i] = vals[idx[..., i]]
        return out

    def check_indices(self, indices: ArrayLike) -> NDArray[np.intp]:
        """Validate integer indices, shape (..., d), and return them as an ``intp`` array."""
        idx = np.asarray(indices)
        if idx.shape[-1:] != (self.dims,):
            raise ValueError(f"indices must have shape (..., {self.dims}), got {idx.shape}")
        if idx.dtype != np.intp:  # the searches' own indices are: no dtype checks on their path
            if idx.size and not np.issubdtype(idx.dtype, np.integer):
                raise ValueError(f"indices must be integers, got dtype {idx.dtype}")
            idx = idx.astype(np.intp)
        if idx.size and ((idx < 0) | (idx >= self._index_ends)).any():
            raise ValueError("indices out of the grid")
        return idx

    def nearest_indices(self, point: ArrayLike) -> NDArray[np.intp]:
        """Indices of the grid point nearest to a point, per coordinate.

        Parameters
        ----------
        point : array_like, shape (d,) or (N, d)
            Coordinates ([m], yaw in [rad]); points outside the grid snap to its edge.

        Returns
        -------
        indices : ndarray of int, shape (d,) or (N, d)
            Ties (a point exactly between two values) go to the lower value.
        """
        p = np.asarray(point, dtype=float)
        if p.shape[-1:] != (self.dims,):
            raise ValueError(f"point must have shape (..., {self.dims}), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError("point must be finite")
        out = np.empty(p.shape, dtype=np.intp)
        for i, vals in enumerate(self.values):
            hi = np.clip(np.searchsorted(vals, p[..., i]), 1, max(vals.size - 1, 1))
            lo = hi - 1
            if vals.size == 1:
                out[..., i] = 0
                continue
            take_hi = np.abs(vals[hi] - p[..., i]) < np.abs(p[..., i] - vals[lo])
            out[..., i] = np.where(take_hi, hi, lo)
        return out

    def ravel(self, indices: ArrayLike) -> NDArray[np.int64]:
        """Flat (C-order) grid index of each point, shape (...,) from indices (..., d)."""
        idx = self.check_indices(indices)
        return np.asarray(np.ravel_multi_index(tuple(np.moveaxis(idx, -1, 0)), self.shape), dtype=np.int64)

    def unravel(self, flat: ArrayLike) -> NDArray[np.intp]:
        """Indices (..., d) of flat (C-order) grid indices (...,)."""
        f = np.asarray(flat, dtype=np.int64)
        if f.ndim == 0:  # one base (a search's best, at every step): a third of the time
            return np.array(np.unravel_index(int(f), self.shape), dtype=np.intp)
        return np.stack(np.unravel_index(f, self.shape), axis=-1).astype(np.intp)

    def all_indices(self, chunk: int = SWEEP_CHUNK) -> Iterator[NDArray[np.intp]]:
        """Every grid point in C order (the last coordinate fastest), in chunks.

        Parameters
        ----------
        chunk : int
            Largest number of points per yielded array.

        Yields
        ------
        indices : ndarray of int, shape (n, d)
            ``n <= chunk``; concatenated, the chunks enumerate the grid in ``ravel`` order.
        """
        if chunk < 1:
            raise ValueError(f"chunk must be positive, got {chunk}")
        for start in range(0, self.size, chunk):
            yield self.unravel(np.arange(start, min(start + chunk, self.size)))

    def centre_indices(self) -> NDArray[np.intp]:
        """Indices (d,) of the grid point nearest the middle of every coordinate's range."""
        mid = [0.5 * (v[0] + v[-1]) for v in self.values]
        return self.nearest_indices(np.array(mid))

    def describe(self) -> str:
        """One line such as ``x: 201 values in [-1, 1]; y: ...``."""
        parts = []
        for name, vals in zip(self.names, self.values, strict=True):
            shown = np.rad2deg(vals) if name == "yaw" else vals
            unit = " deg" if name == "yaw" else ""
            if vals.size == 1:
                parts.append(f"{name} = {shown[0]:g}{unit}")
            else:
                parts.append(f"{name}: {vals.size} values in [{shown[0]:g}, {shown[-1]:g}]{unit}")
        return "; ".join(parts)
