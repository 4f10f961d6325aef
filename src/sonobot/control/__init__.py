"""Pure-numpy control stack of the F2D method (paper Section II-C, Eq. 10-13).

* :mod:`~sonobot.control.admittance`: desired force -> position correction (Eq. 10).
* :mod:`~sonobot.control.kinematics`: UR3 FK, Jacobian (Eq. 11) and analytic IK.
* :mod:`~sonobot.control.dynamics`: computed-torque PD through inverse dynamics (Eq. 12-13).
* :mod:`~sonobot.control.safety`: action validation, speed bound, force/workspace retraction.
* :mod:`~sonobot.control.limits`: UR3 joint limits (position, velocity, torque).

Nothing here imports a simulator; the simulator supplies measurements and, for
:func:`computed_torque`, its inverse-dynamics function.
"""

from sonobot.control.admittance import Admittance, AdmittanceParams, discretize
from sonobot.control.dynamics import InverseDynamics, PDGains, TorqueCommand, computed_torque
from sonobot.control.kinematics import (
    UR3,
    DHParams,
    IKError,
    fk,
    fk_all,
    flange_from_tool,
    ik_all,
    ik_nearest,
    jacobian,
    joint_rates,
    pose_from_transform,
    tool_from_flange,
    transform_from_pose,
    transform_inverse,
)
from sonobot.control.limits import UR3_LIMITS, JointLimits
from sonobot.control.safety import (
    SafetyConfig,
    SafetyEvent,
    SafetyMonitor,
    SafetyReason,
    clamp_step,
    validate_action,
)

__all__ = [
    "Admittance",
    "AdmittanceParams",
    "DHParams",
    "IKError",
    "InverseDynamics",
    "JointLimits",
    "PDGains",
    "SafetyConfig",
    "SafetyEvent",
    "SafetyMonitor",
    "SafetyReason",
    "TorqueCommand",
    "UR3",
    "UR3_LIMITS",
    "clamp_step",
    "computed_torque",
    "discretize",
    "fk",
    "fk_all",
    "flange_from_tool",
    "ik_all",
    "ik_nearest",
    "jacobian",
    "joint_rates",
    "pose_from_transform",
    "tool_from_flange",
    "transform_from_pose",
    "transform_inverse",
    "validate_action",
]
