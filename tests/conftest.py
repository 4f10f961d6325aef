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
