"""The 256-D state as an observation wrapper and as an SB3 features extractor (stub env)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

from sonobot.representation.checkpoint import save_sr_checkpoint
from sonobot.representation.config import SRModelConfig
from sonobot.representation.models import SRModel
from sonobot.representation.wrapper import SRFeaturesExtractor, SRStateVecEnv, SRStateWrapper

from .conftest import TINY_MODEL
from .stub_env import StubCameraEnv

FULL = SRModelConfig(image_size=32, model_size=16, channels=(4, 8, 8))
"""Tiny convolutions but the paper's latent sizes: a 256-D state."""


@pytest.mark.filterwarnings("ignore:.*(different from the unwrapped|symmetric and normalized|infinity).*")
def test_wrapper_observation_space_and_values():
    model = SRModel(FULL)
    env = SRStateWrapper(StubCameraEnv(32), model)
    assert env.observation_space == gym.spaces.Box(-np.inf, np.inf, (256,), np.float32)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs.shape == (256,) and obs.dtype == np.float32 and env.observation_space.contains(obs)
    raw, _ = env.unwrapped.reset(seed=0)
    expected = model.state_encoder()(torch.from_numpy(raw).permute(2, 0, 1)[None])[0].numpy()
    np.testing.assert_allclose(obs, expected, rtol=1e-5, atol=1e-6)
    obs, *_ = env.step(env.action_space.sample())
    assert obs.shape == (256,)


def test_wrapper_loads_a_checkpoint_and_refuses_a_mismatch(tmp_path):
    path = save_sr_checkpoint(tmp_path / "sr.pt", SRModel(TINY_MODEL))
    assert SRStateWrapper(StubCameraEnv(32), path).observation_space.shape == (32,)
    with pytest.raises(ValueError, match="sr.pt: the SR model was trained on 32x32 images, but the environment emits 64x64"):
        SRStateWrapper(StubCameraEnv(64), path)
    flat = gym.wrappers.FlattenObservation(StubCameraEnv(32))
    with pytest.raises(ValueError, match="observation_space must be a Box RGB image"):
        SRStateWrapper(flat, path)


def test_features_extractor_matches_the_wrapper():
    model = SRModel(FULL)
    chw = gym.spaces.Box(0, 255, (3, 32, 32), np.uint8)
    extractor = SRFeaturesExtractor(chw, model)
    assert extractor.features_dim == 256
    assert not any(p.requires_grad for p in extractor.parameters())
    extractor.train()
    assert not extractor.encoder.training
    image = np.random.default_rng(0).integers(0, 256, (32, 32, 3), dtype=np.uint8)
    normalized = torch.from_numpy(image).permute(2, 0, 1)[None].float() / 255  # what SB3 hands over
    wrapper_state = SRStateWrapper(StubCameraEnv(32), model).observation(image)
    np.testing.assert_allclose(extractor(normalized)[0].numpy(), wrapper_state, rtol=1e-4, atol=1e-5)
    hwc = SRFeaturesExtractor(gym.spaces.Box(0, 255, (32, 32, 3), np.uint8), model, images_normalized=False)
    np.testing.assert_allclose(hwc(torch.from_numpy(image)[None].float())[0].numpy(), wrapper_state, rtol=1e-4, atol=1e-5)


def test_features_extractor_in_an_sb3_policy():
    from stable_baselines3 import PPO

    model = SRModel(FULL)
    agent = PPO("CnnPolicy", StubCameraEnv(32), n_steps=8, batch_size=8, n_epochs=1, seed=0, device="cpu",
                policy_kwargs={"features_extractor_class": SRFeaturesExtractor, "features_extractor_kwargs": {"checkpoint": model}})
    trained = model.state_encoder().state_dict()
    agent.learn(total_timesteps=8)
    kept = agent.policy.features_extractor.encoder.state_dict()  # not re-initialized, not trained
    assert all(torch.equal(trained[k], kept[k]) for k in trained)
    action, _ = agent.predict(StubCameraEnv(32).reset(seed=0)[0])
    assert action.shape == (3,)


def test_vec_env_wrapper_encodes_in_one_batch_with_terminal_observations():
    from stable_baselines3.common.vec_env import DummyVecEnv

    model = SRModel(FULL)
    venv = SRStateVecEnv(DummyVecEnv([lambda: StubCameraEnv(32, max_steps=2)] * 2), model)
    assert venv.observation_space.shape == (256,)
    obs = venv.reset()
    assert obs.shape == (2, 256) and obs.dtype == np.float32
    single = SRStateWrapper(StubCameraEnv(32), model)
    for _ in range(2):
        obs, _, dones, infos = venv.step(np.zeros((2, 3), np.float32))
    raw = venv.venv.buf_obs[None]  # the frames DummyVecEnv returned (after the auto-reset)
    np.testing.assert_allclose(obs, np.stack([single.observation(f) for f in raw]), rtol=1e-4, atol=1e-5)
    assert dones.all() and all(info["terminal_observation"].shape == (256,) for info in infos)
    assert not np.allclose(infos[0]["terminal_observation"], obs[0])  # the episode's last frame, not the new first
