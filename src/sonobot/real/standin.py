"""A stand-in for ur_rtde's ``rtde_control`` / ``rtde_receive`` that drives the PyBullet arm.

No UR can be reached from CI, so :class:`~sonobot.real.ur.URRobot` is run against this:
:meth:`StandIn.modules` gives two module-like objects whose ``RTDEControlInterface`` and
``RTDEReceiveInterface`` have ur_rtde's method names, argument order, units and return
types (ur_rtde 1.6: ``speedL(xd, acceleration=0.25, time=0.0) -> bool``, ``servoL(pose,
speed, acceleration, time, lookahead_time, gain) -> bool``, ``speedStop(a=10.0)``,
``stopL(a=10.0, asynchronous=False)``, ``setWatchdog(min_frequency=10.0)``,
``kickWatchdog()``, ``triggerProtectiveStop()``, ``zeroFtSensor()``, ``initPeriod()`` /
``waitPeriod(t_start)``, ``isConnected()``, ``isProgramRunning()``, ``disconnect()``,
``reconnect()``; ``getActualTCPForce()``, ``getActualTCPPose()``, ``getActualTCPSpeed()``,
``getTimestamp()``, ``isProtectiveStopped()``, ``isEmergencyStopped()``,
``getSafetyMode()``, ``getRobotMode()``).

UR conventions it reproduces: poses ``[x, y, z, rx, ry, rz]`` (m, rotation vector in rad)
of the TCP in the base frame; ``getActualTCPForce`` is the wrench the environment applies
on the TCP (N, N·m, base frame), i.e. minus sonobot's probe-on-environment force (pressing
down reads +z); the default control rate of a CB3 (``frequency=-1`` gives 125 Hz).

The robot side is lock-stepped to the client: each ``waitPeriod`` runs one robot cycle
(one period of physics under the last command, :class:`~sonobot.real.robot.SimRobot`);
``realtime=True`` also sleeps out the period on the wall clock. Wall-clock lateness of the
client is measured by the client; only *injected* late cycles (:class:`StandInFaults`)
make the robot run cycles without a command, as a real arm would.

Failure modes (:class:`StandInFaults`, times on the robot clock):

* a dropped connection: every call then fails (commands return False, readings go stale,
  ``isConnected()`` is False) and the robot's watchdog stops the arm;
* a protective stop: the arm halts, ``isProtectiveStopped()`` is True, commands return False;
* late cycles: the client's cycle overruns by a given time; past the watchdog's period the
  arm is stopped and the program ends;
* a push on the wrist that presses the probe into the phantom (the force goes over the limit).

:attr:`StandIn.log` records what the robot side saw (cycle of each fault, of the first
measured force over the limit, of each stop), from which the stop latency is measured.
"""

from __future__ import annotations

import datetime
import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from sonobot.real.robot import Pacer, SimRobot

SAFETY_MODE_NORMAL = 1
SAFETY_MODE_PROTECTIVE_STOP = 3
ROBOT_MODE_RUNNING = 7
CB3_RATE_HZ = 125.0
"""ur_rtde's default control rate for a CB3 controller (``frequency=-1``)."""


@dataclass(frozen=True)
class StandInFaults:
    """Faults the stand-in injects (robot-clock times in s since the controller started)."""

    drop_connection_at: float | None = None
    """Robot time (s) at which the connection drops; None: never."""
    protective_stop_at: float | None = None
    """Robot time (s) at which the arm goes into a protective stop by itself; None: never."""
    late_cycles: tuple[int, ...] = ()
    """Client cycles (0-based, counted by ``waitPeriod``) whose work overruns the period by `late_by`."""
    late_by: float = 0.004
    """Overrun (s) of each late cycle; past the watchdog period the robot stops."""
    push_at: float | None = None
    """Robot time (s) at which a push on the wrist starts; None: never."""
    push_force: tuple[float, float, float] = (0.0, 0.0, -80.0)
    """Push (N, world frame) on the wrist, above the F/T sensor (down: presses the probe in)."""
    push_duration: float = 1.0
    """Duration (s) of the push."""

    def __post_init__(self) -> None:
        for name in ("drop_connection_at", "protective_stop_at", "push_at"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0):
                raise ValueError(f"StandInFaults.{name} must be None or a time >= 0 s, got {v!r}")
        if not (math.isfinite(self.late_by) and 0 <= self.late_by <= 10):
            raise ValueError(f"StandInFaults.late_by must be in [0, 10] s, got {self.late_by!r}")
        if not all(isinstance(c, int) and c >= 0 for c in self.late_cycles):
            raise ValueError(f"StandInFaults.late_cycles must be cycle indices >= 0, got {self.late_cycles!r}")
        if len(self.push_force) != 3 or not all(math.isfinite(f) and abs(f) <= 500 for f in self.push_force):
            raise ValueError(f"StandInFaults.push_force must be 3 finite values within ±500 N, got {self.push_force!r}")
        if not (math.isfinite(self.push_duration) and 0 < self.push_duration <= 60):
            raise ValueError(f"StandInFaults.push_duration must be in (0, 60] s, got {self.push_duration!r}")


@dataclass
class StandInLog:
    """What the robot side of the stand-in saw, by robot cycle (0-based)."""

    faults: dict[str, int] = field(default_factory=dict)
    """Fault name ("drop", "protective_stop", "push", "late") -> cycle of its first occurrence."""
    over_limit: int | None = None
    """First cycle during which the measured force magnitude exceeded `force_limit`."""
    stops: dict[str, int] = field(default_factory=dict)
    """Stop cause ("speedStop", "stopL", "servoStop", "protective_stop", "watchdog",
    "arm_protective_stop") -> cycle from which the arm was commanded to rest."""
    rest: int | None = None
    """First cycle after a stop at which the TCP's commanded velocity was zero."""

    def first_stop(self) -> int | None:
        """The earliest stop cycle, or None."""
        return min(self.stops.values()) if self.stops else None


class StandIn:
    """A simulated UR3 controller reached through fake ur_rtde modules.

    Args:
        world: the PyBullet world (reset, probe at its start pose); owned by the caller.
        hostname: the address the interfaces accept (any other is refused like an unreachable robot).
        faults: failures to inject.
        realtime: sleep out each period (True) or run as fast as the simulator computes.
        force_limit: force magnitude (N) above which :attr:`log` notes the first over-limit cycle.
        arm_force_limit: the arm's own force limit (N): above it the arm protective-stops by
            itself (a UR's built-in limit, well above sonobot's).
    """

    def __init__(self, world, *, hostname: str = "127.0.0.1", faults: StandInFaults | None = None, realtime: bool = False,
                 force_limit: float = 20.0, arm_force_limit: float = 150.0) -> None:
        self.world = world
        self.hostname = hostname
        self.faults = faults or StandInFaults()
        self.realtime = bool(realtime)
        self.force_limit = float(force_limit)
        self.arm_force_limit = float(arm_force_limit)
        self.log = StandInLog()
        self.robot: SimRobot | None = None
        self._virtual_time = 0.0
        self.connected = False
        self.program_running = False
        self.protective_stopped = False
        self._ft_offset = np.zeros(6)
        self._watchdog_hz: float | None = None
        self._last_kick = 0
        self._client_cycles = 0
        self._pushed = False
        self._deadline: float | None = None

    # ------------------------------------------------------------------ the modules
    def modules(self) -> tuple[SimpleNamespace, SimpleNamespace]:
        """(rtde_control, rtde_receive): module-like objects to hand to :class:`~sonobot.real.ur.URRobot`."""
        standin = self

        class RTDEControlInterface(_Control):
            def __init__(self, hostname: str, frequency: float = -1.0, flags: int = 1, ur_cap_port: int = 50002, rt_priority: int = 0):
                super().__init__(standin, hostname, frequency)

        class RTDEReceiveInterface(_Receive):
            def __init__(self, hostname: str, frequency: float = -1.0, variables: list | None = None, verbose: bool = False,
                         use_upper_range_registers: bool = False, rt_priority: int = 0):
                super().__init__(standin, hostname, frequency)

        control = SimpleNamespace(RTDEControlInterface=RTDEControlInterface, __name__="rtde_control (sonobot stand-in)", clock=self.clock)
        receive = SimpleNamespace(RTDEReceiveInterface=RTDEReceiveInterface, __name__="rtde_receive (sonobot stand-in)")
        return control, receive

    # ------------------------------------------------------------------ the robot side
    def clock(self) -> float:
        """The clock (s) of the cycle timing: the wall clock (realtime) or the virtual one."""
        return Pacer.now() if self.realtime else self._virtual_time

    def connect(self, hostname: str, frequency: float) -> None:
        """Accept a connection at `frequency` (Hz; -1: the CB3 default, 125 Hz)."""
        if hostname != self.hostname:
            raise RuntimeError(f"Could not connect to robot at {hostname}: no stand-in robot there (it listens on {self.hostname})")
        rate = CB3_RATE_HZ if frequency is None or frequency <= 0 else float(frequency)
        if self.robot is None:
            try:
                self.robot = SimRobot(self.world, rate, realtime=False, arm_force_limit=self.arm_force_limit)
            except ValueError as exc:  # physics_hz not a whole multiple of the rate
                raise RuntimeError(f"stand-in: cannot run at {rate} Hz: {exc}") from exc
        elif abs(1.0 / self.robot.period - rate) > 1e-9:
            raise RuntimeError(f"stand-in: already running at {1.0 / self.robot.period} Hz, asked for {rate} Hz")
        self.connected = True
        self.program_running = True

    @property
    def cycle(self) -> int:
        """Robot cycles run so far."""
        return self.robot.cycles if self.robot is not None else 0

    def _stop(self, cause: str, deceleration: float = 10.0) -> None:
        self.log.stops.setdefault(cause, self.cycle)
        self.robot.stop(deceleration)

    def robot_cycle(self) -> None:
        """One robot cycle: faults due by now, the watchdog, one period of physics."""
        f, robot = self.faults, self.robot
        t = self.world.t
        if f.drop_connection_at is not None and t >= f.drop_connection_at and "drop" not in self.log.faults:
            self.log.faults["drop"] = self.cycle
            self.connected = False
        if f.protective_stop_at is not None and t >= f.protective_stop_at and "protective_stop" not in self.log.faults:
            self.log.faults["protective_stop"] = self.cycle
            self._protective_stop("protective_stop")
        if f.push_at is not None and t >= f.push_at and not self._pushed:
            self._pushed = True
            self.log.faults["push"] = self.cycle
            self.world.push(np.asarray(f.push_force, dtype=float), f.push_duration)
        if self._watchdog_hz and self.program_running:
            # a cycle that starts a whole watchdog period after the last kick stops the arm
            if (self.cycle - self._last_kick) * robot.period >= 1.0 / self._watchdog_hz - 1e-9:
                self.program_running = False
                self._stop("watchdog")
        robot.advance()
        report = robot.last_report
        if report.max_force > self.force_limit and self.log.over_limit is None:
            self.log.over_limit = self.cycle - 1
        if report.max_force > self.arm_force_limit or report.safety_event == "force_limit":
            self._protective_stop("arm_protective_stop")
        if self.log.stops and self.log.rest is None and not robot.velocity.any():
            self.log.rest = self.cycle - 1

    def _protective_stop(self, cause: str) -> None:
        self.log.stops.setdefault(cause, self.cycle)
        self.protective_stopped = True
        self.program_running = False
        self.robot.protective_stop()

    def run_unattended(self, seconds: float) -> None:
        """Run the robot side on its own for `seconds` (s), as a real arm does after its
        client is gone (no commands, no kicks): the watchdog then stops it."""
        for _ in range(int(round(seconds / self.robot.period))):
            self.robot_cycle()

    def init_period(self) -> float:
        """The start of a client cycle (its clock time, s). An injected late cycle stalls
        here for a period plus `late_by`, and the robot runs the whole periods of the stall
        without a command (its watchdog sees no kick)."""
        t = self.clock()
        if self._client_cycles in self.faults.late_cycles:
            self.log.faults.setdefault("late", self.cycle)
            stall = self.robot.period + self.faults.late_by
            if self.realtime:
                time.sleep(stall)
            else:
                self._virtual_time += stall
            for _ in range(int(self.faults.late_by / self.robot.period + 1e-9)):
                self.robot_cycle()
        return t

    def wait_period(self, t_start: float) -> None:
        """The end of a client cycle: one robot cycle under its command, then the pacing."""
        self._client_cycles += 1
        self.robot_cycle()
        if self.realtime:  # the controller's clock ticks on a fixed schedule: a late wake-up does not shift it
            period = self.robot.period
            self._deadline = t_start + period if self._deadline is None else self._deadline + period
            if Pacer.now() > self._deadline + period:  # fell more than a cycle behind: resynchronise
                self._deadline = Pacer.now()
            Pacer(period, True).wait(self._deadline - period)
        else:
            self._virtual_time = max(self._virtual_time, t_start + self.robot.period)

    def kick(self) -> None:
        """Watchdog kick: commands arrived for the current cycle."""
        self._last_kick = self.cycle

    def tcp_pose(self) -> list[float]:
        """The TCP pose [x, y, z, rx, ry, rz] (m, rad), base frame."""
        position, rotation = self.robot.tcp_pose()
        return [*position.tolist(), *rotation.tolist()]

    def tcp_wrench(self) -> list[float]:
        """The wrench on the TCP from the environment (N, N·m, base frame), zeroed by zeroFtSensor."""
        force, torque = self.world.read_wrench()
        return (-np.concatenate([force, torque]) - self._ft_offset).tolist()


class _Interface:
    """What both fake interfaces share: the connection to the stand-in."""

    def __init__(self, standin: StandIn, hostname: str, frequency: float) -> None:
        standin.connect(hostname, frequency)
        self._s = standin
        self._open = True

    def _ok(self) -> bool:
        return self._open and self._s.connected

    def isConnected(self) -> bool:
        return self._ok()

    def disconnect(self) -> None:
        self._open = False

    def reconnect(self) -> bool:
        self._open = True
        return self._s.connected


class _Control(_Interface):
    """The fake ``rtde_control.RTDEControlInterface``."""

    def _can_move(self) -> bool:
        s = self._s
        return self._ok() and s.program_running and not s.protective_stopped

    def isProgramRunning(self) -> bool:
        return self._ok() and self._s.program_running

    def initPeriod(self) -> datetime.timedelta:
        return datetime.timedelta(seconds=self._s.init_period() if self._ok() else self._s.clock())

    def waitPeriod(self, t_start: datetime.timedelta) -> None:
        if not self._ok():  # nothing reaches the robot: it runs on (and its watchdog stops it) on its own
            return
        self._s.wait_period(t_start.total_seconds())

    def getStepTime(self) -> float:
        return self._s.robot.period

    def speedL(self, xd: list, acceleration: float = 0.25, time: float = 0.0) -> bool:
        if not self._can_move():
            return False
        xd = [float(v) for v in xd]
        if len(xd) != 6 or not all(math.isfinite(v) for v in xd):
            raise ValueError(f"speedL: xd must be 6 finite values [m/s, rad/s], got {xd!r}")
        self._s.robot.command_velocity(np.array(xd[:3]), acceleration)
        return True

    def servoL(self, pose: list, speed: float, acceleration: float, time: float, lookahead_time: float, gain: float) -> bool:
        if not self._can_move():
            return False
        target = np.asarray(pose, dtype=float)[:3]
        here = np.asarray(self._s.tcp_pose()[:3])
        horizon = max(float(time), self._s.robot.period)
        self._s.robot.command_velocity((target - here) / horizon, 10.0)
        return True

    def _stop(self, cause: str, a: float) -> bool:
        if not self._ok():
            return False
        self._s._stop(cause, a)
        return True

    def speedStop(self, a: float = 10.0) -> bool:
        return self._stop("speedStop", a)

    def servoStop(self, a: float = 10.0) -> bool:
        return self._stop("servoStop", a)

    def stopL(self, a: float = 10.0, asynchronous: bool = False) -> None:
        self._stop("stopL", a)

    def setWatchdog(self, min_frequency: float = 10.0) -> bool:
        if not self._ok():
            return False
        self._s._watchdog_hz = float(min_frequency)
        self._s.kick()
        return True

    def kickWatchdog(self) -> bool:
        if not self._ok():
            return False
        self._s.kick()
        return True

    def triggerProtectiveStop(self) -> bool:
        if not self._ok():
            return False
        self._s._protective_stop("protective_stop")
        return True

    def zeroFtSensor(self) -> bool:
        if not self._can_move():
            return False
        s = self._s
        s._ft_offset = np.zeros(6)
        s._ft_offset = np.asarray(s.tcp_wrench())
        return True

    def stopScript(self) -> None:
        self._s.program_running = False

    def reuploadScript(self) -> bool:
        s = self._s
        if not self._ok() or s.protective_stopped:
            return False
        s.program_running = True
        s.kick()
        return True


class _Receive(_Interface):
    """The fake ``rtde_receive.RTDEReceiveInterface``; after a drop it returns stale values."""

    def __init__(self, standin: StandIn, hostname: str, frequency: float) -> None:
        super().__init__(standin, hostname, frequency)
        self._pose = standin.tcp_pose()
        self._wrench = standin.tcp_wrench()
        self._t = standin.world.t

    def getActualTCPPose(self) -> list[float]:
        if self._ok():
            self._pose = self._s.tcp_pose()
        return list(self._pose)

    def getActualTCPForce(self) -> list[float]:
        if self._ok():
            self._wrench = self._s.tcp_wrench()
        return list(self._wrench)

    def getActualTCPSpeed(self) -> list[float]:
        v = self._s.robot.velocity if self._ok() else np.zeros(3)
        return [*v.tolist(), 0.0, 0.0, 0.0]

    def getTimestamp(self) -> float:
        if self._ok():
            self._t = self._s.world.t
        return self._t

    def isProtectiveStopped(self) -> bool:
        return self._s.protective_stopped

    def isEmergencyStopped(self) -> bool:
        return False

    def getSafetyMode(self) -> int:
        return SAFETY_MODE_PROTECTIVE_STOP if self._s.protective_stopped else SAFETY_MODE_NORMAL

    def getRobotMode(self) -> int:
        return ROBOT_MODE_RUNNING


def stand_in_world(rate_hz: float = CB3_RATE_HZ, *, phantom: str = "phantom1", start_z: float = 0.17, force_noise_std: float = 0.0,
                   force_bias: tuple[float, float, float] = (0.0, 0.0, 0.0), image_size: int = 128, seed: int = 0):
    """A world for the stand-in: the phantom centred under the probe at (0.30, 0) m (yaw 0),
    the probe face pointing down at height `start_z` (m, world frame) above the table, the
    physics at the smallest whole multiple of `rate_hz` >= 240 Hz, F/T noise
    `force_noise_std` (N per axis) drawn from `seed` and a constant `force_bias` (N, world
    frame; what ``zeroFtSensor`` removes), the scene camera at `image_size` pixels square.
    The caller closes it."""
    from sonobot.control.kinematics import flange_from_tool, ik_nearest
    from sonobot.sim.arm import FACE_ORIENTATION, T_FLANGE_FACE
    from sonobot.sim.world import HOME_Q, CameraConfig, SensorConfig, World, WorldConfig

    if not (0.05 <= start_z <= 0.30):
        raise ValueError(f"start_z must be in [0.05, 0.30] m above the table, got {start_z!r}")
    config = WorldConfig(phantom=phantom, physics_hz=SimRobot.physics_hz_for(rate_hz), sensor=SensorConfig(force_noise_std=force_noise_std, force_bias=force_bias),
                         camera=CameraConfig(width=image_size, height=image_size))
    world = World(config, seed=seed)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = FACE_ORIENTATION, (0.30, 0.0, start_z)
    q = ik_nearest(flange_from_tool(T, T_FLANGE_FACE), np.asarray(HOME_Q))
    world.reset(seed=seed, pose=(0.30, 0.0, 0.0), q=q)
    return world
