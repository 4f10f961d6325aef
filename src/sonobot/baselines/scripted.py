"""A privileged scripted controller: it reads the true target position (no learning).

It drives the same F2D action interface as the agent (a desired contact force, N, world
frame), so it proves that the task and its success criterion are reachable and bounds
what a learned policy can do. Phases: fly in a straight line to the surface point above
the target (the invisible hand: force = B · velocity), then, from ``press_distance`` before the
surface on, press with a constant normal force while servoing laterally onto the target.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ScriptedConfig:
    """Gains and set-points of the privileged controller."""

    press_force: float = 12.0
    """Normal force (N) to hold on the tissue (paper: ~12 N)."""
    approach_speed: float = 0.027
    """Speed (m/s) of the straight-line approach (the commanded speed limit)."""
    approach_gain: float = 2.0
    """1/s: the approach slows down as speed = gain · distance within the last centimetres."""
    aim_below: float = 0.003
    """The approach aims this far (m) below the surface point, so it ends in contact."""
    admittance_damping: tuple[float, float, float] = (500.0, 500.0, 60.0)
    """B (N·s/m) of the F2D controller: force = B · desired velocity in free space."""
    press_distance: float = 0.02
    """Within this distance (m) of the aim point the controller already commands the contact
    action (press force down, lateral servo) before touching: in free space the press force
    only drives the probe down at the speed limit (the admittance saturates), and the
    command no longer jumps at first contact. Learners that imitate it from images, which
    cannot resolve the last millimetres above the surface, then press instead of hovering
    (measured: 9 of 12 DAgger failures hovered 0.5-4 mm above the target with the jump)."""
    lateral_gain: float = 1500.0
    """N per metre of lateral error in contact: the command that slides the probe onto the target."""
    max_force: float = 15.0
    """Per-axis bound (N) of the commands (the action space)."""


class PrivilegedController:
    """``act(info) -> action``: F2D commands from the env's info (true target position)."""

    def __init__(self, env=None, config: ScriptedConfig | None = None, noise_std: float = 0.0, rng: np.random.Generator | None = None) -> None:
        self.config = config or ScriptedConfig()
        self.noise_std = float(noise_std)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        if env is not None and getattr(getattr(env, "cfg", None), "action_mode", "force") != "force":
            raise ValueError("PrivilegedController drives the F2D interface: the env's action_mode must be 'force'")

    def act(self, info: dict) -> np.ndarray:
        """The desired contact force (N, world frame) for the state described by `info`."""
        c = self.config
        probe = np.asarray(info["probe_position"], dtype=float)
        target = np.asarray(info["target_position"], dtype=float)
        force = np.asarray(info["contact_force"], dtype=float)
        e = target - probe
        a = np.zeros(3)
        if info.get("in_contact") or float(np.linalg.norm(e + np.array([0.0, 0.0, -c.aim_below]))) < c.press_distance:
            # on the surface: hold the normal force, servo laterally against the measured
            # lateral force (friction, slope of the surface) so the probe goes where it is told
            a[:2] = force[:2] + c.lateral_gain * e[:2]
            a[2] = -c.press_force
        else:
            e = e + np.array([0.0, 0.0, -c.aim_below])
            dist = float(np.linalg.norm(e))
            speed = min(c.approach_speed, c.approach_gain * dist)
            a = np.asarray(c.admittance_damping) * (e / max(dist, 1e-9)) * speed
        if self.noise_std:
            a = a + self.rng.normal(0.0, self.noise_std, 3)
        return np.clip(a, -c.max_force, c.max_force).astype(np.float32)
