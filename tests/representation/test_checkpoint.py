"""Checkpoint: round trip, and refusal of mismatched or damaged files (naming the file)."""

from __future__ import annotations

import pytest
import torch

from sonobot.representation.checkpoint import CHECKPOINT_VERSION, load_sr_checkpoint, save_sr_checkpoint
from sonobot.representation.models import SRModel

from .conftest import TINY_MODEL, TINY_TRAIN


@pytest.fixture
def saved(tmp_path):
    torch.manual_seed(1)
    model = SRModel(TINY_MODEL)
    model.set_reward_normalization(-0.3, 1.7)
    path = save_sr_checkpoint(tmp_path / "sr.pt", model, TINY_TRAIN, {"note": "test"})
    return path, model


def test_round_trip(saved):
    path, model = saved
    ckpt = load_sr_checkpoint(path, image_size=32)
    assert ckpt.config == TINY_MODEL and ckpt.train_config == TINY_TRAIN and ckpt.metadata == {"note": "test"}
    assert float(ckpt.model.reward_mean) == -0.3 and float(ckpt.model.reward_std) == 1.7
    images = torch.randint(0, 256, (3, 3, 32, 32), dtype=torch.uint8)
    torch.testing.assert_close(ckpt.model.state_encoder()(images), model.state_encoder()(images))


def tamper(path, **changes):
    payload = torch.load(path, weights_only=True)
    for key, value in changes.items():
        if value is None:
            del payload[key]
        else:
            payload[key] = value
    torch.save(payload, path)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"version": CHECKPOINT_VERSION + 1}, f"format version {CHECKPOINT_VERSION + 1}, this sonobot reads version {CHECKPOINT_VERSION}"),
        ({"format": "something-else"}, "not an SR checkpoint"),
        ({"reward_std": None}, r"lacks key\(s\) \['reward_std'\]"),
        ({"model_config": {**TINY_MODEL.__dict__, "latent_dim": 99}}, "weights do not fit model_config"),
        ({"reward_std": 0.0}, "bad reward normalization"),
    ],
)
def test_refuses_mismatched_checkpoints(saved, changes, message):
    path, _ = saved
    tamper(path, **changes)
    with pytest.raises(ValueError, match=message) as err:
        load_sr_checkpoint(path)
    assert str(path) in str(err.value)


def test_refuses_another_image_size(saved):
    path, _ = saved
    with pytest.raises(ValueError, match=r"sr.pt: the SR model was trained on 32x32 images, but the environment emits 128x128"):
        load_sr_checkpoint(path, image_size=128)


def test_refuses_corrupt_and_foreign_files(tmp_path, saved):
    path, _ = saved
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(path.read_bytes()[:200])
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"\x00\x01 not torch")
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(2)}, foreign)
    for bad, message in ((truncated, "not a readable SR checkpoint"), (junk, "not a readable SR checkpoint"), (foreign, "not an SR checkpoint"), (tmp_path / "missing.pt", "no such SR checkpoint")):
        with pytest.raises(ValueError, match=message) as err:
            load_sr_checkpoint(bad)
        assert bad.name in str(err.value)
