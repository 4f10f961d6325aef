"""The demo's episodes end a few seconds after their first success."""

import gymnasium as gym
import numpy as np
import pytest

from sonobot.demo import EndAfterSuccess


class Succeeds(gym.Env):
    """10 Hz steps that succeed from t = 0.5 s on (time limit: 2 s)."""

    observation_space = gym.spaces.Box(0, 1, (1,))
    action_space = gym.spaces.Box(-1, 1, (1,))

    def reset(self, *, seed=None, options=None):
        self.k = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.k += 1
        return np.zeros(1, np.float32), 0.0, False, self.k >= 20, {"is_success": self.k >= 5, "time_s": self.k / 10}


@pytest.mark.parametrize("seconds, steps", [(0.3, 8), (0.0, 5), (float("inf"), 20)])
def test_an_episode_ends_the_given_time_after_its_first_success(seconds, steps):
    env = EndAfterSuccess(Succeeds(), seconds)
    for _ in range(2):  # the second episode starts afresh
        env.reset()
        n, done = 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(np.zeros(1))
            n, done = n + 1, terminated or truncated
        assert n == steps
    with pytest.raises(ValueError, match="--after-success must be >= 0"):
        EndAfterSuccess(Succeeds(), -1.0)
