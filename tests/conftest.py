"""Fixtures shared by the test packages."""

import pytest


@pytest.fixture(scope="session")
def sr_checkpoint(tmp_path_factory):
    """An untrained, tiny SR checkpoint for 64 px images (fast pipelines in CLI tests)."""
    import torch

    from sonobot.representation.checkpoint import save_sr_checkpoint
    from sonobot.representation.config import SRModelConfig
    from sonobot.representation.models import SRModel

    torch.manual_seed(0)
    path = tmp_path_factory.mktemp("sr") / "sr.pt"
    save_sr_checkpoint(path, SRModel(SRModelConfig(image_size=64, model_size=32, channels=(4, 8, 8))))
    return path


@pytest.fixture(scope="session")
def us_encoder(tmp_path_factory):
    """A US image encoder (pipeline us) trained one epoch on a few random 128x128 images."""
    import numpy as np

    from sonobot.representation.us import USEncoderConfig, train_us_encoder

    images = np.random.default_rng(0).integers(0, 255, size=(16, 128, 128), dtype=np.uint8)
    return train_us_encoder(images, USEncoderConfig(epochs=1)).save(tmp_path_factory.mktemp("us") / "us.pt")
