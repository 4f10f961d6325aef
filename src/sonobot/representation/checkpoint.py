"""One file holds everything the SR state needs: weights, image size, reward normalization,
the model and training configs, a format version. A mismatched or damaged file is refused
with a ``ValueError`` that names the file and what is wrong.

>>> import tempfile, pathlib
>>> from sonobot.representation.config import SRModelConfig
>>> from sonobot.representation.models import SRModel
>>> path = pathlib.Path(tempfile.mkdtemp()) / "sr.pt"
>>> _ = save_sr_checkpoint(path, SRModel(SRModelConfig(image_size=32, model_size=16, channels=(4, 4, 4), latent_dim=8)))
>>> load_sr_checkpoint(path, image_size=32).model.config.state_dim
16
>>> load_sr_checkpoint(path, image_size=64)
Traceback (most recent call last):
...
ValueError: ...sr.pt: the SR model was trained on 32x32 images, but the environment emits 64x64 (collect and train at this image_size)
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from sonobot.representation.config import SRModelConfig, SRTrainConfig, config_from_dict, config_to_dict
from sonobot.representation.models import SRModel

CHECKPOINT_FORMAT = "sonobot-sr-checkpoint"
CHECKPOINT_VERSION = 1
"""Raise when the stored layout changes; older files are then refused, not misread."""
REQUIRED_KEYS: tuple[str, ...] = ("format", "version", "image_size", "model_config", "state_dict", "reward_mean", "reward_std")


@dataclass
class SRCheckpoint:
    """A loaded SR checkpoint."""

    model: SRModel
    """The full model (encoders, decoder, reward head, normalization), in eval mode."""
    path: Path | None = None
    """The file it came from (None if built in memory)."""
    train_config: SRTrainConfig | None = None
    """How it was trained, if recorded."""
    metadata: dict[str, Any] = field(default_factory=dict)
    """Free-form facts recorded at save time (dataset, metrics, timings)."""

    @property
    def config(self) -> SRModelConfig:
        return self.model.config


def _check_image_size(where: str, cfg: SRModelConfig, image_size: int | None) -> None:
    if image_size is not None and image_size != cfg.image_size:
        raise ValueError(f"{where}: the SR model was trained on {cfg.image_size}x{cfg.image_size} images, but the environment emits {image_size}x{image_size} (collect and train at this image_size)")


def save_sr_checkpoint(path: str | Path, model: SRModel, train_config: SRTrainConfig | None = None, metadata: dict[str, Any] | None = None) -> Path:
    """Write `model` (and how it was trained) to `path` atomically; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": CHECKPOINT_FORMAT,
        "version": CHECKPOINT_VERSION,
        "image_size": model.config.image_size,
        "model_config": config_to_dict(model.config),
        "state_dict": {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()},
        "reward_mean": float(model.reward_mean),
        "reward_std": float(model.reward_std),
        "train_config": None if train_config is None else config_to_dict(train_config),
        "metadata": dict(metadata or {}),
    }
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        torch.save(payload, tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def load_sr_checkpoint(path: str | Path, image_size: int | None = None) -> SRCheckpoint:
    """Load an SR checkpoint; refuse (ValueError naming the file) one that is not an SR
    checkpoint, has another format version, lacks keys, has weights that do not fit its
    config, or (with `image_size`) was trained on another image size than the env's."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such SR checkpoint file")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # truncated zip, not a torch file, unpickling refused ...
        raise ValueError(f"{path}: not a readable SR checkpoint (corrupt or not a torch file: {type(exc).__name__}: {str(exc)[:200]})") from exc
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        found = payload.get("format") if isinstance(payload, dict) else type(payload).__name__
        raise ValueError(f"{path}: not an SR checkpoint (expected format {CHECKPOINT_FORMAT!r}, found {found!r})")
    if payload.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"{path}: SR checkpoint format version {payload.get('version')!r}, this sonobot reads version {CHECKPOINT_VERSION} (retrain with `sonobot train-sr`)")
    missing = [k for k in REQUIRED_KEYS if k not in payload]
    if missing:
        raise ValueError(f"{path}: SR checkpoint lacks key(s) {missing}")
    try:
        cfg = config_from_dict(SRModelConfig, payload["model_config"], source=f"{path}: model_config")
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: invalid model_config ({exc})") from exc
    if payload["image_size"] != cfg.image_size:
        raise ValueError(f"{path}: image_size {payload['image_size']!r} disagrees with model_config.image_size {cfg.image_size}")
    _check_image_size(str(path), cfg, image_size)
    model = SRModel(cfg)
    try:
        model.load_state_dict(payload["state_dict"], strict=True)
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise ValueError(f"{path}: weights do not fit model_config ({str(exc)[:300]})") from exc
    try:
        model.set_reward_normalization(float(payload["reward_mean"]), float(payload["reward_std"]))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: bad reward normalization ({exc})") from exc
    model.eval()
    train_cfg = payload.get("train_config")
    try:
        train_config = None if train_cfg is None else config_from_dict(SRTrainConfig, train_cfg, source=f"{path}: train_config")
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: invalid train_config ({exc})") from exc
    return SRCheckpoint(model=model, path=path, train_config=train_config, metadata=dict(payload.get("metadata") or {}))


def as_sr_model(source: str | Path | SRCheckpoint | SRModel, image_size: int | None = None) -> SRModel:
    """An SRModel from a checkpoint path, a loaded checkpoint or a model (image size checked)."""
    if isinstance(source, (str, Path)):
        return load_sr_checkpoint(source, image_size=image_size).model
    model = source.model if isinstance(source, SRCheckpoint) else source
    if not isinstance(model, SRModel):
        raise ValueError(f"checkpoint must be a path, an SRCheckpoint or an SRModel, got {type(source).__name__}")
    _check_image_size("checkpoint", model.config, image_size)
    return model
