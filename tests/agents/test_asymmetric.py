"""The asymmetric critic (sonobot.agents.asymmetric): training adds the privileged part beside the
actor's unchanged observation, the actor's action ignores the critic's privileged input, and a tiny
PPO round trip (train -> checkpoint -> resume -> evaluate) works without the privileged part at test
time. That no pipeline's acting stack reads privileged state: tests/test_privileged_access.py."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from sonobot.agents.asymmetric import PRIVILEGED_FEATURES, PrivilegedCritic, predict_actor
from sonobot.agents.pipelines import make_env
from sonobot.cli import main

SMALL = {"image_size": 64, "max_episode_seconds": 1.0}


def test_training_adds_the_privileged_part_beside_the_same_actor_observation(sr_checkpoint):
    plain = make_env("p3", SMALL, str(sr_checkpoint))
    train = PrivilegedCritic(make_env("p3", SMALL, str(sr_checkpoint)), max_steps=10)
    try:
        a, _ = plain.reset(seed=5)
        b, _ = train.reset(seed=5)
        assert set(b) == {"actor", "privileged"} and b["privileged"].shape == (len(PRIVILEGED_FEATURES),)
        np.testing.assert_array_equal(a, b["actor"])
        for _ in range(3):
            act = np.array([0.1, -0.2, -0.5], np.float32)
            a, *_ = plain.step(act)
            b, *_ = train.step(act)
            np.testing.assert_array_equal(a, b["actor"])
        assert b["privileged"][12] == pytest.approx(1 - 3 / 10)  # the time left
    finally:
        plain.close()
        train.close()


class _DictEnv(gym.Env):
    observation_space = spaces.Dict({"actor": spaces.Box(-5, 5, (4,), np.float32), "privileged": spaces.Box(-5, 5, (3,), np.float32)})
    action_space = spaces.Box(-1, 1, (2,), np.float32)

    def reset(self, *, seed=None, options=None):
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


def test_the_actor_ignores_the_privileged_input_and_the_critic_reads_it():
    from stable_baselines3 import PPO

    from sonobot.agents.asymmetric import AsymmetricCriticPolicy

    model = PPO(AsymmetricCriticPolicy, _DictEnv(), policy_kwargs={"net_arch": [16, 16]}, seed=0, device="cpu")
    rng = np.random.default_rng(1)
    actor = rng.normal(size=(5, 4)).astype(np.float32)
    one = {"actor": actor, "privileged": rng.normal(size=(5, 3)).astype(np.float32)}
    two = {"actor": actor, "privileged": 3 * rng.normal(size=(5, 3)).astype(np.float32)}
    a1, a2 = model.predict(one, deterministic=True)[0], model.predict(two, deterministic=True)[0]
    np.testing.assert_array_equal(a1, a2)
    np.testing.assert_allclose(predict_actor(model, actor), a1, atol=1e-6)  # what a checkpoint acts with: the actor part alone
    import torch

    with torch.no_grad():
        v1 = model.policy.predict_values({k: torch.as_tensor(v) for k, v in one.items()})
        v2 = model.policy.predict_values({k: torch.as_tensor(v) for k, v in two.items()})
    assert not torch.allclose(v1, v2)


TINY = ["train", "--pipeline", "p3", "--n-steps", "32", "--batch-size", "32", "--checkpoint-every", "32", "--image-size", "64",
        "--max-episode-seconds", "1", "--envs", "1", "--seed", "2"]


def _actor(path):
    from stable_baselines3 import PPO

    state = PPO.load(path / "model.zip", device="cpu").policy.state_dict()
    return {k: v for k, v in state.items() if k.startswith(("mlp_extractor.policy_net.", "action_net."))}


def test_asymmetric_ppo_round_trip_train_checkpoint_resume_evaluate(tmp_path, sr_checkpoint, capsys):
    from sonobot.agents.policy import TrainedPolicy
    from sonobot.evaluation import evaluate

    plain, run = tmp_path / "plain", tmp_path / "asym"
    assert main([*TINY, "--sr", str(sr_checkpoint), "--run-dir", str(plain), "--steps", "32"]) == 0
    start = plain / "checkpoints" / "step_32"
    asym = [*TINY, "--run-dir", str(run), "--init-from", str(start), "--set", "ppo.asymmetric_critic=true",
            "--set", "ppo.critic_warmup_steps=32", "--set", "ppo.init_log_std=-2.0", "--set", "success_bonus=5"]
    assert main([*asym, "--steps", "32"]) == 0
    first = run / "checkpoints" / "step_32"
    theirs, ours = _actor(start), _actor(first)
    assert all(np.array_equal(theirs[k].numpy(), ours[k].numpy()) for k in theirs)  # the warm-up update left the actor alone
    from stable_baselines3 import PPO

    assert np.allclose(PPO.load(first / "model.zip", device="cpu").policy.log_std.detach().numpy(), -2.0)  # ppo.init_log_std
    meta = json.loads((first / "run.json").read_text())
    assert (meta["timesteps"], meta["ppo_steps"], meta["imitation_steps"]) == (32, 64, 0)  # 32 of its own + 32 of its start
    # resume past the warm-up: the actor learns now
    assert main(["train", "--run-dir", str(run), "--resume", "--steps", "96"]) == 0
    last = run / "checkpoints" / "step_96"
    moved = _actor(last)
    assert any(not np.array_equal(ours[k].numpy(), moved[k].numpy()) for k in ours)
    assert json.loads((last / "run.json").read_text())["ppo_steps"] == 128
    # test time: the plain stack, no privileged part, the actor alone
    policy = TrainedPolicy(last)
    env = policy.make_env(terminate_on_success=True)
    try:
        assert isinstance(env.observation_space, spaces.Box)
        summary, _ = evaluate(env, policy.act, 1, 1000, progress=False)
    finally:
        env.close()
    assert summary["episodes"] == 1
    capsys.readouterr()
    assert main(["evaluate", "--policy", str(last), "--episodes", "1", "--set", "env.max_episode_seconds=1"]) == 0
    assert "success_rate" in capsys.readouterr().out


def test_a_bad_setting_is_refused_by_name(tmp_path, sr_checkpoint, capsys):
    TINY_SR = [*TINY, "--sr", str(sr_checkpoint)]
    assert main([*TINY_SR, "--run-dir", str(tmp_path / "r"), "--steps", "32", "--set", "ppo.critic_warmup_stepz=5"]) == 2
    assert "ppo.critic_warmup_stepz" in capsys.readouterr().err
    assert main([*TINY_SR, "--run-dir", str(tmp_path / "r"), "--steps", "32", "--set", "ppo.critic_warmup_steps=-1"]) == 2
    assert "critic_warmup_steps" in capsys.readouterr().err
    assert main([*TINY_SR, "--run-dir", str(tmp_path / "r"), "--steps", "32", "--bc-episodes", "1",
                 "--set", "ppo.asymmetric_critic=true"]) == 2
    assert "asymmetric_critic" in capsys.readouterr().err


def test_training_envs_get_the_runs_reward_and_episode_end_and_the_acting_stack_does_not(sr_checkpoint):
    from sonobot.agents.config import TrainConfig
    from sonobot.agents.shaping import SuccessBonus
    from sonobot.agents.train import training_env
    from sonobot.env.task import RewardConfig

    reward = RewardConfig(w_lesion=3.0)
    cfg = TrainConfig(pipeline="p3", sr_checkpoint=str(sr_checkpoint), env_options=SMALL, reward=reward, success_bonus=4.0,
                      end_on_success=True)
    train = cfg.training_env_kwargs(0)
    assert train["reward"] == reward and train["terminate_on_success"] is True
    assert "reward" not in cfg.env_kwargs(0) and "terminate_on_success" not in cfg.env_kwargs(0)  # what a checkpoint's stack gets
    env = training_env(cfg, make_env("p3", train, str(sr_checkpoint)))
    try:
        assert env.unwrapped.cfg.reward == reward and env.unwrapped.cfg.terminate_on_success
        wrappers, e = [], env
        while isinstance(e, gym.Wrapper):
            wrappers.append(type(e))
            e = e.env
        assert SuccessBonus in wrappers and PrivilegedCritic not in wrappers  # no asymmetric critic asked for
    finally:
        env.close()
