"""Networks: shapes, latent sizes, the pool/activation order, learning on a tiny batch."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from sonobot.representation.checkpoint import load_sr_checkpoint, save_sr_checkpoint
from sonobot.representation.config import SRModelConfig, config_from_dict, config_to_dict
from sonobot.representation.models import ConvBlock, SRModel, model_input, spatial_softmax
from sonobot.representation.train import batch_losses

from .conftest import TINY_MODEL, TINY_TRAIN


def test_default_architecture_shapes():
    cfg = SRModelConfig()
    model = SRModel(cfg)
    images = torch.randint(0, 256, (2, 3, 128, 128), dtype=torch.uint8)
    x = model_input(images, cfg)
    assert x.shape == (2, 3, 64, 64) and 0.0 <= float(x.min()) and float(x.max()) <= 1.0
    z, logits = model.autoencoder(x)
    assert z.shape == (2, 128) and logits.shape == x.shape
    assert model.reward_model(x, x).shape == (2,)
    assert model.state_encoder()(images).shape == (2, 256)
    convs = [m for m in model.autoencoder.encoder.modules() if isinstance(m, torch.nn.Conv2d)]
    assert [c.out_channels for c in convs] == list(cfg.channels) == [16, 32, 32]
    assert sum(isinstance(m, torch.nn.Linear) for m in model.reward_model.head) == 3


def test_the_two_encoders_have_separate_weights():
    model = SRModel(TINY_MODEL)
    a = dict(model.autoencoder.encoder.named_parameters())
    b = dict(model.reward_model.encoder.named_parameters())
    assert a.keys() == b.keys() and all(a[k].data_ptr() != b[k].data_ptr() for k in a)


def test_pool_then_activation_equals_the_papers_order():
    torch.manual_seed(0)
    block = ConvBlock(3, 4, 3, "leaky_relu")
    x = torch.randn(2, 3, 8, 8)
    paper = F.max_pool2d(block.act(block.conv(x)), 2)
    torch.testing.assert_close(block(x), paper)


def test_state_encoder_is_frozen_and_a_copy():
    model = SRModel(TINY_MODEL)
    enc = model.state_encoder()
    assert not any(p.requires_grad for p in enc.parameters())
    assert all(p.requires_grad for p in model.parameters())
    with pytest.raises(ValueError, match=r"images must have shape \(N, 3, 32, 32\)"):
        enc(torch.zeros(1, 32, 32, 3))


def test_a_few_steps_lower_both_losses():
    torch.manual_seed(0)
    model = SRModel(TINY_MODEL)
    rng = np.random.default_rng(0)
    inputs = rng.integers(0, 256, (9, 3, 16, 16)).astype(np.float16)
    a = np.arange(8)
    batch = (np.arange(9), a, a + 1, a)
    reward = torch.from_numpy(rng.normal(size=8).astype(np.float32))
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    first = None
    for _ in range(30):
        recon, rl, _ = batch_losses(model, inputs, batch, reward, TINY_TRAIN, bf16=False)
        first = first or (recon.item(), rl.item())
        opt.zero_grad()
        (recon + rl).backward()
        opt.step()
    assert recon.item() < first[0] and rl.item() < 0.8 * first[1]


def test_spatial_softmax_gives_the_expected_pixel_coordinates_below_one_pixel():
    maps = torch.full((2, 2, 5, 9), -1e4)
    maps[0, 0, 1, 6] = 0.0  # one sharp peak: row 1 of 5, column 6 of 9
    maps[0, 1, 4, 0] = 0.0
    maps[1, 0, 2, 3] = maps[1, 0, 2, 4] = 0.0  # two equal peaks: half-way between columns 3 and 4
    maps[1, 1] = 0.0  # flat: the centre
    xy = spatial_softmax(maps, torch.tensor(1.0))
    expected = torch.tensor([[0.5, -0.5, -1.0, 1.0], [-0.125, 0.0, 0.0, 0.0]])
    torch.testing.assert_close(xy, expected, atol=1e-6, rtol=0)


def test_keypoint_encoder_feeds_the_latent_and_learns(tmp_path):
    cfg = SRModelConfig(image_size=32, model_size=16, channels=(8, 8, 8), latent_dim=16, reward_hidden=(16, 16), keypoints=4)
    model = SRModel(cfg)
    enc = model.autoencoder.encoder
    assert enc.keypoints is not None and enc.fc.in_features == 8 * 2 * 2 + 2 * 4
    x = torch.rand(3, 3, 16, 16)
    first = enc.blocks[0](x)
    assert enc.keypoints(first).shape == (3, 8)
    # the latent depends on the keypoint branch: perturbing its last filters moves it
    z = enc(x)
    with torch.no_grad():
        enc.keypoints.convs[2].weight.add_(torch.randn_like(enc.keypoints.convs[2].weight))
    assert not torch.allclose(enc(x), z)
    state = model.state_encoder()
    images = torch.randint(0, 256, (2, 3, 32, 32), dtype=torch.uint8)
    assert state(images).shape == (2, 32)
    # a checkpoint keeps the branch
    loaded = load_sr_checkpoint(save_sr_checkpoint(tmp_path / "sr.pt", model), image_size=32).model
    assert loaded.config.keypoints == 4
    torch.testing.assert_close(loaded.state_encoder()(images), state(images))
    # a gradient step reaches the branch
    F.binary_cross_entropy_with_logits(model.autoencoder(x)[1], x).backward()
    assert enc.keypoints.convs[0].weight.grad.abs().sum() > 0 and enc.keypoints.log_temperature.grad is not None


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match=r"SRModelConfig.keypoints must be an integer in \[0, 256\]"):
        SRModelConfig(keypoints=-1)
    with pytest.raises(ValueError, match="SRModelConfig.model_size must be a divisor of image_size=128"):
        SRModelConfig(model_size=48)
    with pytest.raises(ValueError, match="SRModelConfig.activation"):
        SRModelConfig(activation="tanh")
    with pytest.raises(ValueError, match=r"unknown SRModelConfig field\(s\) \['colour'\]"):
        config_from_dict(SRModelConfig, {"colour": 1})
    assert config_from_dict(SRModelConfig, config_to_dict(TINY_MODEL)) == TINY_MODEL


def _trained_like_encoder(cfg: SRModelConfig):
    """A state encoder with non-trivial weights and state normalization."""
    torch.manual_seed(1)
    model = SRModel(cfg)
    with torch.no_grad():
        for p in model.parameters():
            p.add_(0.05 * torch.randn_like(p))
    model.set_state_normalization(torch.randn(cfg.state_dim), torch.rand(cfg.state_dim) + 0.5)
    return model.state_encoder()


@pytest.mark.parametrize("cfg", [SRModelConfig(), TINY_MODEL, replace(TINY_MODEL, keypoints=3)], ids=["default", "tiny", "keypoints"])
def test_fused_fast_path_equals_the_layer_by_layer_state(cfg):
    enc = _trained_like_encoder(cfg)
    s = cfg.image_size
    rng = np.random.default_rng(0)
    hwc = torch.from_numpy(rng.integers(0, 256, (3, s, s, 3), dtype=np.uint8))
    images = hwc.permute(0, 3, 1, 2)  # the env's layout
    ref = enc.reference(images)
    for batch in (images[:1], images, images.float(), images.contiguous()):
        torch.testing.assert_close(enc(batch), ref[: len(batch)], atol=1e-4, rtol=1e-4)
    assert enc.__dict__.get("_fast") is not None  # the fast path was taken


def test_fast_path_follows_weight_changes_and_survives_copies():
    import copy
    import pickle

    enc = _trained_like_encoder(TINY_MODEL)
    images = torch.randint(0, 256, (2, 3, 32, 32), dtype=torch.uint8)
    before = enc(images)
    with torch.no_grad():
        enc.reward_encoder.fc.bias.add_(1.0)  # in place, as load_state_dict does
    after = enc(images)
    assert not torch.allclose(after, before)
    torch.testing.assert_close(after, enc.reference(images), atol=1e-4, rtol=1e-4)
    fresh = _trained_like_encoder(TINY_MODEL)
    fresh(images)
    fresh.load_state_dict(enc.state_dict())
    torch.testing.assert_close(fresh(images), after, atol=1e-4, rtol=1e-4)
    for clone in (copy.deepcopy(enc), pickle.loads(pickle.dumps(enc))):
        torch.testing.assert_close(clone(images), after, atol=1e-4, rtol=1e-4)
