"""State representation (paper Section II-B, Fig. 2): the RGB image -> a 256-D state that
also carries the force and US information the camera cannot see.

Modules: :mod:`~.config` (dataclasses), :mod:`~.policies` (behaviour policies of the data
collection), :mod:`~.collect` (``sonobot collect``), :mod:`~.dataset` (on-disk format),
:mod:`~.models` (autoencoder, reward predictor, state encoder), :mod:`~.checkpoint`,
:mod:`~.wrapper` (Gymnasium wrapper, SB3 features extractor), :mod:`~.train`
(``sonobot train-sr``), :mod:`~.report`, :mod:`~.probe` (linear probes).

Names are imported on first use, so collection workers never import torch.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "SRModelConfig": "config",
    "SRTrainConfig": "config",
    "CollectConfig": "config",
    "collect": "collect",
    "SRDataset": "dataset",
    "load_dataset": "dataset",
    "POLICIES": "policies",
    "register_policy": "policies",
    "SRModel": "models",
    "StateEncoder": "models",
    "ConvEncoder": "models",
    "ConvDecoder": "models",
    "ConvAutoencoder": "models",
    "RewardPredictor": "models",
    "SRCheckpoint": "checkpoint",
    "save_sr_checkpoint": "checkpoint",
    "load_sr_checkpoint": "checkpoint",
    "SRStateWrapper": "wrapper",
    "SRFeaturesExtractor": "wrapper",
    "SRStateVecEnv": "wrapper",
    "train_sr": "train",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
