"""Shared fixtures: one thread for torch, tiny configs, a tiny stub dataset."""

from __future__ import annotations

import pytest
import torch

from sonobot.representation.collect import collect
from sonobot.representation.config import CollectConfig, SRModelConfig, SRTrainConfig

from .stub_env import make_stub_env

torch.set_num_threads(1)

TINY_MODEL = SRModelConfig(image_size=32, model_size=16, channels=(8, 8, 8), latent_dim=16, reward_hidden=(16, 16))
"""A model small enough that a training step takes milliseconds."""
TINY_TRAIN = SRTrainConfig(epochs=2, batch_size=16, segment_length=4, val_fraction=0.25, precision="fp32")

STUB_COLLECT = CollectConfig(episodes=8, episodes_per_chunk=2, env_options={"image_size": 32, "max_steps": 8}, policy_mix={"random": 1.0, "press": 1.0, "privileged": 1.0, "epsilon": 1.0})
"""8 episodes of 8 steps on the stub env, in 4 chunks."""


@pytest.fixture(scope="session")
def stub_dataset(tmp_path_factory) -> str:
    """A collected stub dataset folder (read-only for the tests)."""
    out = tmp_path_factory.mktemp("stub_data")
    collect(STUB_COLLECT, out, env_factory=make_stub_env, progress=False)
    return str(out)
