"""A learned encoding of the US image: a small convolutional autoencoder, and ``sonobot train-us``.

An RGB-only state cannot tell where a lesion lies inside a phantom it has never seen; the US
image can. The encoder maps a B-mode image (the probe's own sensor: 128x128 uint8, what a real
ultrasound machine gives; :attr:`~sonobot.env.scan_env.UltrasoundScanEnv.us_image`), average
pooled to ``size`` x ``size``, to a ``latent_dim`` vector; it is trained to reconstruct the
image (MSE) from images collected by :func:`collect_us_images`, and frozen. The ``us`` pipeline
(:mod:`sonobot.agents.pipelines`) appends the encoding and the measured F/T force to the SR state.

The images are collected by driving the privileged controller with noise (so that the probe
touches on and off the target): only the images are kept, no simulator state, so the encoder
learns nothing an image does not show.

Example::

    sonobot train-us --episodes 40 --phantom any --out runs/us/us.pt --seed 0
"""

from __future__ import annotations

import argparse
import math
import pickle
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

US_FORMAT = 1
"""Version of the checkpoint file."""


@dataclass(frozen=True)
class USEncoderConfig:
    """The US image autoencoder and its training."""

    size: int = 32
    """Side (pixels) the 128x128 B-mode image is average pooled to before encoding."""
    latent_dim: int = 16
    """Length of the encoding."""
    channels: tuple[int, ...] = (8, 16, 32)
    """Channels of the stride-2 conv layers of the encoder (the decoder mirrors them)."""
    epochs: int = 20
    """Passes over the collected images."""
    batch_size: int = 64
    """Minibatch size."""
    learning_rate: float = 1e-3
    """Adam learning rate."""
    seed: int = 0
    """Seed of the weights and the minibatch order."""

    def __post_init__(self) -> None:
        for name, lo in (("size", 8), ("latent_dim", 1), ("epochs", 1), ("batch_size", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"USEncoderConfig.{name} must be an integer >= {lo}, got {v!r}")
        ch = self.channels
        if not (isinstance(ch, tuple) and ch and all(isinstance(c, int) and not isinstance(c, bool) and c >= 1 for c in ch)):
            raise ValueError(f"USEncoderConfig.channels must be a non-empty tuple of integers >= 1, got {ch!r}")
        if self.size % (2 ** len(ch)):
            raise ValueError(f"USEncoderConfig.size {self.size} must be divisible by 2**len(channels) = {2 ** len(ch)}")
        lr = self.learning_rate
        if isinstance(lr, bool) or not (isinstance(lr, (int, float)) and math.isfinite(lr) and 0 < lr <= 1):
            raise ValueError(f"USEncoderConfig.learning_rate must be in (0, 1], got {lr!r}")


def pool(images: np.ndarray, size: int) -> np.ndarray:
    """uint8 images (N, H, W) average pooled to (N, size, size) floats in [0, 1]; H and W must be multiples of size."""
    images = np.asarray(images)
    n, h, w = images.shape
    if h % size or w % size:
        raise ValueError(f"US images of {h}x{w} pixels cannot be pooled to {size}x{size}")
    return images.reshape(n, size, h // size, size, w // size).mean(axis=(2, 4)).astype(np.float32) / 255.0


def _model(cfg: USEncoderConfig):
    import torch
    from torch import nn

    class USAutoencoder(nn.Module):
        """Conv encoder (stride 2 per layer) -> linear latent -> mirrored decoder."""

        def __init__(self) -> None:
            super().__init__()
            layers, c_in = [], 1
            for c in cfg.channels:
                layers += [nn.Conv2d(c_in, c, 4, stride=2, padding=1), nn.ELU()]
                c_in = c
            self.side = cfg.size // 2 ** len(cfg.channels)
            flat = c_in * self.side ** 2
            self.encoder = nn.Sequential(*layers, nn.Flatten(), nn.Linear(flat, cfg.latent_dim))
            ups, chans = [], list(cfg.channels[::-1]) + [1]
            for a, b in zip(chans[:-1], chans[1:]):
                ups += [nn.ConvTranspose2d(a, b, 4, stride=2, padding=1)] + ([nn.ELU()] if b != 1 else [])  # a linear output
            self.expand = nn.Linear(cfg.latent_dim, flat)
            self.decoder = nn.Sequential(*ups)
            self.top = cfg.channels[-1]

        def encode(self, x: "torch.Tensor") -> "torch.Tensor":
            return self.encoder(x)

        def forward(self, x: "torch.Tensor") -> "torch.Tensor":
            z = self.encoder(x)
            return self.decoder(self.expand(z).view(-1, self.top, self.side, self.side))

    torch.manual_seed(cfg.seed)
    return USAutoencoder()


class USEncoder:
    """A trained encoder: ``encode(us_images uint8 (N, 128, 128)) -> (N, latent_dim) float32``."""

    def __init__(self, config: USEncoderConfig, state: dict, image_shape: tuple[int, int], metrics: dict | None = None) -> None:
        import torch

        self.config, self.image_shape, self.metrics = config, tuple(image_shape), dict(metrics or {})
        self.net = _model(config)
        self.net.load_state_dict(state)
        self.net.eval()
        self._torch = torch

    def encode(self, images: np.ndarray) -> np.ndarray:
        images = np.asarray(images)
        if images.shape[1:] != self.image_shape:
            raise ValueError(f"the US encoder was trained on {self.image_shape} images, got {images.shape[1:]}")
        x = self._torch.as_tensor(pool(images, self.config.size))[:, None]
        with self._torch.no_grad():
            return self.net.encode(x).numpy().astype(np.float32)

    def save(self, path: str | Path) -> Path:
        """Write the checkpoint (whole or not at all)."""
        import os

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        self._torch.save({"format": US_FORMAT, "config": {**asdict(self.config), "channels": list(self.config.channels)},
                          "state": self.net.state_dict(), "image_shape": list(self.image_shape), "metrics": self.metrics}, tmp)
        os.replace(tmp, path)
        return path


def load_us_encoder(path: str | Path) -> USEncoder:
    """The encoder saved at `path`; ValueError naming the file if it is missing, corrupt or of another format."""
    import torch

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"US encoder checkpoint {path} is missing (make one with `sonobot train-us`)")
    try:
        data = torch.load(path, map_location="cpu", weights_only=False)
        if data.get("format") != US_FORMAT:
            raise ValueError(f"format {data.get('format')!r} is not {US_FORMAT}")
        cfg = dict(data["config"])
        cfg["channels"] = tuple(cfg["channels"])
        return USEncoder(USEncoderConfig(**cfg), data["state"], tuple(data["image_shape"]), data.get("metrics"))
    except (OSError, KeyError, TypeError, ValueError, RuntimeError, EOFError, AttributeError, pickle.UnpicklingError) as exc:
        raise ValueError(f"US encoder checkpoint {path} is corrupt or not one: {exc}") from None


def collect_us_images(env_options: dict, episodes: int, seed: int, noise_std: float = 2.0, progress: bool = False) -> np.ndarray:
    """The coupled US images (uint8, N x H x W) of `episodes` episodes (seeds seed, seed + 1, ...)
    of the privileged controller driving with Gaussian noise of `noise_std` N per axis on its
    force; only the images are kept."""
    import gymnasium as gym
    from tqdm import tqdm

    import sonobot.env  # noqa: F401  (registers the env ids)
    from sonobot.baselines.scripted import PrivilegedController

    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    env = gym.make("sonobot/UltrasoundScan-v0", **env_options)
    rng = np.random.default_rng(seed)
    bound = float(env.action_space.high[0])
    images = []
    try:
        for e in tqdm(range(episodes), desc="US images", disable=not progress, leave=False):
            ctrl = PrivilegedController()
            _, info = env.reset(seed=seed + e)
            done = False
            while not done:
                action = np.clip(ctrl.act(info) + rng.normal(0.0, noise_std, 3), -bound, bound)
                _, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
                if info["us_coupled"]:
                    images.append(env.unwrapped.us_image.copy())
    finally:
        env.close()
    if not images:
        raise ValueError(f"{episodes} episodes gave no coupled US image: collect more")
    return np.stack(images)


def train_us_encoder(images: np.ndarray, cfg: USEncoderConfig = USEncoderConfig()) -> USEncoder:
    """Fit the autoencoder to `images` (uint8, N x H x W); returns the encoder with its final
    reconstruction MSE and the MSE of predicting every image by the mean image (the floor)."""
    import torch

    torch.set_num_threads(1)
    images = np.asarray(images)
    x = torch.as_tensor(pool(images, cfg.size))[:, None]
    net = _model(cfg)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.learning_rate)
    gen = torch.Generator().manual_seed(cfg.seed)
    for _ in range(cfg.epochs):
        perm = torch.randperm(len(x), generator=gen)
        for i in range(0, len(x), cfg.batch_size):
            batch = x[perm[i : i + cfg.batch_size]]
            loss = torch.mean((net(batch) - batch) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        mse = float(torch.mean((net(x) - x) ** 2))
    floor = float(torch.mean((x - x.mean(dim=0, keepdim=True)) ** 2))
    return USEncoder(cfg, net.state_dict(), images.shape[1:], {"reconstruction_mse": round(mse, 6), "mean_image_mse": round(floor, 6),
                                                              "images": int(len(images))})


# ---------------------------------------------------------------------------- command line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, help="checkpoint file to write (us.pt)")
    parser.add_argument("--episodes", type=int, default=40, help="noisy privileged-controller episodes to collect US images from")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode (episode k: seed + k) and of the training")
    parser.add_argument("--noise-std", type=float, default=2.0, help="noise (N per axis) on the controller's force")
    parser.add_argument("--phantom", default="any", help="phantom name, 'random' or 'any' (default any)")
    parser.add_argument("--motion", default="static", choices=("static", "moving", "breathing", "lifting"))
    parser.add_argument("--max-episode-seconds", type=float, default=None)
    parser.add_argument("--epochs", type=int, default=USEncoderConfig.epochs)
    parser.add_argument("--latent-dim", type=int, default=USEncoderConfig.latent_dim)


def run(args: argparse.Namespace) -> int:
    cfg = USEncoderConfig(epochs=args.epochs, latent_dim=args.latent_dim, seed=args.seed)
    options = {"phantom": args.phantom, "motion": args.motion}
    if args.max_episode_seconds is not None:
        options["max_episode_seconds"] = args.max_episode_seconds
    t0 = time.perf_counter()
    images = collect_us_images(options, args.episodes, args.seed, args.noise_std, progress=True)
    encoder = train_us_encoder(images, cfg)
    encoder.metrics.update(episodes=args.episodes, seed=args.seed, env_options=options, wall_s=round(time.perf_counter() - t0, 1))
    encoder.save(args.out)
    print(f"US encoder on {len(images)} images: reconstruction MSE {encoder.metrics['reconstruction_mse']} "
          f"(mean image: {encoder.metrics['mean_image_mse']}) -> {args.out}")
    return 0
