"""A stand-in env for the assists' tests: it hands back the infos it is given and records the
actions that reach it (no simulator)."""

from __future__ import annotations

from types import SimpleNamespace

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleAction

BOUND_N = 15.0
"""The stand-in's action bound (N), the env's."""


class InfoEnv(gym.Env):
    """F2D actions in ±15 N; ``reset`` and every ``step`` return the next of `infos` (the last
    one again when they run out); ``actions`` records what reached it, in newtons."""

    def __init__(self, infos=None, action_mode: str = "force", agent_hz: float = 10.0) -> None:
        self.cfg = SimpleNamespace(action_mode=action_mode, agent_hz=agent_hz)
        self.action_space = gym.spaces.Box(-BOUND_N, BOUND_N, (3,), np.float32)
        self.observation_space = gym.spaces.Box(0.0, 1.0, (1,), np.float32)
        self.infos = list(infos or [{}])
        self.actions: list[np.ndarray] = []

    def _next(self) -> dict:
        return self.infos[min(self._k, len(self.infos) - 1)]

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._k = 0
        return np.zeros(1, np.float32), self._next()

    def step(self, action):
        self.actions.append(np.array(action, dtype=float))
        self._k += 1
        return np.zeros(1, np.float32), 0.0, False, False, self._next()


def stub(infos=None, raw: bool = False, **kwargs) -> gym.Env:
    """An :class:`InfoEnv` in the env stack's [-1, 1] scaling (15 N per unit, as a policy's
    stack), or in newtons with `raw`."""
    env = InfoEnv(infos, **kwargs)
    return env if raw else RescaleAction(env, np.full(3, -1.0, np.float32), np.full(3, 1.0, np.float32))
