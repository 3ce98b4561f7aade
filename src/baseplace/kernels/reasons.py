"""Why a configuration or a base is infeasible: small integer codes that batch well."""

from __future__ import annotations

from enum import IntEnum


class Reason(IntEnum):
    """Feasibility codes. A base is checked in the order footprint, reach, IK, position, speed,
    torque, collision (the first failure is reported); the codes keep their values across
    versions, so the two added with cells come last. A larger code is a check further on (the
    footprint, which holds for every configuration of a base, is never compared), except
    ``NOT_FINITE``."""

    FEASIBLE = 0
    UNREACHABLE = 1  # a task point is outside the arm's reach
    NO_IK_SOLUTION = 2  # the numeric solver found no solution from any start
    POSITION_LIMIT = 3  # every solution leaves a joint's position range
    VELOCITY_LIMIT = 4  # the move needs more than a joint's rated speed
    TORQUE_LIMIT = 5  # the move needs more than a joint's rated torque
    NOT_FINITE = 6  # the computation produced NaN or inf (bad input)
    FOOTPRINT = 7  # the pedestal stands in a keep-out zone or an obstacle
    COLLISION = 8  # a link comes too close to an obstacle, the floor or the arm itself

    @property
    def text(self) -> str:
        return _TEXT[self]

    @property
    def label(self) -> str:
        """A few words for a legend."""
        return _LABEL[self]


_TEXT = {
    Reason.FEASIBLE: "feasible",
    Reason.UNREACHABLE: "a task point is out of reach",
    Reason.NO_IK_SOLUTION: "no inverse-kinematics solution found",
    Reason.POSITION_LIMIT: "a joint would leave its position range",
    Reason.VELOCITY_LIMIT: "a joint would exceed its rated speed",
    Reason.TORQUE_LIMIT: "a joint would exceed its rated torque",
    Reason.NOT_FINITE: "a base coordinate or a result is not a finite number",
    Reason.FOOTPRINT: "the pedestal stands in a keep-out zone or an obstacle",
    Reason.COLLISION: "a link hits an obstacle, the floor or the arm itself",
}

_LABEL = {
    Reason.FEASIBLE: "feasible",
    Reason.UNREACHABLE: "out of reach",
    Reason.NO_IK_SOLUTION: "no IK solution",
    Reason.POSITION_LIMIT: "joint range",
    Reason.VELOCITY_LIMIT: "speed limit",
    Reason.TORQUE_LIMIT: "torque limit",
    Reason.NOT_FINITE: "not finite",
    Reason.FOOTPRINT: "pedestal in a zone",
    Reason.COLLISION: "collision",
}
