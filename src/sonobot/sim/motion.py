"""Phantom motion: static, drifting/moved by hand, breathing, lifting platform.

A motion model produces, at every physics step, the phantom's offset from its resting
pose: (dx, dy, dz) in metres, world frame. All randomness comes from the generator
passed to :meth:`PhantomMotion.reset`, so the same seed gives the same trajectory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

MotionKind = Literal["static", "moving", "breathing", "lifting"]
MOTION_KINDS: tuple[str, ...] = ("static", "moving", "breathing", "lifting")
MOTION_VERSION = 2
"""Version of the "moving" model; raised whenever a seed's trajectory changes, so that cached
results of moving phantoms are not reused across it. 2 (session 24): after a shift by hand that
ended beyond `drift_radius`, version 1 moved the phantom back onto the boundary within one
physics step (a jump of 9 mm median, up to 32 mm, in 38% of 20-s episodes)."""


@dataclass(frozen=True)
class MotionConfig:
    """How the phantom moves during an episode."""

    kind: MotionKind = "static"
    """"static", "moving" (planar drift plus sudden shifts by hand), "breathing" (the
    surface rises and falls periodically), or "lifting" (a platform slowly up and down)."""
    drift_speed: float = 0.02
    """Largest planar drift speed (m/s) for "moving"."""
    drift_time_constant: float = 2.0
    """Correlation time (s) of the drift velocity (Ornstein-Uhlenbeck)."""
    drift_radius: float = 0.04
    """The drift does not carry the phantom beyond this distance (m) of its resting position: at
    the boundary an outward drift velocity is reflected. A shift by hand may end beyond it (a shift
    that would end beyond twice this distance is made the other way); the drift then brings the
    phantom back, never jumping."""
    shift_rate: float = 0.08
    """Mean number of sudden "moved by hand" shifts per second for "moving"."""
    shift_distance: tuple[float, float] = (0.015, 0.035)
    """Range (m) of one shift's length."""
    shift_duration: float = 0.6
    """Duration (s) of one shift (smooth cosine profile)."""
    breathing_amplitude: tuple[float, float] = (0.005, 0.015)
    """Range (m) of the breathing amplitude (peak deviation of the surface), drawn per episode."""
    breathing_period: tuple[float, float] = (3.0, 6.0)
    """Range (s) of the breathing period, drawn per episode."""
    lifting_amplitude: float = 0.02
    """Peak-to-peak travel (m) of the lifting platform."""
    lifting_period: float = 10.0
    """Period (s) of one up-and-down cycle of the lifting platform."""

    def __post_init__(self) -> None:
        if self.kind not in MOTION_KINDS:
            raise ValueError(f"MotionConfig.kind must be one of {MOTION_KINDS}, got {self.kind!r}")
        for name in ("drift_speed", "drift_radius", "shift_rate", "lifting_amplitude"):
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 <= v <= 1.0):
                raise ValueError(f"MotionConfig.{name} must be in [0, 1], got {v!r}")
        for name in ("drift_time_constant", "shift_duration", "lifting_period"):
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 < v <= 100.0):
                raise ValueError(f"MotionConfig.{name} must be in (0, 100] s, got {v!r}")
        for name in ("shift_distance", "breathing_amplitude", "breathing_period"):
            lo, hi = getattr(self, name)
            if not (0.0 <= lo <= hi <= 100.0):
                raise ValueError(f"MotionConfig.{name} must be a range (lo <= hi) of non-negative values, got {(lo, hi)!r}")


class PhantomMotion:
    """Stateful motion process; call :meth:`reset` then :meth:`step` every physics step."""

    def __init__(self, config: MotionConfig, dt: float) -> None:
        self.config = config
        self.dt = float(dt)
        self.reset(np.random.default_rng(0))

    def reset(self, rng: np.random.Generator, kind: str | None = None) -> None:
        """Start a new episode (draws the episode's parameters from `rng`)."""
        c = self.config
        self.kind = kind or c.kind
        if self.kind not in MOTION_KINDS:
            raise ValueError(f"motion must be one of {MOTION_KINDS}, got {self.kind!r}")
        self.rng = rng
        self.t = 0.0
        self.offset = np.zeros(3)
        self.velocity = np.zeros(3)
        self._shift: tuple[float, np.ndarray, np.ndarray] | None = None  # (start time, start offset, delta)
        self.amplitude = float(rng.uniform(*c.breathing_amplitude))
        self.period = float(rng.uniform(*c.breathing_period))
        self.phase = 0.0

    def state(self) -> dict:
        """A copy of the internal state (for save/restore)."""
        return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in vars(self).items() if k != "rng"} | {
            "rng_state": self.rng.bit_generator.state
        }

    def set_state(self, state: dict) -> None:
        """Restore a state from :meth:`state`."""
        state = dict(state)
        self.rng.bit_generator.state = state.pop("rng_state")
        for k, v in state.items():
            setattr(self, k, v.copy() if isinstance(v, np.ndarray) else v)

    def step(self) -> np.ndarray:
        """Advance one physics step; returns the offset (dx, dy, dz) in metres, world frame."""
        c, dt = self.config, self.dt
        self.t += dt
        if self.kind == "moving":
            # Ornstein-Uhlenbeck drift velocity, speed-capped, kept within drift_radius
            a = dt / c.drift_time_constant
            sigma = c.drift_speed * math.sqrt(2 * a)
            self.velocity[:2] += -a * self.velocity[:2] + sigma * self.rng.standard_normal(2)
            speed = float(np.linalg.norm(self.velocity[:2]))
            if speed > c.drift_speed:
                self.velocity[:2] *= c.drift_speed / speed
            nxt = self.offset[:2] + self.velocity[:2] * dt
            r = float(np.linalg.norm(nxt))
            if r > c.drift_radius:  # reflect off the boundary, without moving the phantom there
                n = nxt / r
                outward = float(np.dot(self.velocity[:2], n))
                if outward > 0.0:
                    self.velocity[:2] -= 2 * outward * n
                    nxt = self.offset[:2] + self.velocity[:2] * dt
            self.offset[:2] = nxt
            # sudden shifts "by hand"
            if self._shift is None and self.rng.random() < c.shift_rate * dt:
                ang = self.rng.uniform(0, 2 * math.pi)
                dist = self.rng.uniform(*c.shift_distance)
                delta = dist * np.array([math.cos(ang), math.sin(ang)])
                end = self.offset[:2] + delta
                if np.linalg.norm(end) > 2 * c.drift_radius:  # keep the phantom near its region
                    delta = -delta
                self._shift = (self.t, self.offset[:2].copy(), delta)
            if self._shift is not None:
                t0, start, delta = self._shift
                s = min((self.t - t0) / c.shift_duration, 1.0)
                self.offset[:2] = start + delta * 0.5 * (1 - math.cos(math.pi * s))
                if s >= 1.0:
                    self._shift = None
        elif self.kind == "breathing":
            self.offset[2] = self.amplitude * math.sin(2 * math.pi * self.t / self.period)
        elif self.kind == "lifting":
            self.offset[2] = c.lifting_amplitude * 0.5 * (1 - math.cos(2 * math.pi * self.t / c.lifting_period))
        return self.offset
