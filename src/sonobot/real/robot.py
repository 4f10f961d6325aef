"""The :class:`Robot` interface of the real system and its PyBullet implementation.

A :class:`Robot` is a Cartesian velocity-commanded arm with a force reading, run in fixed
control cycles: ``start_cycle`` / ``read`` / ``command_velocity`` / ``end_cycle`` (which
waits out the period), as ur_rtde's ``initPeriod`` / ``speedL`` / ``waitPeriod`` loop. The
control laws (:mod:`sonobot.real.control`) and the loop (:mod:`sonobot.real.loop`) see only
this interface, so the same code drives the PyBullet arm (:class:`SimRobot`) and a UR
(:class:`sonobot.real.ur.URRobot`).

Frames and units: world frame = the robot's base frame, metres; the TCP is the centre of
the probe face; forces are those the probe applies ON the environment (N, world frame,
pressing down gives a negative z force), torques likewise (N·m).
"""

from __future__ import annotations

import abc
import math
import time
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from sonobot.control._validate import clamp_norm, finite_array, finite_scalar


class RobotError(RuntimeError):
    """The robot cannot go on (the arm has been stopped or could not be reached)."""


class ConnectionLost(RobotError):
    """The connection to the robot dropped (the arm's watchdog stops it)."""


class ProtectiveStop(RobotError):
    """The robot is in a protective stop (triggered by the arm or by sonobot's safety layer)."""


@dataclass(frozen=True)
class RobotState:
    """One reading of the robot at the start of a control cycle."""

    time: float
    """Robot clock (s): time since the controller started."""
    force: np.ndarray
    """Contact force (N), shape (3,), world frame, that the probe applies on the environment."""
    torque: np.ndarray
    """Contact torque (N·m), shape (3,), world frame, that the probe applies on the environment."""
    position: np.ndarray
    """TCP (probe-face centre) position (x, y, z) in metres, world frame."""
    rotation: np.ndarray
    """TCP orientation as a rotation vector (rad), world frame; the tool z axis points into the tissue."""


@runtime_checkable
class ForceSensor(Protocol):
    """A force/torque reading at the probe: the UR's built-in sensor or an external one."""

    def zero(self) -> None:
        """Take the current reading as the zero (probe in free space, no contact)."""

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """(force N, torque N·m), each shape (3,), world frame, that the probe applies on the environment."""


def check_state(state: RobotState) -> RobotState:
    """The state if every reading is a finite 3-vector, else ValueError naming the field."""
    fields = (state.force, state.torque, state.position, state.rotation)
    if all(np.shape(v) == (3,) for v in fields) and np.isfinite(np.concatenate(fields)).all():
        return state  # the hot path: one check for all
    for name in ("force", "torque", "position", "rotation"):
        finite_array(getattr(state, name), f"robot reading {name}", (3,))
    return state


class Robot(abc.ABC):
    """A Cartesian velocity-commanded arm with a force reading, run in control cycles of :attr:`period` s.

    One cycle::

        token = robot.start_cycle()
        state = robot.read()
        robot.command_velocity(v)
        late = robot.end_cycle(token)

    Any method may raise :class:`ConnectionLost` or :class:`ProtectiveStop`; after either
    the arm is stopped (by itself) and the robot object only accepts :meth:`close`.
    """

    period: float
    """Control period (s), e.g. 1/125 for a CB3 UR."""

    def prepare(self) -> None:
        """Make the robot ready for an episode with the arm at rest (e.g. restart the control
        script a watchdog stopped while the client was idle); nothing by default."""

    @abc.abstractmethod
    def zero_force_sensor(self) -> None:
        """Zero the force reading (probe in free space)."""

    @abc.abstractmethod
    def read(self) -> RobotState:
        """The current :class:`RobotState`."""

    @abc.abstractmethod
    def start_cycle(self) -> float:
        """Mark the start of a cycle; returns its start time (s, :meth:`clock`)."""

    @abc.abstractmethod
    def end_cycle(self, start: float) -> bool:
        """Let the cycle's command act and wait out the period; True if the cycle was late
        (its work took longer than :attr:`period`)."""

    @abc.abstractmethod
    def command_velocity(self, velocity: np.ndarray, acceleration: float) -> None:
        """Move the TCP at `velocity` (m/s, world frame, orientation held), reached with
        `acceleration` (m/s²), until the next command."""

    @abc.abstractmethod
    def stop(self) -> None:
        """Decelerate the TCP to rest (normal stop)."""

    @abc.abstractmethod
    def protective_stop(self) -> None:
        """Trigger a protective stop: the arm halts and must be released on its pendant."""

    @abc.abstractmethod
    def close(self) -> None:
        """Stop and release the connection (idempotent)."""

    @abc.abstractmethod
    def clock(self) -> float:
        """Monotonic time (s) used for the cycle timing."""


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector (rad, shape (3,), angle in [0, pi]) of a 3x3 rotation matrix; closed
    form (~10x faster than scipy's, which the tests compare it with), the half-turn included
    (a probe pointing down is a half turn about a horizontal axis)."""
    R = np.asarray(R, dtype=float)
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    angle = math.acos(max(-1.0, min(1.0, (R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0)))
    if angle < 1e-6:
        return 0.5 * skew
    if angle < math.pi - 1e-3:
        return skew * (angle / (2.0 * math.sin(angle)))
    # near a half turn: the axis from the symmetric part, its sign from the antisymmetric one
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    axis = np.empty(3)
    axis[i] = math.sqrt(max(0.0, (R[i, i] + 1.0) / 2.0))
    axis[j] = (R[i, j] + R[j, i]) / (4.0 * axis[i])
    axis[k] = (R[i, k] + R[k, i]) / (4.0 * axis[i])
    axis /= np.linalg.norm(axis)
    if axis @ skew < 0:
        axis = -axis
    return angle * axis


_FLIP_YZ = np.array([1.0, -1.0, -1.0])[None, :]  # face frame (z out of the tissue) -> tool frame (z into it)


class Pacer:
    """Fixed-period pacing on a monotonic clock: :meth:`wait` sleeps until start + period
    and tells whether the work already overran it. ``realtime=False`` does not sleep (a
    simulated robot run as fast as it computes)."""

    def __init__(self, period: float, realtime: bool) -> None:
        self.period = finite_scalar(period, "period", low=0.0, strict=True)
        self.realtime = bool(realtime)

    @staticmethod
    def now() -> float:
        """Monotonic time (s)."""
        return time.perf_counter()

    def wait(self, start: float) -> bool:
        """Sleep until `start` + period (realtime); True if that deadline had already passed."""
        deadline = start + self.period
        remaining = deadline - time.perf_counter()
        if self.realtime and remaining > 0:
            time.sleep(remaining)
        return remaining < 0


class SimRobot(Robot):
    """The PyBullet UR3 of a :class:`~sonobot.sim.world.World` as a :class:`Robot`.

    Velocity commands are executed by the simulator's own chain
    (:class:`~sonobot.sim.arm.ArmController` in position mode: analytic IK, inverse dynamics
    and joint PD, with its force limit and workspace box as the arm's own protection); the
    commanded velocity is ramped at the commanded acceleration, as a UR's ``speedL``. The
    physics advances one period per :meth:`end_cycle` (``physics_hz`` must be a whole
    multiple of the control rate). The world is borrowed, not owned: its owner closes it.

    Args:
        world: the simulated scene (reset it first; its probe pose is the start pose).
        rate_hz: control rate (Hz); ``world.config.physics_hz / rate_hz`` must be whole.
        realtime: sleep out each period (True), or run as fast as the simulator computes.
        force_sensor: an external :class:`ForceSensor` to read instead of the simulated F/T sensor.
        arm_force_limit: the arm's own force limit (N; a UR's built-in limit, far above
            sonobot's 20 N): above it the simulated arm retracts by itself.
    """

    def __init__(self, world, rate_hz: float = 125.0, *, realtime: bool = False, force_sensor: ForceSensor | None = None,
                 arm_force_limit: float = 150.0) -> None:
        from sonobot.control.safety import SafetyConfig
        from sonobot.sim.arm import ArmController, ControllerConfig

        rate_hz = finite_scalar(rate_hz, "rate_hz", low=0.0, strict=True)
        self.world = world
        self.period = 1.0 / rate_hz
        # the arm's own acceleration limit is a backstop above any ramp commanded here
        self.arm = ArmController(world, ControllerConfig(action_mode="position", agent_hz=rate_hz, max_acceleration=4.0, max_step=0.05,
                                                                safety=SafetyConfig(force_limit=arm_force_limit)))
        self._pacer = Pacer(self.period, realtime)
        self.external_sensor = force_sensor
        self._offset = np.zeros(6)
        self._velocity = np.zeros(3)
        self._target = np.zeros(3)
        self._acceleration = 1.0
        self.cycles = 0
        """Control cycles run (physics advanced) so far."""
        self.last_report = None
        """The :class:`~sonobot.sim.arm.StepReport` of the last cycle (the arm's own safety event, peak force)."""
        self.halted = False
        """Whether a stop latched (protective stop): commands are then ignored."""

    def _raw(self) -> tuple[np.ndarray, np.ndarray]:
        if self.external_sensor is not None:
            return self.external_sensor.read()
        force, torque = self.world.read_wrench()
        return force, torque

    def zero_force_sensor(self) -> None:
        if self.external_sensor is not None:
            self.external_sensor.zero()
            return
        f, t = self.world.read_wrench()
        self._offset = np.concatenate([f, t])

    def read(self) -> RobotState:
        force, torque = self._raw()
        if self.external_sensor is None:
            force, torque = force - self._offset[:3], torque - self._offset[3:]
        position, rotation = self.tcp_pose()
        return RobotState(self.world.t, force, torque, position, rotation)

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The TCP (probe-face centre) position (m) and rotation vector (rad, tool z into the tissue), world frame."""
        position, R_face = self.world.probe_pose()
        return position, rotation_vector(R_face * _FLIP_YZ)

    def clock(self) -> float:
        return self._pacer.now()

    def start_cycle(self) -> float:
        return self._pacer.now()

    def advance(self) -> None:
        """One control period of physics under the current command (no pacing)."""
        step = self._acceleration * self.period
        dv, _ = clamp_norm(self._target - self._velocity, step)
        self._velocity = self._velocity + dv
        if self.halted:
            self._velocity[:] = 0.0
        self.last_report = self.arm.apply(self._velocity * self.period)
        self.cycles += 1

    def end_cycle(self, start: float) -> bool:
        self.advance()
        return self._pacer.wait(start)

    def command_velocity(self, velocity: np.ndarray, acceleration: float) -> None:
        v = np.array(velocity, dtype=float)
        if v.shape != (3,) or not np.isfinite(v).all():
            finite_array(velocity, "velocity", (3,))  # raises, naming the problem
        a = float(acceleration)
        if not (math.isfinite(a) and a > 0):
            raise ValueError(f"acceleration must be a finite value > 0 m/s², got {acceleration!r}")
        if not self.halted:
            self._target, self._acceleration = v, a

    def stop(self, deceleration: float = 10.0) -> None:
        """Decelerate to rest at `deceleration` (m/s²)."""
        self._target = np.zeros(3)
        self._acceleration = finite_scalar(deceleration, "deceleration", low=0.0, strict=True)

    def protective_stop(self) -> None:
        self.halted = True
        self._target = np.zeros(3)
        self._velocity = np.zeros(3)

    @property
    def velocity(self) -> np.ndarray:
        """The TCP velocity (m/s, world frame) being executed (after the ramp), a copy."""
        return self._velocity.copy()

    def close(self) -> None:
        self.stop()

    @staticmethod
    def physics_hz_for(rate_hz: float) -> int:
        """The smallest physics rate (Hz, >= 240, the simulator's floor) that is a whole multiple of `rate_hz`."""
        n = max(1, math.ceil(240.0 / rate_hz - 1e-9))
        hz = rate_hz * n
        if abs(hz - round(hz)) > 1e-6:
            raise ValueError(f"rate_hz={rate_hz} has no whole-number physics rate (use e.g. 120, 125, 250 or 500 Hz)")
        return int(round(hz))
