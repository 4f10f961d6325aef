"""F2D and D2F as Cartesian velocity laws for a velocity-commanded arm (pure numpy).

On the real arm the control chain below the agent is the UR's own (``speedL``), so the
paper's F2D law (Section II-C, Eq. 10) becomes a velocity law: each control cycle the
admittance filter (:class:`sonobot.control.admittance.Admittance`) advances on the force
error ``F_c - F_meas`` (the measured force low-pass filtered), and the change of its
position correction over the cycle, divided by the period, is the commanded TCP velocity.
D2F (the baseline) commands the agent's displacement increment spread over its agent
period. Below both, :func:`safe_velocity` bounds the speed and never commands a step out
of the workspace box. Forces: probe on environment (N, world frame); velocities m/s,
world frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from sonobot.control._validate import clamp_norm, finite_scalar
from sonobot.control.admittance import Admittance, AdmittanceParams
from sonobot.control.safety import SafetyConfig

ActionMode = Literal["force", "position"]
ACTION_MODES = ("force", "position")
REAL_DAMPING = (500.0, 500.0, 150.0)
"""B of Eq. 10 (N·s/m) per world axis on a velocity-commanded arm. Lateral 500 as in the
simulator (15 N gives the paper's 3 cm/s in free space). Normal 150, not the simulator's 60:
the arm's velocity now lags the command by a cycle and a ramp, and the contact loop's time
constant B/k_env (50 ms on 3 N/mm) must stay several cycles long at 125 Hz."""
REAL_MAX_SPEED = 0.027
"""Commanded speed limit (m/s): 10% under the paper's 3 cm/s, as in the simulator."""


@dataclass(frozen=True)
class LoopConfig:
    """The real-robot control loop: rates, action interface, control laws, safety."""

    rate_hz: float = 125.0
    """Control-loop rate (Hz) = the RTDE frequency (CB3 125, e-series up to 500)."""
    agent_hz: float = 12.5
    """Policy rate (Hz); rate_hz / agent_hz must be a whole number of cycles."""
    action_mode: ActionMode = "force"
    """"force" (F2D: action = desired contact force, N) or "position" (D2F: displacement increment, m)."""
    max_force: float = 15.0
    """Force-mode action bound (N) per axis (paper: ±15 N)."""
    max_step: float = 0.0024
    """Position-mode action bound (m) per axis per agent step (2.4 mm at 12.5 Hz = 3 cm/s)."""
    admittance: AdmittanceParams = field(default_factory=lambda: AdmittanceParams(damping=REAL_DAMPING, max_speed=REAL_MAX_SPEED))
    """Admittance law (Eq. 10) parameters and the commanded speed limit."""
    force_filter_hz: float = 30.0
    """Cut-off (Hz) of the first-order low-pass on the measured force fed to the admittance law."""
    acceleration: float = 1.0
    """TCP acceleration (m/s²) of the velocity commands (``speedL``)."""
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    """Force limit (20 N), speed limit, workspace box: a breach protective-stops the arm."""

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"LoopConfig.action_mode must be one of {ACTION_MODES}, got {self.action_mode!r}")
        for name, lo, hi in (("rate_hz", 1.0, 500.0), ("agent_hz", 0.1, 500.0), ("max_force", 0.1, 100.0), ("max_step", 1e-5, 0.05),
                             ("force_filter_hz", 0.1, 1000.0), ("acceleration", 0.01, 20.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"LoopConfig.{name} must be in [{lo}, {hi}], got {v!r}")
        self.cycles_per_action  # noqa: B018 (validates the ratio)

    @property
    def period(self) -> float:
        """Control period (s)."""
        return 1.0 / self.rate_hz

    @property
    def cycles_per_action(self) -> int:
        """Control cycles per agent step; refuses a ratio that is not whole."""
        n = self.rate_hz / self.agent_hz
        if abs(n - round(n)) > 1e-9 or round(n) < 1:
            raise ValueError(f"LoopConfig: agent_hz={self.agent_hz} does not divide rate_hz={self.rate_hz} "
                             "(the agent period must be a whole number of control cycles)")
        return int(round(n))

    @property
    def action_bound(self) -> float:
        """Per-axis bound of the action in its mode (N or m)."""
        return self.max_force if self.action_mode == "force" else self.max_step


class F2DVelocity:
    """F2D on a velocity-commanded arm: desired force in, TCP velocity out (Eq. 10).

    Example (free space: the "invisible hand" pulls the probe along the desired force):

        >>> law = F2DVelocity(LoopConfig())
        >>> law.reset(np.zeros(3))
        >>> v = law.velocity(np.array([0.0, 0.0, -12.0]), np.zeros(3))
        >>> bool(v[2] < 0.0), bool(np.linalg.norm(v) <= REAL_MAX_SPEED + 1e-12)
        (True, True)
    """

    def __init__(self, config: LoopConfig) -> None:
        self.config = config
        self.dt = config.period
        self.admittance = Admittance(config.admittance)
        self._alpha = 1.0 - math.exp(-2.0 * math.pi * config.force_filter_hz * self.dt)
        self.reset(np.zeros(3))

    def reset(self, force: np.ndarray) -> None:
        """Start from rest with the filter on the current measured force (N, world frame)."""
        self.admittance.reset()
        self.force_filtered = np.array(force, dtype=float)

    def velocity(self, desired: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """The TCP velocity (m/s, world frame) for one cycle: desired contact force F_c and
        measured force (N, world frame, probe on environment)."""
        self.force_filtered = self.force_filtered + self._alpha * (np.asarray(measured, dtype=float) - self.force_filtered)
        before = self.admittance.x
        after = self.admittance.advance(np.asarray(desired, dtype=float) - self.force_filtered, self.dt)
        return (after - before) / self.dt


class D2FVelocity:
    """D2F on a velocity-commanded arm: the agent's displacement increment (m, world frame)
    spread evenly over its agent period, as a TCP velocity (m/s) bounded by the speed limit."""

    def __init__(self, config: LoopConfig) -> None:
        self.config = config
        self._rate = config.agent_hz
        self._limit = config.admittance.max_speed

    def reset(self, force: np.ndarray) -> None:
        """No state (the signature matches :class:`F2DVelocity`)."""

    def velocity(self, increment: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """The TCP velocity (m/s) that covers `increment` (m) in one agent period."""
        return clamp_norm(np.asarray(increment, dtype=float) * self._rate, self._limit)[0]


LAWS = {"force": F2DVelocity, "position": D2FVelocity}
"""Action mode -> velocity law."""


def safe_velocity(velocity: np.ndarray, position: np.ndarray, dt: float, safety: SafetyConfig) -> np.ndarray:
    """The command the safety layer lets through: speed bounded by ``safety.max_speed``, and
    no component that would carry the TCP past a wall of the workspace box within `dt` s.

    Args:
        velocity: commanded TCP velocity (m/s, world frame), finite.
        position: measured TCP position (m, world frame).
        dt: control period (s).
        safety: the limits.
    """
    dt = finite_scalar(dt, "dt", low=0.0, strict=True)
    v, _ = clamp_norm(np.asarray(velocity, dtype=float), safety.max_speed)
    nxt = np.asarray(position, dtype=float) + v * dt
    low, high = np.asarray(safety.workspace_low), np.asarray(safety.workspace_high)
    out = ((nxt < low) & (v < 0)) | ((nxt > high) & (v > 0))
    if out.any():
        v = np.where(out, 0.0, v)
    return v
