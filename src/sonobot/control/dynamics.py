"""Computed-torque joint control (paper Section II-C, Eq. 12-13), pure numpy.

The joint targets from IK are tracked with a PD law passed through the arm's inverse
dynamics ``ID(q, qdot, qddot) = D(q) qddot + C(q, qdot) qdot + G(q)`` (Eq. 12):

    tau = ID(q, qdot, qddot_des + Kp (q_des - q) + Kd (qdot_des - qdot))     (Eq. 13)

With an exact ID model the joint error e = q_des - q then obeys
``e'' + Kd e' + Kp e = 0`` on every joint, independent of the arm's configuration.
(The paper prints Eq. 13 with the errors as ``q - q_des``; the sign used here is the
stable one.) The inverse dynamics is supplied by the caller, e.g. PyBullet's
``calculateInverseDynamics`` wrapped as a function, so this module needs no simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from sonobot.control._validate import finite_array, finite_scalar, float_tuple
from sonobot.control.limits import UR3_LIMITS, JointLimits, Vector6

InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""``inverse_dynamics(q, qdot, qddot) -> tau``: joint angles (rad), rates (rad/s) and
accelerations (rad/s^2), each shape (6,), to joint torques (N*m), shape (6,)."""

__all__ = ["InverseDynamics", "JointLimits", "PDGains", "TorqueCommand", "UR3_LIMITS", "computed_torque"]


@dataclass(frozen=True)
class PDGains:
    """Joint-space PD gains of Eq. 13. They act on accelerations (through ID), so every
    joint behaves like ``e'' + kd e' + kp e = 0``: natural frequency sqrt(kp), damping
    ratio kd / (2 sqrt(kp)).

    Defaults kp = 400, kd = 40: 20 rad/s natural frequency, critically damped (zeta = 1),
    settling in ~0.3 s; 20 rad/s x (1/240 s) = 0.08 keeps the 240 Hz loop far from its
    sampling limit.
    """

    kp: Vector6 = (400.0,) * 6
    """Proportional gain per joint (1/s^2, i.e. (rad/s^2) per rad of error), >= 0."""

    kd: Vector6 = (40.0,) * 6
    """Derivative gain per joint (1/s, i.e. (rad/s^2) per rad/s of error), >= 0."""

    kp_array: np.ndarray = field(init=False, repr=False, compare=False)
    """Derived: ``kp`` as a read-only float64 array (the control loop's hot path)."""

    kd_array: np.ndarray = field(init=False, repr=False, compare=False)
    """Derived: ``kd`` as a read-only float64 array."""

    def __post_init__(self) -> None:
        for name in ("kp", "kd"):
            values = float_tuple(getattr(self, name), name, 6, low=0.0)
            arr = np.array(values)
            arr.flags.writeable = False
            object.__setattr__(self, name, values)
            object.__setattr__(self, f"{name}_array", arr)

    @classmethod
    def critically_damped(cls, natural_frequency: float) -> PDGains:
        """Gains ``kp = w^2``, ``kd = 2 w`` on every joint for a natural frequency ``w`` (rad/s, > 0)."""
        w = finite_scalar(natural_frequency, "natural_frequency", low=0.0, strict=True)
        return cls(kp=(w * w,) * 6, kd=(2.0 * w,) * 6)

    @property
    def natural_frequency(self) -> np.ndarray:
        """sqrt(kp) per joint (rad/s)."""
        return np.sqrt(self.kp)

    @property
    def damping_ratio(self) -> np.ndarray:
        """kd / (2 sqrt(kp)) per joint (dimensionless; inf where kp = 0)."""
        with np.errstate(divide="ignore"):
            return np.asarray(self.kd) / (2.0 * np.sqrt(self.kp))


class TorqueCommand(NamedTuple):
    """Result of :func:`computed_torque`."""

    tau: np.ndarray
    """Joint torques (N*m), shape (6,), within the torque limits."""

    clamped: bool
    """Whether any joint torque had to be clamped to its limit."""


def computed_torque(
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    qdd_des: np.ndarray,
    inverse_dynamics: InverseDynamics,
    gains: PDGains = PDGains(),
    torque_limits: Vector6 = UR3_LIMITS.torque,
    validate: bool = True,
) -> TorqueCommand:
    """Joint torques of the computed-torque PD law (Eq. 12-13), clamped to ``torque_limits``.

    Args:
        q: measured joint angles (rad), shape (6,).
        qd: measured joint rates (rad/s), shape (6,).
        q_des: desired joint angles (rad), shape (6,), e.g. from :func:`~sonobot.control.ik_nearest`.
        qd_des: desired joint rates (rad/s), shape (6,).
        qdd_des: desired joint accelerations (rad/s^2), shape (6,) (feed-forward; zeros if unknown).
        inverse_dynamics: ``ID(q, qd, qdd) -> tau`` of the arm (N*m), see :data:`InverseDynamics`.
        gains: PD gains.
        torque_limits: largest torque magnitude per joint (N*m), > 0.
        validate: check every input (default). The control loop passes False for its
            already-validated float64 arrays (the hot path at the physics rate; ``q`` and
            ``qd`` then go to ``inverse_dynamics`` without a defensive copy, and
            ``torque_limits`` must be a float64 array); the inverse-dynamics output is
            checked either way.

    Returns:
        :class:`TorqueCommand` ``(tau, clamped)``.

    Raises:
        ValueError: if an input is non-finite or has the wrong shape, a torque limit is not
            > 0, or ``inverse_dynamics`` returns anything but six finite torques.
    """
    if validate:
        q, qd = finite_array(q, "q", (6,)), finite_array(qd, "qd", (6,))
        q_des, qd_des = finite_array(q_des, "q_des", (6,)), finite_array(qd_des, "qd_des", (6,))
        qdd_des = finite_array(qdd_des, "qdd_des", (6,))
        limits = np.asarray(float_tuple(torque_limits, "torque_limits", 6, low=0.0, strict=True))
        q_id, qd_id = q.copy(), qd.copy()
    else:
        limits = torque_limits
        q_id, qd_id = q, qd
    qdd_cmd = qdd_des + gains.kp_array * (q_des - q) + gains.kd_array * (qd_des - qd)
    tau = np.asarray(inverse_dynamics(q_id, qd_id, qdd_cmd), dtype=np.float64)
    if tau.shape != (6,) or not math.isfinite(float(tau.sum())):
        raise ValueError(f"inverse_dynamics must return 6 finite torques (N*m), got {tau!r}")
    clamped = bool((np.abs(tau) > limits).any())
    if clamped or validate:  # a new array (= np.clip for finite values, without its overhead)
        tau = np.minimum(np.maximum(tau, -limits), limits)
    return TorqueCommand(tau, clamped)

