"""The physical bounds every number a user gives is checked against: one home for the task file's
schema, the URDF reader and the Python API alike.

The bounds are wide enough for any industrial cell and narrow enough that nothing downstream
overflows or loses its meaning (a 1e200 s move squares to infinity; a 1e-300 s one divides by
zero). Each check returns the value as a Python ``float`` (or an array) and raises
:class:`ValueError` with a one-line message that names ``what`` and the bound.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: A move's duration [s]: a millisecond to a bit over a day.
DURATION_S = (1e-3, 1e5)
#: Any coordinate or length [m]: a point, a base, a tool offset, a link (a kilometre).
LENGTH_M = 1e3
#: A link's mass or a payload [kg].
MASS_KG = 1e5
#: A link's principal moment of inertia [kg m^2].
INERTIA_KG_M2 = 1e5
#: An angle a person types [deg] (a few turns either way; rpy, yaw, limits, DH columns).
ANGLE_DEG = 3600.0
#: A joint's position limit [rad or m] when it has one (a hundred and fifty turns).
POSITION_LIMIT = 1e3
#: A joint's rated speed [rad/s or m/s] and torque [N m or N].
RATING = 1e6
#: The PACS-T exponent.
GAMMA = 10.0


def number_text(value: float) -> str:
    """A number as a person reads it in a message: at most 6 significant digits."""
    return f"{value:.6g}"


def real(value: Any, what: str) -> float:
    """``value`` as a finite float; not a bool, a string or an integer too large for a float."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{_lead(what)}expected a number, got {_kind(value)}")
    try:
        out = float(value)
    except OverflowError:
        raise ValueError(f"{_lead(what)}the number is too large (more than 1e308)") from None
    if not math.isfinite(out):
        raise ValueError(f"{_lead(what)}expected a finite number, got {out}")
    return out


def within(value: Any, what: str, low: float, high: float, unit: str) -> float:
    """:func:`real`, and ``low <= value <= high``."""
    out = real(value, what)
    if not low <= out <= high:
        raise ValueError(
            f"{_lead(what)}expected {number_text(low)} to {number_text(high)} {unit}, got {number_text(out)}"
        )
    return out


def duration_s(value: Any, what: str = "duration") -> float:
    """A move's duration [s] within :data:`DURATION_S`."""
    return within(value, what, *DURATION_S, "s")


def length_m(value: Any, what: str) -> float:
    """A coordinate or a length [m] within +-:data:`LENGTH_M`."""
    return within(value, what, -LENGTH_M, LENGTH_M, "m")


def mass_kg(value: Any, what: str = "mass") -> float:
    """A mass [kg], 0 to :data:`MASS_KG`."""
    return within(value, what, 0.0, MASS_KG, "kg")


def angle_deg(value: Any, what: str) -> float:
    """An angle a person typed [deg] within +-:data:`ANGLE_DEG`."""
    return within(value, what, -ANGLE_DEG, ANGLE_DEG, "deg")


def gamma(value: Any, what: str = "gamma") -> float:
    """The PACS-T exponent within +-:data:`GAMMA`."""
    return within(value, what, -GAMMA, GAMMA, "")


def rating(value: Any, what: str, unit: str) -> float:
    """A rated speed or torque: positive, at most :data:`RATING` (``inf`` for no rating)."""
    if isinstance(value, float | np.floating) and value == math.inf:
        return math.inf
    out = real(value, what)
    if not 0.0 < out <= RATING:
        raise ValueError(
            f"{_lead(what)}expected a positive number up to {number_text(RATING)} {unit}, "
            f"got {number_text(out)}"
        )
    return out


def lengths_m(values: ArrayLike, what: str) -> NDArray[np.float64]:
    """An array of coordinates [m], every entry within +-:data:`LENGTH_M`."""
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{_lead(what)}values must be finite")
    if arr.size and np.abs(arr).max() > LENGTH_M:
        worst = float(np.abs(arr).max())
        raise ValueError(
            f"{_lead(what)}expected coordinates within +-{number_text(LENGTH_M)} m, got {number_text(worst)}"
        )
    return arr


def inertia_kg_m2(matrix: ArrayLike, what: str = "inertia") -> NDArray[np.float64]:
    """A rotational inertia [kg m^2], shape (3, 3): symmetric, positive semi-definite (a point
    mass has zero inertia, so zero moments are allowed), each moment at most
    :data:`INERTIA_KG_M2`. See :func:`breaks_triangle_inequality` for the check that real files
    fail too often to refuse them for it."""
    arr = np.asarray(matrix, dtype=float)
    if arr.shape != (3, 3):
        raise ValueError(f"{_lead(what)}expected a 3x3 matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{_lead(what)}values must be finite")
    scale = float(np.abs(arr).max())
    if scale > INERTIA_KG_M2:
        raise ValueError(
            f"{_lead(what)}moments up to {number_text(INERTIA_KG_M2)} kg m^2, got {number_text(scale)}"
        )
    if np.abs(arr - arr.T).max() > _tolerance(scale):
        raise ValueError(f"{_lead(what)}the inertia matrix must be symmetric")
    lowest = float(np.linalg.eigvalsh(0.5 * (arr + arr.T))[0])
    if lowest < -_tolerance(scale):
        raise ValueError(
            f"{_lead(what)}not a physical inertia, a principal moment is negative "
            f"({number_text(lowest)} kg m^2)"
        )
    return arr


def breaks_triangle_inequality(matrix: ArrayLike) -> bool:
    """Whether an inertia's principal moments break ``I1 <= I2 + I3``, which every rigid body
    obeys. Published data does (the Puma 560's links 1 and 3, placeholder inertias in the PR2's
    URDF), and the dynamics stay well defined, so readers warn rather than refuse."""
    arr = np.asarray(matrix, dtype=float)
    moments = np.linalg.eigvalsh(0.5 * (arr + arr.T))
    return bool(moments[2] > moments[0] + moments[1] + _tolerance(float(np.abs(arr).max())))


def _tolerance(scale: float) -> float:
    return 1e-9 * scale + 1e-15


def _lead(what: str) -> str:
    """``what`` as the head of a message ("" for the schema, whose errors name the field)."""
    return f"{what}: " if what else ""


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        try:
            float(value)
        except ValueError:
            return f"the text {shown!r}"
        # PyYAML (YAML 1.1) reads 1e-6 as text; 1.0e-6 is a number
        return f"the text {shown!r} (quoted, or an exponent without a decimal point: write 1.0e-6)"
    return type(value).__name__
