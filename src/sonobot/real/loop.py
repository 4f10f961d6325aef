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


def run_episode(robot: Robot, config: LoopConfig, policy: Policy, *, seconds: float | None = None,
                until: Callable[[RobotState], bool] | None = None, camera=None, us=None, matcher=None,
                recorder=None, max_missing_frames: int = 0, zero_sensor: bool = True) -> EpisodeResult:
    """Run one episode (see the module docstring) until `seconds` of robot time have passed
    or `until(state)` is true; then a normal stop.

    Args:
        robot: connected, probe in free space at its start pose (the sensor is zeroed there).
        config: rates, action mode, laws, safety.
        policy: the agent.
        camera, us: :class:`~sonobot.real.capture.FrameSource` objects, or None.
        matcher: a :class:`~sonobot.ultrasound.TemplateMatcher` for the US similarity, or None.
        recorder: a :class:`~sonobot.real.recording.Recorder` (closed here), or None.
        max_missing_frames: agent steps in a row a source may miss a frame (the last action
            is held) before the episode ends with :class:`FrameMissing`.
    """
    if seconds is None and until is None:
        raise ValueError("run_episode needs seconds or until (an episode must end)")
    if robot.period != config.period and abs(robot.period - config.period) > 1e-12:
        raise ValueError(f"the robot runs at {1 / robot.period:g} Hz, the loop config at {config.rate_hz:g} Hz")
    law = LAWS[config.action_mode](config)
    safety = SafetyMonitor(config.safety)
    bound = config.action_bound
    cpa, dt = config.cycles_per_action, config.period
    flush_every = max(1, int(round(config.agent_hz * FLUSH_EVERY_S)))
    action = np.zeros(3)
    times, forces = [], []
    n = late = steps = 0
    missing = {"camera": 0, "us": 0}
    status, error, error_type = "completed", "", ""
    clock0 = clock1 = robot.clock()
    policy.reset()
    try:
        if zero_sensor:
            robot.zero_force_sensor()
        t0 = robot.read().time
        clock0 = robot.clock()
        first = True
        while True:
            start = robot.start_cycle()
            state = robot.read()
            try:
                check_state(state)
            except ValueError as exc:
                robot.protective_stop()
                raise SafetyStop(f"{exc}: protective stop triggered") from None
            event = safety.check(state.force, state.position, validate=False)
            if event is not None:
                robot.protective_stop()
                raise SafetyStop(f"safety layer: {event.message}; protective stop triggered")
            if first:
                law.reset(state.force)
                first = False
            if (seconds is not None and state.time - t0 >= seconds - 1e-9) or (until is not None and until(state)):
                break
            if n % cpa == 0:
                frames = {}
                for kind, source in (("camera", camera), ("us", us)):
                    frame = source.read() if source is not None else None
                    if source is not None and frame is None:
                        missing[kind] += 1
                        if missing[kind] > max_missing_frames:
                            robot.stop()
                            raise FrameMissing(f"{kind} frame missing from {source.description} for {missing[kind]} agent "
                                               f"step(s) in a row (allowed {max_missing_frames}); arm stopped")
                    elif frame is not None:
                        missing[kind] = 0
                        if recorder is not None:
                            recorder.frame(kind, state.time, frame)
                    frames[kind] = frame
                similarity = float(matcher.relative(frames["us"])) if matcher is not None and frames["us"] is not None else float("nan")
                if all(frames[k] is not None or s is None for k, s in (("camera", camera), ("us", us))):
                    obs = Observation(state.time, frames["camera"], frames["us"], similarity, state.force, state.position)
                    try:
                        action = validate_action(policy.act(obs), -bound, bound)
                    except ValueError:
                        robot.stop()
                        raise
                if recorder is not None:
                    recorder.step(t=state.time, cycle=n, action=action, similarity=similarity)
                    steps += 1
                    if steps % flush_every == 0:
                        recorder.flush()
            v = safe_velocity(law.velocity(action, state.force), state.position, dt, config.safety)
            robot.command_velocity(v, config.acceleration)
            was_late = robot.end_cycle(start)
            clock1 = robot.clock()
            late += bool(was_late)
            n += 1
            times.append(state.time)
            forces.append(state.force)
            if recorder is not None:
                recorder.cycle(t=state.time, clock=start, force=state.force, torque=state.torque, position=state.position,
                               rotation=state.rotation, velocity=v, late=bool(was_late))
        robot.stop()
    except (RobotError, FrameMissing, ValueError) as exc:
        status, error, error_type = "error", str(exc), type(exc).__name__
    finally:
        if recorder is not None:
            recorder.close(status, f"{error_type}: {error}" if error else "")
    return EpisodeResult(status, error, error_type, n, late, clock1 - clock0, np.asarray(times), np.asarray(forces).reshape(-1, 3),
                         recorder.path if recorder is not None else None)
