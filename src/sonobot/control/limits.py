"""UR3 joint limits: the single place the control package (and the simulator) reads them from.

Values are from the Universal Robots UR3 (CB3 / e-Series) technical specifications:
every joint turns +-360 deg except the elbow, which the URDF (ur_description) restricts
to +-180 deg so that the upper and lower arm cannot collide; base, shoulder and elbow
reach 180 deg/s, the wrists 360 deg/s; rated torques are 56, 56, 28, 12, 12, 12 N*m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sonobot.control._validate import float_tuple

Vector6 = tuple[float, float, float, float, float, float]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits of a 6-DOF arm, joints ordered base, shoulder, elbow, wrist 1-3."""

    position_lower: Vector6 = (-_TWO_PI, -_TWO_PI, -math.pi, -_TWO_PI, -_TWO_PI, -_TWO_PI)
    """Lowest joint angle (rad) per joint."""

    position_upper: Vector6 = (_TWO_PI, _TWO_PI, math.pi, _TWO_PI, _TWO_PI, _TWO_PI)
    """Highest joint angle (rad) per joint; each must exceed ``position_lower``."""

    velocity: Vector6 = (math.pi, math.pi, math.pi, _TWO_PI, _TWO_PI, _TWO_PI)
    """Largest joint speed (rad/s) per joint, > 0."""

    torque: Vector6 = (56.0, 56.0, 28.0, 12.0, 12.0, 12.0)
    """Largest joint torque magnitude (N*m) per joint, > 0."""

    lower_array: np.ndarray = field(init=False, repr=False, compare=False)
    """Derived: ``position_lower`` as a read-only float64 array (rad), for fast vector checks."""

    upper_array: np.ndarray = field(init=False, repr=False, compare=False)
    """Derived: ``position_upper`` as a read-only float64 array (rad)."""

    def __post_init__(self) -> None:
        lower = float_tuple(self.position_lower, "position_lower", 6)
        upper = float_tuple(self.position_upper, "position_upper", 6)
        if not all(lo < hi for lo, hi in zip(lower, upper)):
            raise ValueError(
                f"position_upper must exceed position_lower joint by joint, got lower={lower}, upper={upper}"
            )
        object.__setattr__(self, "position_lower", lower)
        object.__setattr__(self, "position_upper", upper)
        for name, values in (("lower_array", lower), ("upper_array", upper)):
            arr = np.array(values)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "velocity", float_tuple(self.velocity, "velocity", 6, low=0.0, strict=True))
        object.__setattr__(self, "torque", float_tuple(self.torque, "torque", 6, low=0.0, strict=True))

    def within_position(self, q: np.ndarray) -> bool:
        """Whether joint angles ``q`` (rad, shape (6,)) lie inside the position limits (inclusive)."""
        q = np.asarray(q, dtype=np.float64)
        return bool(np.all(q >= self.lower_array) and np.all(q <= self.upper_array))


UR3_LIMITS = JointLimits()
"""Joint limits of the UR3 (position +-2*pi, elbow +-pi; velocity pi / 2*pi rad/s; torque 56/28/12 N*m)."""
