"""The training reward's one addition to the paper's Eq. 6-9: a bonus at the first success.

:class:`SuccessBonus` adds ``bonus`` to the reward of the step at which the referee first
declares the episode a success (``info["is_success"]``, the env's bookkeeping of its success
criterion; reward may read privileged state). Once per episode: a bonus on every step of a
held image would only repeat what R_lesion and R_maintain already pay.

>>> import numpy as np, gymnasium as gym
>>> class Hold(gym.Env):
...     observation_space = gym.spaces.Box(-1, 1, (1,), np.float32)
...     action_space = gym.spaces.Box(-1, 1, (1,), np.float32)
...     def reset(self, *, seed=None, options=None):
...         self.t = 0
...         return np.zeros(1, np.float32), {"is_success": False}
...     def step(self, action):
...         self.t += 1
...         return np.zeros(1, np.float32), 1.0, False, self.t == 4, {"is_success": self.t >= 2}
>>> env = SuccessBonus(Hold(), bonus=10.0)
>>> _ = env.reset()
>>> [env.step(np.zeros(1))[1] for _ in range(4)]
[1.0, 11.0, 1.0, 1.0]
"""

from __future__ import annotations

import math

import gymnasium as gym


class SuccessBonus(gym.Wrapper):
    """Adds `bonus` to the reward once per episode, at the step the episode first succeeds."""

    def __init__(self, env: gym.Env, bonus: float) -> None:
        super().__init__(env)
        if isinstance(bonus, bool) or not (isinstance(bonus, (int, float)) and math.isfinite(bonus) and bonus >= 0):
            raise ValueError(f"success bonus must be a finite number >= 0, got {bonus!r}")
        self.bonus = float(bonus)
        self._paid = False

    def reset(self, **kwargs):
        self._paid = False
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not self._paid and info.get("is_success"):
            self._paid = True
            reward = float(reward) + self.bonus
        return obs, reward, terminated, truncated, info
