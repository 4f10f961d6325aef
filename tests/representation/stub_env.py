"""A tiny stand-in for the ultrasound env: cheap, deterministic, with learnable images.

A "probe" (white square) moves in the image plane under the action; the "target" (red
square) is drawn per episode, and so is a "phantom" yaw, shown as the row of a green mark
(``world.phantom`` is a box, so collection records the yaw). Reward = −distance (plus a
bonus when "coupled"), so a reward predictor can learn it from two frames. Info carries
every key collection reads.
"""

from __future__ import annotations

from types import SimpleNamespace

import gymnasium as gym
import numpy as np

from sonobot.representation.config import CollectConfig
from sonobot.sim.phantoms import PHANTOMS

YAW_RANGE = np.radians(20.0)


class StubCameraEnv(gym.Env):
    """uint8 (size, size, 3) images; action: force (3,) in [-15, 15] N."""

    def __init__(self, image_size: int = 32, max_steps: int = 8) -> None:
        self.size = image_size
        self.max_steps = max_steps
        self.observation_space = gym.spaces.Box(0, 255, (image_size, image_size, 3), np.uint8)
        self.action_space = gym.spaces.Box(-15.0, 15.0, (3,), np.float32)
        self.world = SimpleNamespace(phantom=PHANTOMS["phantom1"])

    def _image(self) -> np.ndarray:
        img = self.np_random.integers(0, 40, (self.size, self.size, 3), dtype=np.uint8)
        for pos, colour in ((self.target, (255, 0, 0)), (self.probe, (255, 255, 255))):
            r, c = (pos[:2] * (self.size - 4)).astype(int)
            img[r : r + 4, c : c + 4] = colour
        row = int(round((self.yaw / YAW_RANGE + 1) / 2 * (self.size - 4)))
        img[row : row + 4, :4] = (0, 255, 0)
        return img

    def _info(self) -> dict:
        d = float(np.linalg.norm(self.probe - self.target))
        coupled = d < 0.25
        return {
            "contact_force": self.force.copy(),
            "normal_force": max(0.0, -float(self.force[2])),
            "in_contact": coupled,
            "us_coupled": coupled,
            "us_similarity": max(0.0, 0.5 - d) if coupled else 0.0,
            "probe_position": self.probe.copy(),
            "privileged": {"target_position": self.target.copy(), "phantom_pose": np.array([0.5, 0.5, self.yaw])},
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.probe = self.np_random.uniform(0, 1, 3)
        self.target = self.np_random.uniform(0, 1, 3)
        self.yaw = float(self.np_random.uniform(-YAW_RANGE, YAW_RANGE))
        self.force = np.zeros(3)
        self.steps = 0
        return self._image(), self._info()

    def step(self, action):
        action = np.asarray(action, dtype=float)
        self.probe = np.clip(self.probe + action / 15.0 * 0.15, 0, 1)
        self.force = action * 0.5
        self.steps += 1
        info = self._info()
        reward = -float(np.linalg.norm(self.probe - self.target)) + (0.5 if info["us_coupled"] else 0.0)
        return self._image(), reward, False, self.steps >= self.max_steps, info


def make_stub_env(cfg: CollectConfig) -> StubCameraEnv:
    """Env factory for collection (module level, so spawned workers can import it)."""
    return StubCameraEnv(**cfg.env_options)


class CrashAfter:
    """Env factory that fails after `chunks` successful chunks: a collection interrupted
    mid-way (in-process, workers=1)."""

    def __init__(self, chunks: int) -> None:
        self.left = chunks

    def __call__(self, cfg: CollectConfig) -> StubCameraEnv:
        if self.left <= 0:
            raise KeyboardInterrupt("simulated interruption")
        self.left -= 1
        return make_stub_env(cfg)
