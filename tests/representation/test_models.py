"""Networks: shapes, latent sizes, the pool/activation order, learning on a tiny batch."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from sonobot.representation.config import SRModelConfig, config_from_dict, config_to_dict
from sonobot.representation.models import ConvBlock, SRModel, model_input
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


def test_config_validation_names_the_field():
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


@pytest.mark.parametrize("cfg", [SRModelConfig(), TINY_MODEL], ids=["default", "tiny"])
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
