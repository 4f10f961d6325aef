"""A privileged scripted controller: it reads the true target position (no learning).

It drives the same F2D action interface as the agent (a desired contact force, N, world
frame), so it proves that the task and its success criterion are reachable and bounds
what a learned policy can do. Phases: fly above the target (hover height), descend, then
press with a constant normal force while servoing laterally onto the target.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ScriptedConfig:
    """Gains and set-points of the privileged controller."""

    press_force: float = 12.0
    """Normal force (N) to hold on the tissue (paper: ~12 N)."""
    hover_height: float = 0.02
    """Height (m) above the target surface point to fly at before descending."""
    descend_radius: float = 0.01
    """Lateral distance (m) to the target under which the probe descends."""
    lateral_gain: float = 1500.0
    """N per metre of lateral error: the force command that pulls the probe onto the target."""
    vertical_gain: float = 1500.0
    """N per metre of height error while flying."""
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
        lateral = np.hypot(e[0], e[1])
        a = np.zeros(3)
        if info.get("in_contact"):
            # on the surface: hold the normal force, servo laterally against the measured
            # lateral force (friction, slope of the surface) so the probe goes where it is told
            a[:2] = force[:2] + c.lateral_gain * e[:2]
            a[2] = -c.press_force
        elif lateral < c.descend_radius:
            a[:2] = c.lateral_gain * e[:2]
            a[2] = -c.press_force  # free space: moves down at press_force / B
        else:
            a[:2] = c.lateral_gain * e[:2]
            a[2] = c.vertical_gain * (target[2] + c.hover_height - probe[2])
        if self.noise_std:
            a = a + self.rng.normal(0.0, self.noise_std, 3)
        return np.clip(a, -c.max_force, c.max_force).astype(np.float32)
