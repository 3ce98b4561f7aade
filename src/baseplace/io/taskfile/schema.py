"""The task file's shape: pydantic models that check every field, refusing unknown ones.

Field validators turn what a person types into plain numbers and names (angles stay in degrees
here; :mod:`.build` converts them); the messages they raise end up, via :mod:`.loading`, in a
one-line :class:`~.errors.TaskFileError`. Names of methods and criteria come from their own tables
(:data:`baseplace.search.METHODS`, :data:`baseplace.model.task.CRITERIA`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

from ...kernels import bounds
from ...model.task import CRITERIA, PROFILES
from ...search.registry import METHODS
from .errors import describe_value

#: A method parameter as a task file spells it -> the search's keyword (``ants`` is PACS's n_a).
PARAMETER_KEYS = {
    "max_iterations": "max_iterations",
    "ants": "n_ants",
    "q0": "q0",
    "rho": "rho",
    "xi": "xi",
    "max_exhaustive": "max_exhaustive",
}


def _numbers(n: int | tuple[int, ...], bound: Callable[[Any, str], float] = bounds.real) -> Any:
    """A validator for a list of ``n`` numbers (``n`` may be a tuple of allowed lengths), each
    checked by ``bound`` (one of :mod:`baseplace.kernels.bounds`)."""
    allowed = (n,) if isinstance(n, int) else n

    def check(value: Any) -> list[float]:
        if isinstance(value, str | bytes) or not isinstance(value, Sequence):
            raise ValueError(f"expected {_count_text(allowed)}, got {describe_value(value)}")
        if len(value) not in allowed:
            raise ValueError(f"expected {_count_text(allowed)}, got {len(value)}")
        return [bound(v, "") for v in value]

    return BeforeValidator(check)


def _count_text(allowed: tuple[int, ...]) -> str:
    return " or ".join(str(a) for a in allowed) + " numbers"


def _human(value: Any) -> list[float]:
    """The human base: x, y, z [m] and optionally a yaw [deg]."""
    numbers = _numbers((3, 4)).func(value)
    for i, v in enumerate(numbers):
        (bounds.angle_deg if i == 3 else bounds.length_m)(v, "")
    return [float(v) for v in numbers]


def _checked(bound: Callable[[Any, str], float]) -> Any:
    return BeforeValidator(lambda value: bound(value, ""))


Vec3 = Annotated[list[float], _numbers(3, bounds.length_m)]
Angles3 = Annotated[list[float], _numbers(3, bounds.angle_deg)]
Mass = Annotated[float, _checked(bounds.mass_kg)]
Duration = Annotated[float, _checked(bounds.duration_s)]
Gamma = Annotated[float, _checked(bounds.gamma)]
Positive = Annotated[float, _checked(lambda v, what: bounds.rating(v, what, ""))]
Count = Annotated[int, Field(ge=1, strict=True)]
Share = Annotated[float, Field(ge=0, le=1), _checked(bounds.real)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class PoseSpec(_Strict):
    """A tool pose: position [m] and roll-pitch-yaw (fixed x, y, z axes) [deg]."""

    position: Vec3
    rpy_deg: Angles3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class MoveSpec(_Strict):
    start: Vec3 | PoseSpec
    goal: Vec3 | PoseSpec
    duration: Duration
    payload: Mass | None = None

    @field_validator("start", "goal", mode="before")
    @classmethod
    def _point_or_pose(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return PoseSpec.model_validate(value)
        return _numbers(3).func(value)


class CriterionSpec(_Strict):
    """``criterion:`` as a mapping. Joints are numbered from 1, as on a robot's drawing."""

    name: str
    gamma: Gamma = 1.0
    energy: Literal["signed", "absolute"] | None = None
    joints: list[Count] | None = None
    critic_joint: Count | None = None

    @field_validator("name", mode="before")
    @classmethod
    def _criterion_name(cls, value: Any) -> Any:
        return _known_name(value, "criterion", CRITERIA)

    @model_validator(mode="after")
    def _consistent(self) -> CriterionSpec:
        if self.name == "absolute-work" and self.energy == "signed":
            raise ValueError("absolute-work counts the absolute work: it cannot take energy: signed")
        return self


class MethodSpec(_Strict):
    """``method:`` as a mapping: a search strategy, its seed and budget, PACS's parameters and
    ``auto``'s ``max_exhaustive``."""

    name: str = "auto"
    seed: Annotated[int, Field(ge=0, strict=True)] = 0
    budget: Count | None = None
    max_iterations: Count | None = None
    ants: Count | None = None
    q0: Share | None = None
    rho: Share | None = None
    xi: Share | None = None
    max_exhaustive: Annotated[int, Field(ge=0, strict=True)] | None = None

    @field_validator("name", mode="before")
    @classmethod
    def _method_name(cls, value: Any) -> Any:
        return _known_name(value, "method", tuple(METHODS))

    @model_validator(mode="after")
    def _parameters_of_the_method(self) -> MethodSpec:
        takes = METHODS[self.name].parameters
        given = [
            k for k, param in PARAMETER_KEYS.items() if getattr(self, k) is not None and param not in takes
        ]
        if given:
            owners = [m for m in METHODS if PARAMETER_KEYS[given[0]] in METHODS[m].parameters]
            raise ValueError(f"{', '.join(given)} apply to {' and '.join(owners)} only, not to {self.name}")
        return self


class LimitsSpec(_Strict):
    """Joint limits of an inline robot: deg, deg/s and N m (m, m/s and N for prismatic joints)."""

    position: list[Annotated[list[float], _numbers(2)]] | None = None
    velocity: list[Positive] | None = None
    torque: list[Positive] | None = None


class DHRobotSpec(_Strict):
    """An inline robot: a DH table with per-link inertial data in the DH link frames.

    ``rows`` are ``(a_{i-1}, alpha_{i-1}, d_i, theta_i)`` for ``convention: modified`` and
    ``(d_i, theta_i, a_i, alpha_i)`` for ``standard`` [m and ``angle_unit``]. ``inertia`` per link
    is 3 numbers (principal moments), 6 (``ixx, iyy, izz, ixy, ixz, iyz``) or a 3x3 matrix, about
    the link's centre of mass [kg m^2].
    """

    name: str = "inline-arm"
    convention: Literal["modified", "standard"]
    angle_unit: Literal["deg", "rad"]  # required: a DH table of bare numbers is ambiguous otherwise
    rows: list[Annotated[list[float], _numbers(4)]]
    joint_types: list[Literal["revolute", "prismatic"]] | None = None
    mass: list[Mass]
    com: list[Vec3]
    inertia: list[Any]
    limits: LimitsSpec | None = None
    energy_joints: list[Count] | None = None
    critic_joint: Count = 2
    tool: PoseSpec | None = None


class UrdfRobotSpec(_Strict):
    """A URDF file (relative to the task file) and optionally the link the chain ends at."""

    urdf: str
    tip: str | None = None


def _size(value: Any, what: str) -> float:
    """A solid's dimension: a positive length [m]."""
    length = bounds.length_m(value, what)
    if not length > 0:
        raise ValueError(f"expected a positive size [m], got {bounds.number_text(length)}")
    return length


Size = Annotated[float, _checked(_size)]


class CylinderSpec(_Strict):
    radius: Size
    length: Size


class SolidSpec(_Strict):
    """An obstacle or keep-out zone: one of ``box`` (full side lengths), ``cylinder`` (axis along
    its local z), ``sphere`` (radius) or ``mesh`` (a file relative to the task file, with
    ``scale``), placed by its centre ``position`` [m] (a mesh by its own origin) and ``rpy_deg``."""

    name: str
    box: Annotated[list[float], _numbers(3, _size)] | None = None
    cylinder: CylinderSpec | None = None
    sphere: Size | None = None
    mesh: str | None = None
    scale: Size | None = None
    position: Vec3
    rpy_deg: Angles3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])

    @model_validator(mode="after")
    def _one_shape(self) -> SolidSpec:
        given = [k for k in ("box", "cylinder", "sphere", "mesh") if getattr(self, k) is not None]
        if len(given) != 1:
            found = ", ".join(given) if given else "none"
            raise ValueError(f"give exactly one shape of box, cylinder, sphere or mesh (found {found})")
        if self.scale is not None and self.mesh is None:
            raise ValueError("scale applies to a mesh only")
        return self


class FootprintSpec(_Strict):
    radius: Annotated[float, _checked(lambda v, what: bounds.within(v, what, 0.0, 100.0, "m"))]


class SelfCollisionSpec(_Strict):
    """Link pairs to leave out of, or to add to, the automatic choice of pairs checked."""

    ignore: list[Annotated[list[str], Field(min_length=2, max_length=2)]] = Field(default_factory=list)
    check: list[Annotated[list[str], Field(min_length=2, max_length=2)]] = Field(default_factory=list)


class CellSpec(_Strict):
    """``cell:``: what surrounds the robot (see :class:`baseplace.model.cell.Cell`)."""

    floor: Annotated[float, _checked(bounds.length_m)] | None = None
    clearance: Annotated[float, _checked(lambda v, what: bounds.within(v, what, 0.0, 1.0, "m"))] = 0.0
    obstacles: list[SolidSpec] = Field(default_factory=list)
    keep_out: list[SolidSpec] = Field(default_factory=list)
    base_footprint: FootprintSpec | None = None
    self_collision: bool | SelfCollisionSpec = True


class TaskSpec(_Strict):
    """The whole document."""

    robot: str | UrdfRobotSpec | DHRobotSpec
    moves: Annotated[list[MoveSpec], Field(min_length=1)]
    profile: str = "cubic"
    payload: Mass = 0.0
    tool: PoseSpec | None = None
    configuration: str = "auto"
    criterion: str | CriterionSpec = "index-ed"
    human: Annotated[list[float], BeforeValidator(_human)] | None = None
    search: dict[str, Any]
    method: str | MethodSpec = "auto"
    cell: CellSpec | None = None

    @field_validator("robot", mode="before")
    @classmethod
    def _robot_kind(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return (
                UrdfRobotSpec.model_validate(value) if "urdf" in value else DHRobotSpec.model_validate(value)
            )
        return value

    @field_validator("criterion", mode="before")
    @classmethod
    def _criterion_kind(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return CriterionSpec.model_validate(value)
        return _known_name(value, "criterion", CRITERIA)

    @field_validator("method", mode="before")
    @classmethod
    def _method_kind(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return MethodSpec.model_validate(value)
        return _known_name(value, "method", tuple(METHODS))

    @field_validator("profile", mode="before")
    @classmethod
    def _profile_name(cls, value: Any) -> Any:
        return _known_name(value, "profile", PROFILES)


def _known_name(value: Any, what: str, names: Sequence[str]) -> Any:
    """``value`` unchanged unless it is a name not in ``names`` (other kinds are pydantic's to refuse).

    Checked before pydantic's Literal check so that the message lists the names a person may use.
    """
    if isinstance(value, str) and value not in names:
        raise ValueError(f"unknown {what} {value!r}: expected one of {', '.join(names)}")
    return value


#: Every model of the document, for suggesting the field a misspelt one was meant to be.
SPEC_MODELS: tuple[type[BaseModel], ...] = (
    TaskSpec,
    MoveSpec,
    PoseSpec,
    CriterionSpec,
    MethodSpec,
    DHRobotSpec,
    UrdfRobotSpec,
    LimitsSpec,
    CellSpec,
    SolidSpec,
    CylinderSpec,
    FootprintSpec,
    SelfCollisionSpec,
)
