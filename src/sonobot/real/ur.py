"""A Universal Robots arm over ur_rtde (``RTDEControlInterface`` / ``RTDEReceiveInterface``).

:class:`URRobot` implements :class:`~sonobot.real.robot.Robot` with ``speedL`` velocity
commands paced by ``initPeriod`` / ``waitPeriod`` at the RTDE frequency (CB3 125 Hz,
e-series up to 500 Hz), the controller's watchdog on (``setWatchdog``, kicked every cycle),
the TCP wrench from ``getActualTCPForce`` (zeroed with ``zeroFtSensor``) or from an
external :class:`~sonobot.real.robot.ForceSensor`, and ``triggerProtectiveStop`` /
``speedStop`` for stops. The UR's own force, speed and joint limits (its safety
configuration on the pendant) stay on underneath.

Conventions: UR poses are ``[x, y, z, rx, ry, rz]`` (m, rotation vector) of the TCP in the
base frame; ``getActualTCPForce`` is the wrench the environment applies on the TCP (base
frame), so sonobot's probe-on-environment force is its negative. Set the TCP to the
probe-face centre (on the pendant, or with :attr:`URConfig.tcp`).

``ur-rtde`` is an optional dependency (``pip install sonobot[real]``); tests pass the
stand-in's modules (:mod:`sonobot.real.standin`) instead.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from sonobot.control._validate import finite_array, finite_scalar
from sonobot.real import require
from sonobot.real.robot import ConnectionLost, ForceSensor, ProtectiveStop, Robot, RobotError, RobotState


@dataclass(frozen=True)
class URConfig:
    """How to reach and run a UR over RTDE."""

    robot_ip: str
    """The controller's address (IP or host name)."""
    rate_hz: float = 125.0
    """RTDE frequency = control-loop rate (Hz): at most 125 on a CB3, 500 on an e-series."""
    watchdog_hz: float | None = None
    """Watchdog frequency (Hz, ``setWatchdog``): the arm stops if a whole 1/watchdog_hz s
    passes without a command. None: the loop rate (any missed cycle stops the arm)."""
    stop_deceleration: float = 10.0
    """Deceleration (m/s²) of ``speedStop`` on a normal stop."""
    tcp: tuple[float, float, float, float, float, float] | None = None
    """TCP offset from the flange ``[x, y, z, rx, ry, rz]`` (m, rad) sent with ``setTcp``;
    None: keep the TCP set on the pendant (it must be the probe-face centre)."""

    def __post_init__(self) -> None:
        if not isinstance(self.robot_ip, str) or not self.robot_ip.strip():
            raise ValueError(f"URConfig.robot_ip must be a non-empty address, got {self.robot_ip!r}")
        rate = finite_scalar(self.rate_hz, "URConfig.rate_hz", low=0.0, strict=True)
        if rate > 500.0:
            raise ValueError(f"URConfig.rate_hz must be at most 500 Hz (e-series RTDE), got {rate}")
        if self.watchdog_hz is not None:
            finite_scalar(self.watchdog_hz, "URConfig.watchdog_hz", low=0.0, strict=True)
        finite_scalar(self.stop_deceleration, "URConfig.stop_deceleration", low=0.0, strict=True)
        if self.tcp is not None:
            finite_array(self.tcp, "URConfig.tcp", (6,))


class URRobot(Robot):
    """A UR as a :class:`~sonobot.real.robot.Robot`.

    Args:
        config: address, rate, watchdog.
        modules: ``(rtde_control, rtde_receive)`` to use; None imports ur_rtde's (the
            stand-in's come from :meth:`sonobot.real.standin.StandIn.modules`).
        force_sensor: an external sensor to read instead of the UR's built-in one (a CB3
            UR3 has none); its readings must be in the base frame, probe on environment.

    Raises:
        ConnectionLost: if the robot cannot be reached.
        ImportError: if ur_rtde is needed and not installed (``pip install sonobot[real]``).
    """

    def __init__(self, config: URConfig, modules: tuple | None = None, force_sensor: ForceSensor | None = None) -> None:
        if modules is None:
            modules = (require("rtde_control", "the UR backend"), require("rtde_receive", "the UR backend"))
        control, receive = modules
        self.config = config
        self.period = 1.0 / config.rate_hz
        self.force_sensor = force_sensor
        self._clock = getattr(control, "clock", time.perf_counter)
        self._closed = False
        self._token = None
        try:
            self.control = control.RTDEControlInterface(config.robot_ip, config.rate_hz)
            self.receive = receive.RTDEReceiveInterface(config.robot_ip, config.rate_hz)
        except RuntimeError as exc:
            raise ConnectionLost(f"could not connect to the UR at {config.robot_ip}: {exc}") from exc
        if config.tcp is not None and not self.control.setTcp(list(config.tcp)):
            self._failure("setTcp")
        watchdog = config.watchdog_hz if config.watchdog_hz is not None else config.rate_hz
        if not self.control.setWatchdog(watchdog):
            self._failure("setWatchdog")

    def _failure(self, what: str) -> None:
        """Raise the error that explains why `what` failed."""
        ip = self.config.robot_ip
        if not (self.control.isConnected() and self.receive.isConnected()):
            raise ConnectionLost(f"{what}: the connection to the UR at {ip} dropped (the robot's watchdog stops the arm)")
        if self.receive.isProtectiveStopped():
            raise ProtectiveStop(f"{what}: the UR at {ip} is in a protective stop (release it on the pendant)")
        if not self.control.isProgramRunning():
            raise RobotError(f"{what}: the control script on the UR at {ip} stopped (the watchdog fired: "
                             f"a cycle overran 1/{self.config.watchdog_hz or self.config.rate_hz:g} s)")
        raise RobotError(f"{what} was refused by the UR at {ip}")

    def prepare(self) -> None:
        """Between episodes the client is idle (a PPO update) and the watchdog stops the control
        script; with the arm at rest, connected and not protective-stopped, upload it again
        (``reuploadScript``) and set the watchdog."""
        c, r = self.control, self.receive
        if not (c.isConnected() and r.isConnected()) or r.isProtectiveStopped() or c.isProgramRunning():
            return
        if not c.reuploadScript() or not c.setWatchdog(self.config.watchdog_hz or self.config.rate_hz):
            self._failure("reuploadScript")

    def zero_force_sensor(self) -> None:
        if self.force_sensor is not None:
            self.force_sensor.zero()
        elif not self.control.zeroFtSensor():
            self._failure("zeroFtSensor")

    def read(self) -> RobotState:
        r = self.receive
        if not r.isConnected():
            self._failure("read")
        if r.isProtectiveStopped():
            self._failure("read")
        if self.force_sensor is not None:
            force, torque = self.force_sensor.read()
        else:
            wrench = np.asarray(r.getActualTCPForce(), dtype=float)
            force, torque = -wrench[:3], -wrench[3:]  # the environment on the TCP -> the probe on the environment
        pose = np.asarray(r.getActualTCPPose(), dtype=float)
        return RobotState(float(r.getTimestamp()), np.asarray(force, dtype=float), np.asarray(torque, dtype=float), pose[:3], pose[3:])

    def clock(self) -> float:
        return self._clock()

    def start_cycle(self) -> float:
        start = self._clock()
        self._token = self.control.initPeriod()
        return start

    def end_cycle(self, start: float) -> bool:
        late = self._clock() - start > self.period
        self.control.waitPeriod(self._token)
        return late

    def command_velocity(self, velocity: np.ndarray, acceleration: float) -> None:
        xd = [float(v) for v in velocity] + [0.0, 0.0, 0.0]
        if len(xd) != 6 or not all(map(math.isfinite, xd)):
            raise ValueError(f"velocity must be 3 finite values (m/s), got {velocity!r}; nothing sent")
        a = float(acceleration)
        if not (math.isfinite(a) and a > 0):
            raise ValueError(f"acceleration must be a finite value > 0 m/s², got {acceleration!r}; nothing sent")
        if not self.control.speedL(xd, a, self.period):
            self._failure("speedL")
        if not self.control.kickWatchdog():
            self._failure("kickWatchdog")

    def stop(self) -> None:
        if not self.control.speedStop(self.config.stop_deceleration):
            self._failure("speedStop")
        self.control.kickWatchdog()  # the stop is this cycle's command

    def protective_stop(self) -> None:
        if not self.control.triggerProtectiveStop():
            self.control.speedStop(self.config.stop_deceleration)  # best effort; the watchdog is the backstop

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if self.control.isConnected():
                self.control.speedStop(self.config.stop_deceleration)
        finally:
            self.control.disconnect()
            self.receive.disconnect()

