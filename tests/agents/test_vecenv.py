"""Several envs per worker process (sonobot.agents.vecenv) behave as one env per process."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnvWrapper

from sonobot.agents.vecenv import GroupedSubprocVecEnv, make_vec_env


class Walk(gym.Env):
    """A seeded random walk that ends after `length` steps; obs = (position, noise draw)."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (2,), np.float64)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, length: int) -> None:
        self.length, self.tag = length, length

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.t = 0.0, 0
        return np.array([self.x, self.np_random.normal()]), {"start": self.length}

    def step(self, action):
        self.x += float(action[0]) + self.np_random.normal()
        self.t += 1
        return np.array([self.x, self.np_random.normal()]), self.x, False, self.t >= self.length, {"t": self.t}

    def scaled(self, k):
        return k * self.length


class Doubled(VecEnvWrapper):
    """A group wrapper: doubles every observation."""

    def reset(self):
        return 2 * self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        return 2 * obs, rewards, dones, infos


def factories(n: int):
    return [lambda k=k: Walk(3 + k) for k in range(n)]


def rollout(venv, steps: int = 9):
    venv.seed(5)
    out = [venv.reset()]
    for s in range(steps):
        obs, rewards, dones, infos = venv.step(np.full((venv.num_envs, 1), 0.1 * s, np.float32))
        out += [obs, rewards, dones.astype(float)]
        out += [info["terminal_observation"] for info in infos if "terminal_observation" in info]
    venv.close()
    return out


def test_grouped_workers_give_the_trajectories_of_one_env_per_process():
    reference = rollout(DummyVecEnv(factories(5)))
    grouped = GroupedSubprocVecEnv(factories(5), 2)  # groups of 2, 2 and 1
    assert grouped.bounds == [(0, 2), (2, 4), (4, 5)]
    assert grouped.get_attr("tag") == [3, 4, 5, 6, 7] and grouped.get_attr("tag", [4, 0]) == [7, 3]
    assert grouped.env_method("scaled", 10, indices=[3, 1]) == [60, 40]
    grouped.set_attr("tag", -1, indices=[2])
    assert grouped.get_attr("tag") == [3, 4, -1, 6, 7]
    assert grouped.env_is_wrapped(gym.Wrapper) == [False] * 5
    for a, b in zip(reference, rollout(grouped), strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_group_wrapper_runs_in_each_worker_and_make_vec_env_picks_the_layout():
    reference = rollout(Doubled(DummyVecEnv(factories(4))))
    for a, b in zip(reference, rollout(make_vec_env(factories(4), 2, Doubled)), strict=True):
        np.testing.assert_array_equal(a, b)
    one = make_vec_env(factories(3), 3, Doubled)
    assert isinstance(one, Doubled) and isinstance(one.venv, DummyVecEnv)
    one.close()
    sub = make_vec_env(factories(2), 1)
    assert isinstance(sub, SubprocVecEnv)
    sub.close()
    with pytest.raises(ValueError, match="envs_per_worker must be an integer >= 1"):
        make_vec_env(factories(2), 0)


def test_train_takes_envs_per_worker_and_refuses_a_bad_one(tmp_path):
    import argparse

    from sonobot.agents import train
    from sonobot.agents.config import TrainConfig
    from sonobot.agents.pipelines import make_env

    parser = argparse.ArgumentParser()
    train.add_arguments(parser)
    args = parser.parse_args(["--pipeline", "p1", "--envs", "4", "--envs-per-worker", "2", "--run-dir", str(tmp_path)])
    cfg = train.config_from_args(args)
    assert cfg.envs_per_worker == 2 and train.args_from_config(cfg)["envs_per_worker"] == 2
    assert "envs_per_worker" in train.RESUME_APPLIES  # a resume may regroup the same envs
    with pytest.raises(ValueError, match="envs_per_worker must be >= 1"):
        TrainConfig(pipeline="p1", envs_per_worker=0)
    with pytest.raises(ValueError, match="encode=False needs history 0"):
        make_env("ours", {"image_size": 32}, "unused.pt", history=1, encode=False)
