"""The real-robot control loop: one episode of a policy on a :class:`~sonobot.real.robot.Robot`.

Per control cycle (``LoopConfig.rate_hz``): read the robot; the safety layer
(:mod:`sonobot.control.safety`: a non-finite reading, a force over the limit or the TCP
out of the workspace box triggers a protective stop and ends the episode); every
``cycles_per_action`` cycles an agent step (camera and US frames, the US similarity,
the policy's action, refused if non-finite: the arm is stopped, never moved by it); the
F2D or D2F velocity law (:mod:`sonobot.real.control`) bounded by :func:`safe_velocity`;
the command; the end of the period. Everything is recorded
(:class:`~sonobot.real.recording.Recorder`), and the recording is closed whatever ends the
episode. Errors do not propagate: :func:`run_episode` returns an :class:`EpisodeResult`
whose ``error`` says what stopped the arm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol

import numpy as np

from sonobot.control.safety import SafetyMonitor, validate_action
from sonobot.real.control import LAWS, LoopConfig, safe_velocity
from sonobot.real.robot import Robot, RobotError, RobotState, check_state


FLUSH_EVERY_S = 5.0
"""The recording is written to disk every this many seconds (s) of agent steps (a write takes
5-20 ms on a busy machine, so each one makes a late cycle) and whenever the episode ends."""


class SafetyStop(RobotError):
    """sonobot's safety layer protective-stopped the arm (force limit, workspace, bad reading)."""


class FrameMissing(RuntimeError):
    """A camera or US frame did not arrive (more than the allowed number of agent steps in a row)."""


@dataclass(frozen=True)
class Observation:
    """What the policy sees at an agent step."""

    time: float
    """Robot clock (s)."""
    camera: np.ndarray | None
    """Camera frame, uint8 RGB (H, W, 3), or None without a camera."""
    us: np.ndarray | None
    """US frame, uint8 gray (rows, cols), or None without a US source."""
    similarity: float
    """US frame's MI relative to the template (:meth:`TemplateMatcher.relative`), NaN without one."""
    force: np.ndarray
    """Measured contact force (N, world frame, probe on environment)."""
    position: np.ndarray
    """TCP position (m, world frame)."""


class Policy(Protocol):
    """Chooses the action (desired force N, or displacement increment m; world frame) at each agent step."""

    def reset(self) -> None:
        """Start of an episode."""

    def act(self, obs: Observation) -> np.ndarray:
        """The action for `obs`, shape (3,)."""


class PressPolicy:
    """Approach straight down and hold a normal force: F2D commands the desired force
    (0, 0, -force) directly; D2F steps down by a proportional increment
    ``gain * (force - measured normal force)`` (m per agent step) within ``max_step``."""

    def __init__(self, force: float = 12.0, action_mode: str = "force", max_step: float = 0.0024, gain: float = 1e-4) -> None:
        if not (0.0 < force <= 19.0):
            raise ValueError(f"press force must be in (0, 19] N (under the 20 N limit), got {force!r}")
        self.force, self.mode, self.max_step, self.gain = float(force), action_mode, float(max_step), float(gain)

    def reset(self) -> None:
        """No state."""

    def act(self, obs: Observation) -> np.ndarray:
        if self.mode == "force":
            return np.array([0.0, 0.0, -self.force])
        normal = max(0.0, -float(obs.force[2]))
        return np.array([0.0, 0.0, -float(np.clip(self.gain * (self.force - normal), -self.max_step, self.max_step))])


@dataclass
class EpisodeResult:
    """How an episode went."""

    status: str
    """"completed" or "error"."""
    error: str
    """What ended it ("" if completed), e.g. the protective stop's reason."""
    error_type: str
    """The error's class name ("SafetyStop", "ConnectionLost", ...; "" if completed)."""
    cycles: int
    """Control cycles run."""
    late_cycles: int
    """Cycles that overran their period."""
    wall_s: float
    """Loop clock time (s) from the first cycle to the last."""
    times: np.ndarray = field(repr=False)
    """Robot clock (s) per cycle."""
    forces: np.ndarray = field(repr=False)
    """Measured force (N, world frame) per cycle, shape (cycles, 3)."""
    recording: Path | None = None
    """The episode's recording, if one was written."""

    @property
    def loop_hz(self) -> float:
        """Cycles per second of loop clock."""
        return self.cycles / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def late_fraction(self) -> float:
        """Share of late cycles."""
        return self.late_cycles / self.cycles if self.cycles else 0.0


def set_realtime_priority(priority: int | None) -> None:
    """Run this process under SCHED_FIFO at `priority` (1-99), as ur_rtde's ``rt_priority``
    does for its threads: the control loop then wakes on time on a busy machine (it sleeps
    most of each period, so it does not starve others). None: leave the scheduling alone.

    Raises:
        ValueError: if `priority` is out of range or the OS refuses (needs root or CAP_SYS_NICE).
    """
    if priority is None:
        return
    import os

    if not (isinstance(priority, int) and 1 <= priority <= 99):
        raise ValueError(f"real-time priority must be an integer in [1, 99], got {priority!r}")
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError, AttributeError) as exc:
        raise ValueError(f"real-time priority {priority} refused by the OS ({exc}); run without it or with CAP_SYS_NICE") from None


class Session:
    """One episode on a robot, an agent step at a time: :meth:`begin`, then :meth:`observe` /
    :meth:`apply` per agent step, then :meth:`end` (see the module docstring for a cycle).

    :meth:`observe` opens the agent step's first cycle (read, safety layer) and takes the
    frames; :meth:`apply` commands the action on it and runs the step's other cycles. Both
    raise :class:`~sonobot.real.robot.RobotError` (the arm stopped), :class:`FrameMissing`
    or ValueError (a non-finite action: refused, the arm stopped); :meth:`end` then closes
    the recording with the error. A source that misses a frame gives its last one again,
    for at most `max_missing_frames` agent steps in a row. `seconds` of robot time since
    :meth:`begin`, or `until(state)`, checked every cycle, end the episode (:attr:`done`)
    before that cycle is commanded; :meth:`observe` then returns None.
    """

    def __init__(self, robot: Robot, config: LoopConfig, *, camera=None, us=None, matcher=None, recorder=None,
                 max_missing_frames: int = 0, seconds: float | None = None, until: Callable[[RobotState], bool] | None = None) -> None:
        if abs(robot.period - config.period) > 1e-12:
            raise ValueError(f"the robot runs at {1 / robot.period:g} Hz, the loop config at {config.rate_hz:g} Hz")
        self.robot, self.config = robot, config
        self.camera, self.us, self.matcher, self.recorder = camera, us, matcher, recorder
        self.max_missing_frames, self.seconds, self.until = int(max_missing_frames), seconds, until
        self.law = LAWS[config.action_mode](config)
        self.safety = SafetyMonitor(config.safety)
        self._flush_every = max(1, int(round(config.agent_hz * FLUSH_EVERY_S)))
        self._times: list[float] = []
        self._forces: list[np.ndarray] = []
        self._missing = {"camera": 0, "us": 0}
        self._last_frame: dict[str, np.ndarray | None] = {"camera": None, "us": None}
        self.cycles = self.late = self.steps = 0
        self.done = False
        self.t0 = 0.0
        self._clock0 = self._clock1 = robot.clock()
        self._open: tuple[float, RobotState] | None = None

    def begin(self, zero_sensor: bool = True) -> None:
        """Ready the robot (:meth:`Robot.prepare`), zero the force reading (probe in free space), start the clocks."""
        self.robot.prepare()
        if zero_sensor:
            self.robot.zero_force_sensor()
        self.t0 = self.robot.read().time
        self._clock0 = self._clock1 = self.robot.clock()
        self.law.reset(self._checked(self.robot.read()).force)

    def _checked(self, state: RobotState) -> RobotState:
        """The state if the safety layer lets it pass; else protective stop and SafetyStop."""
        try:
            check_state(state)
        except ValueError as exc:
            self.robot.protective_stop()
            raise SafetyStop(f"{exc}: protective stop triggered") from None
        event = self.safety.check(state.force, state.position, validate=False)
        if event is not None:
            self.robot.protective_stop()
            raise SafetyStop(f"safety layer: {event.message}; protective stop triggered")
        return state

    def _open_cycle(self) -> RobotState:
        start = self.robot.start_cycle()
        state = self._checked(self.robot.read())
        self._open = (start, state)
        if (self.seconds is not None and state.time - self.t0 >= self.seconds - 1e-9) or (self.until is not None and self.until(state)):
            self.done = True
        return state

    def _frame(self, kind: str, source, t: float) -> np.ndarray | None:
        if source is None:
            return None
        frame = source.read()
        if frame is None:
            self._missing[kind] += 1
            if self._missing[kind] > self.max_missing_frames:
                self.robot.stop()
                raise FrameMissing(f"{kind} frame missing from {source.description} for {self._missing[kind]} agent "
                                   f"step(s) in a row (allowed {self.max_missing_frames}); arm stopped")
            return self._last_frame[kind]
        self._missing[kind] = 0
        self._last_frame[kind] = frame
        if self.recorder is not None:
            self.recorder.frame(kind, t, frame)
        return frame

    def observe(self) -> Observation | None:
        """Open the agent step: read the robot (safety layer) and take the camera and US frames;
        None if the episode is done."""
        state = self._open_cycle()
        if self.done:
            return None
        camera = self._frame("camera", self.camera, state.time)
        us = self._frame("us", self.us, state.time)
        similarity = float(self.matcher.relative(us)) if self.matcher is not None and us is not None else float("nan")
        return Observation(state.time, camera, us, similarity, state.force, state.position)

    def apply(self, action: np.ndarray, similarity: float = float("nan")) -> None:
        """Command `action` (N or m, world frame; refused with ValueError and the arm stopped
        if non-finite) over the agent step's cycles; `similarity` is recorded with it."""
        if self._open is None:
            raise RuntimeError("Session.apply: call observe() first")
        bound = self.config.action_bound
        try:
            a = validate_action(action, -bound, bound)
        except ValueError:
            self.robot.stop()
            raise
        if self.recorder is not None:
            self.recorder.step(t=self._open[1].time, cycle=self.cycles, action=a, similarity=similarity)
            self.steps += 1
            if self.steps % self._flush_every == 0:
                self.recorder.flush()
        for k in range(self.config.cycles_per_action):
            if k:
                self._open_cycle()
            if self.done:
                return
            self._command(a)

    def _command(self, action: np.ndarray) -> None:
        start, state = self._open
        self._open = None
        v = safe_velocity(self.law.velocity(action, state.force), state.position, self.config.period, self.config.safety)
        self.robot.command_velocity(v, self.config.acceleration)
        was_late = self.robot.end_cycle(start)
        self._clock1 = self.robot.clock()
        self.late += bool(was_late)
        self.cycles += 1
        self._times.append(state.time)
        self._forces.append(state.force)
        if self.recorder is not None:
            self.recorder.cycle(t=state.time, clock=start, force=state.force, torque=state.torque, position=state.position,
                                rotation=state.rotation, velocity=v, late=bool(was_late))

    def end(self, error: BaseException | None = None) -> EpisodeResult:
        """A normal stop if no `error`; close the recording with the outcome; the result."""
        status, message, kind = "completed", "", ""
        try:
            if error is None:
                self.robot.stop()
        except RobotError as exc:
            error = exc
        if error is not None:
            status, message, kind = "error", str(error), type(error).__name__
        if self.recorder is not None:
            self.recorder.close(status, f"{kind}: {message}" if message else "")
        return EpisodeResult(status, message, kind, self.cycles, self.late, self._clock1 - self._clock0, np.asarray(self._times),
                             np.asarray(self._forces).reshape(-1, 3), self.recorder.path if self.recorder is not None else None)


def run_episode(robot: Robot, config: LoopConfig, policy: Policy, *, seconds: float | None = None,
                until: Callable[[RobotState], bool] | None = None, camera=None, us=None, matcher=None,
                recorder=None, max_missing_frames: int = 0, zero_sensor: bool = True) -> EpisodeResult:
    """Run one :class:`Session` with `policy` until `seconds` of robot time have passed or
    `until(state)` is true (both checked every cycle); then a normal stop.

    Args:
        robot: connected, probe in free space at its start pose (the sensor is zeroed there).
        config: rates, action mode, laws, safety.
        policy: the agent.
        camera, us: :class:`~sonobot.real.capture.FrameSource` objects, or None.
        matcher: a :class:`~sonobot.ultrasound.TemplateMatcher` for the US similarity, or None.
        recorder: a :class:`~sonobot.real.recording.Recorder` (closed here), or None.
        max_missing_frames: agent steps in a row a source may miss a frame (its last frame is
            used again) before the episode ends with :class:`FrameMissing`.

    Errors do not propagate: the result's ``error`` says what stopped the arm.
    """
    if seconds is None and until is None:
        raise ValueError("run_episode needs seconds or until (an episode must end)")
    session = Session(robot, config, camera=camera, us=us, matcher=matcher, recorder=recorder,
                      max_missing_frames=max_missing_frames, seconds=seconds, until=until)
    policy.reset()
    try:
        session.begin(zero_sensor)
        while not session.done:
            obs = session.observe()
            if obs is not None:
                session.apply(policy.act(obs), obs.similarity)
    except (RobotError, FrameMissing, ValueError) as exc:
        return session.end(exc)
    return session.end()


def move_to(robot: Robot, target: np.ndarray, config: LoopConfig, speed: float = 0.02, tolerance: float = 0.001, timeout: float = 30.0) -> None:
    """Move the TCP in a straight line to `target` (m, world frame) at `speed` (m/s, within the
    safety speed limit) and stop there, under the safety layer (a force over the limit or the
    workspace box left: protective stop, SafetyStop). The start of an episode.

    Raises:
        ValueError: if the target is not a finite point inside the workspace box.
        RobotError: if the arm stops or does not arrive within `timeout` s of robot time.
    """
    from sonobot.control._validate import finite_array

    target = finite_array(target, "move_to target", (3,))
    s = config.safety
    if (target < np.asarray(s.workspace_low)).any() or (target > np.asarray(s.workspace_high)).any():
        raise ValueError(f"move_to target {target.tolist()} m is outside the workspace box {list(s.workspace_low)} .. {list(s.workspace_high)}")
    speed = min(float(speed), s.max_speed)
    session = Session(robot, config)
    t0 = robot.read().time
    while True:
        start = robot.start_cycle()
        state = session._checked(robot.read())
        d = target - state.position
        dist = float(np.linalg.norm(d))
        if dist < tolerance:
            break
        if state.time - t0 > timeout:
            robot.stop()
            raise RobotError(f"move_to: the TCP did not reach {target.tolist()} m within {timeout:g} s (still {dist * 1000:.1f} mm away)")
        robot.command_velocity(d / dist * min(speed, dist / robot.period / 4), config.acceleration)
        robot.end_cycle(start)
    robot.stop()
    robot.end_cycle(start)
