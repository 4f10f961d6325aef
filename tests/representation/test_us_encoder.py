"""The us pipeline on a tiny budget: `sonobot train-us` (US images collected, autoencoder trained),
`sonobot train --pipeline us` (behaviour cloning + DAgger, then PPO), `sonobot evaluate`."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sonobot.cli import main
from sonobot.representation.us import USEncoderConfig, load_us_encoder, pool, train_us_encoder


def test_the_autoencoder_learns_more_than_the_mean_image():
    rng = np.random.default_rng(0)
    # images with a bright blob at one of two places: the encoding must tell them apart
    images = np.zeros((64, 128, 128), np.uint8)
    for k in range(64):
        r = 30 if k % 2 else 90
        images[k, r - 12 : r + 12, 40:88] = 200
    images += rng.integers(0, 20, images.shape, dtype=np.uint8)
    enc = train_us_encoder(images, USEncoderConfig(epochs=60, batch_size=16))
    assert enc.metrics["reconstruction_mse"] < 0.5 * enc.metrics["mean_image_mse"]
    z = enc.encode(images)
    assert np.linalg.norm(z[0] - z[1]) > 5 * np.linalg.norm(z[0] - z[2])


def test_bad_input_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="size"):
        USEncoderConfig(size=30)
    with pytest.raises(ValueError, match="cannot be pooled"):
        pool(np.zeros((1, 100, 100), np.uint8), 32)
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="bad.pt"):
        load_us_encoder(tmp_path / "bad.pt")


def test_us_pipeline_tiny_budget_encoder_then_policy_then_evaluation(tmp_path, sr_checkpoint, capsys):
    us = tmp_path / "us.pt"
    assert main(["train-us", "--episodes", "1", "--max-episode-seconds", "10", "--noise-std", "1", "--phantom", "phantom1", "--epochs", "2",
                 "--out", str(us), "--seed", "0"]) == 0
    enc = load_us_encoder(us)
    assert enc.metrics["images"] > 0 and enc.encode(np.zeros((2, 128, 128), np.uint8)).shape == (2, enc.config.latent_dim)
    run = tmp_path / "run"
    assert main(["train", "--pipeline", "us", "--sr", str(sr_checkpoint), "--us-encoder", str(us), "--run-dir", str(run),
                 "--image-size", "64", "--max-episode-seconds", "1", "--envs", "1", "--bc-episodes", "2", "--dagger-rounds", "1",
                 "--dagger-episodes", "1", "--bc-epochs", "1", "--steps", "32", "--n-steps", "32", "--batch-size", "32",
                 "--checkpoint-every", "32"]) == 0
    final = run / "checkpoints" / "step_32"
    meta = json.loads((final / "run.json").read_text())
    bc = json.loads((run / "bc.json").read_text())
    assert meta["ppo_steps"] == 32 and meta["imitation_steps"] == bc["samples"] > 0
    assert (final / "us.pt").read_bytes() == us.read_bytes()
    capsys.readouterr()
    assert main(["evaluate", "--policy", str(final), "--episodes", "1", "--set", "env.max_episode_seconds=1"]) == 0
    assert "success_rate" in capsys.readouterr().out
