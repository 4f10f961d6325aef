"""The SR networks (paper Section II-B, Fig. 2): convolutional autoencoder, reward predictor,
and the frozen state encoder S_t = [S^I_t, S^R_t].

Image convention at every boundary: RGB, channels first (N, 3, H, W), values 0..255 (uint8
or float). :meth:`SRModel.model_input` area-averages to ``model_size`` and scales to [0, 1];
the networks see only that.

>>> import torch
>>> model = SRModel(SRModelConfig(image_size=32, model_size=16, channels=(4, 8, 8), latent_dim=6))
>>> images = torch.randint(0, 256, (2, 3, 32, 32), dtype=torch.uint8)
>>> tuple(model.state_encoder()(images).shape)
(2, 12)
"""

from __future__ import annotations

import copy
import statistics
import time
import warnings

import torch
import torch.nn.functional as F
from torch import nn

from sonobot.representation.config import SRModelConfig

ACTIVATION_LAYERS: dict[str, type[nn.Module]] = {"relu": nn.ReLU, "leaky_relu": nn.LeakyReLU, "elu": nn.ELU}
"""Activation name (:data:`sonobot.representation.config.ACTIVATIONS`) -> layer class."""


def area_downsample(images: torch.Tensor, factor: int) -> torch.Tensor:
    """Mean over `factor` x `factor` pixel blocks of float (N, C, H, W) images."""
    return images if factor == 1 else F.avg_pool2d(images, factor)


class ConvBlock(nn.Module):
    """Conv2d (same padding) -> MaxPool2d(2) -> activation.

    The paper's layer is convolution -> activation -> max-pooling; with a monotone
    non-decreasing activation both orders give identical outputs, and pooling first applies
    the activation to a quarter of the values (its forward and backward passes are
    memory-bound on a CPU). After the first convolution the feature maps are switched to
    channels-last, where CPU max-pooling and the later convolutions run several times faster
    (the first convolution, with 3 input channels, is faster channels-first).
    """

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int, activation: str) -> None:
        super().__init__()
        self.conv = nn.Conv2d(in_channels, out_channels, kernel_size, padding=kernel_size // 2)
        self.act = ACTIVATION_LAYERS[activation]()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.conv(x).contiguous(memory_format=torch.channels_last)
        return self.act(F.max_pool2d(x, 2))


def spatial_softmax(maps: torch.Tensor, temperature: torch.Tensor | None = None) -> torch.Tensor:
    """Expected image coordinates of (N, K, H, W) score maps: a softmax over each map's
    pixels (scores divided by `temperature`, if given) weighs the pixel centres, x and y in
    [-1, 1] (left/top to right/bottom). Returns (N, 2K): x_1, y_1, x_2, y_2, ..."""
    n, k, h, w = maps.shape
    scores = maps.float().reshape(n, k, h * w)
    weights = torch.softmax(scores if temperature is None else scores / temperature, dim=2).reshape(n, k, h, w)
    xs = torch.linspace(-1.0, 1.0, w, device=maps.device)
    ys = torch.linspace(-1.0, 1.0, h, device=maps.device)
    ex = (weights.sum(dim=2) * xs).sum(dim=2)
    ey = (weights.sum(dim=3) * ys).sum(dim=2)
    return torch.stack([ex, ey], dim=2).reshape(n, 2 * k)


class KeypointBranch(nn.Module):
    """Feature map (N, C, H, W) -> two convolutions -> K score maps -> :func:`spatial_softmax`
    -> (N, 2K) coordinates (``SRModelConfig.keypoints``)."""

    def __init__(self, in_channels: int, keypoints: int, kernel_size: int, activation: str) -> None:
        super().__init__()
        pad = kernel_size // 2
        self.convs = nn.Sequential(
            nn.Conv2d(in_channels, in_channels, kernel_size, padding=pad),
            ACTIVATION_LAYERS[activation](),
            nn.Conv2d(in_channels, keypoints, kernel_size, padding=pad),
        )
        self.log_temperature = nn.Parameter(torch.zeros(()))
        """Learned: sharper or softer maps."""

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return spatial_softmax(self.convs(features), self.log_temperature.exp())


class ConvEncoder(nn.Module):
    """Three :class:`ConvBlock` -> flatten -> Linear: (N, 3, s, s) in [0, 1] -> (N, latent_dim).

    With ``cfg.keypoints`` > 0 a :class:`KeypointBranch` reads the first block's output and
    its coordinates join the flattened features in front of the Linear layer."""

    def __init__(self, cfg: SRModelConfig) -> None:
        super().__init__()
        c1, c2, c3 = cfg.channels
        k, a = cfg.kernel_size, cfg.activation
        self.blocks = nn.Sequential(ConvBlock(3, c1, k, a), ConvBlock(c1, c2, k, a), ConvBlock(c2, c3, k, a))
        self.keypoints = KeypointBranch(c1, cfg.keypoints, k, a) if cfg.keypoints else None
        self.fc = nn.Linear(c3 * cfg.grid * cfg.grid + 2 * cfg.keypoints, cfg.latent_dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.keypoints is None:
            return self.fc(self.blocks(x).flatten(1))
        first = self.blocks[0](x)
        features = self.blocks[2](self.blocks[1](first)).flatten(1)
        return self.fc(torch.cat([features, self.keypoints(first)], dim=1))


class ConvDecoder(nn.Module):
    """The encoder mirrored: Linear -> three 2x transposed convolutions -> (N, 3, s, s) logits.

    Each ConvTranspose2d(kernel 4, stride 2, padding 1) undoes one pooling and one channel
    change. The output is logits: the sigmoid of the paper's decoder is applied by
    :meth:`ConvAutoencoder.reconstruct`, and folded into the loss in training
    (``binary_cross_entropy_with_logits`` = BCE(sigmoid(.)), but numerically stable).
    """

    def __init__(self, cfg: SRModelConfig) -> None:
        super().__init__()
        c1, c2, c3 = cfg.channels
        act = ACTIVATION_LAYERS[cfg.activation]
        self.shape = (c3, cfg.grid, cfg.grid)
        self.fc = nn.Sequential(nn.Linear(cfg.latent_dim, c3 * cfg.grid * cfg.grid), act())
        self.up = nn.Sequential(
            nn.ConvTranspose2d(c3, c2, 4, stride=2, padding=1),
            act(),
            nn.ConvTranspose2d(c2, c1, 4, stride=2, padding=1),
            act(),
            nn.ConvTranspose2d(c1, 3, 4, stride=2, padding=1),
        )

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return self.up(self.fc(z).view(-1, *self.shape))


class ConvAutoencoder(nn.Module):
    """CAE: S^I = encoder(I); reconstruction = sigmoid(decoder(S^I))."""

    def __init__(self, cfg: SRModelConfig) -> None:
        super().__init__()
        self.encoder = ConvEncoder(cfg)
        self.decoder = ConvDecoder(cfg)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(latent S^I, reconstruction logits) of model inputs `x`."""
        z = self.encoder(x)
        return z, self.decoder(z)

    def reconstruct(self, x: torch.Tensor) -> torch.Tensor:
        """Reconstructed images in [0, 1], shape of `x`."""
        return torch.sigmoid(self.decoder(self.encoder(x)))


class RewardPredictor(nn.Module):
    """S^R = encoder(I) (own weights); R̂_t = head([S^R_t, S^R_{t+1}]) (normalized reward)."""

    def __init__(self, cfg: SRModelConfig) -> None:
        super().__init__()
        h1, h2 = cfg.reward_hidden
        act = ACTIVATION_LAYERS[cfg.activation]
        self.encoder = ConvEncoder(cfg)
        self.head = nn.Sequential(nn.Linear(2 * cfg.latent_dim, h1), act(), nn.Linear(h1, h2), act(), nn.Linear(h2, 1))

    def predict(self, z_t: torch.Tensor, z_next: torch.Tensor) -> torch.Tensor:
        """(N,) normalized reward from the latents of I_t and I_{t+1}."""
        return self.head(torch.cat([z_t, z_next], dim=1)).squeeze(1)

    def forward(self, x_t: torch.Tensor, x_next: torch.Tensor) -> torch.Tensor:
        return self.predict(self.encoder(x_t), self.encoder(x_next))


class StateEncoder(nn.Module):
    """The frozen front of the agent: images (N, 3, H, W), 0..255 -> S_t (N, 2 * latent_dim).

    Holds the two trained encoders (the decoder and the reward head are not needed); it
    turns their gradients off and ``forward`` runs without autograd. Each state component
    is standardized with the mean and std it had over the training frames (stored in the
    checkpoint), so the policy network gets inputs of unit scale.
    """

    def __init__(self, cfg: SRModelConfig, image_encoder: ConvEncoder, reward_encoder: ConvEncoder, state_mean: torch.Tensor, state_std: torch.Tensor) -> None:
        super().__init__()
        self.config = cfg
        self.image_encoder = image_encoder
        self.reward_encoder = reward_encoder
        self.register_buffer("state_mean", state_mean.detach().clone().float())
        self.register_buffer("state_std", state_std.detach().clone().float())
        self.requires_grad_(False)
        self.eval()

    @property
    def state_dim(self) -> int:
        return self.config.state_dim

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            fast = self._fast_path(images)
            if fast is not None:
                return fast(images)
            return self.reference(images)

    def reference(self, images: torch.Tensor) -> torch.Tensor:
        """S_t computed layer by layer as trained (the fast path is checked against this)."""
        with torch.no_grad():
            x = model_input(images, self.config)
            state = torch.cat([self.image_encoder(x), self.reward_encoder(x)], dim=1)
            return (state - self.state_mean) / self.state_std

    def _fast_path(self, images: torch.Tensor):
        """The compiled :class:`FusedStateEncoder` for CPU inputs (built on first use, rebuilt
        after any in-place change of a weight, as ``load_state_dict`` makes, or a ``.to()``),
        or None where it does not apply."""
        check_images(images, self.config)
        if images.device.type != "cpu" or images.shape[0] == 0 or self.state_mean.device.type != "cpu":
            return None
        cache = self.__dict__.get("_fast")
        if cache is not None and all(t._version == v for t, v in zip(cache[0], cache[1])):
            return cache[2]
        tensors = [*self.parameters(), *self.buffers()]
        try:
            versions = [t._version for t in tensors]
        except RuntimeError:  # inference tensors keep no version counter: no safe cache
            return None
        compiled = FusedStateEncoder(self).compiled(images[:1])
        self.__dict__["_fast"] = (tensors, versions, compiled)
        return compiled

    def _apply(self, fn, *args, **kwargs):
        """``.to()``, ``.float()`` and the like swap the weight tensors: drop the fast path."""
        self.__dict__.pop("_fast", None)
        return super()._apply(fn, *args, **kwargs)

    def __getstate__(self) -> dict:
        """Pickles and deep copies leave the compiled fast path behind (rebuilt on first use)."""
        state = self.__dict__.copy()
        state.pop("_fast", None)
        return state


class FusedStateEncoder(nn.Module):
    """The two encoders of a :class:`StateEncoder` as one network, for inference only.

    Same outputs as :meth:`StateEncoder.reference` (to float rounding), fewer and cheaper
    calls: the first convolutions of both encoders share their input and become one
    convolution with both filter sets; the second and third become grouped convolutions
    (groups=2: each half sees only its own encoder's channels); the 1/255 scaling and the
    mean of the area downsampling are folded into the first filters, the state
    standardization into the final linear layers; the two keypoint branches, where the model
    has them, become grouped convolutions too, each 1/temperature folded into its last
    filters. :meth:`compiled` traces it and lets torch
    fold it into oneDNN kernels with pre-packed weights: at batch 1 the plain layers fall
    back to a slow im2col convolution and repack their weights on every call, which made up
    most of the time per frame.
    """

    def __init__(self, encoder: StateEncoder) -> None:
        super().__init__()
        cfg = encoder.config
        a_blocks, b_blocks = encoder.image_encoder.blocks, encoder.reward_encoder.blocks
        self.factor = cfg.downsample
        a, b = a_blocks[0].conv, b_blocks[0].conv
        first = nn.Conv2d(a.in_channels, 2 * a.out_channels, a.kernel_size, padding=a.padding)
        first.weight.data = (torch.cat([a.weight, b.weight]) / (255.0 * self.factor**2)).detach().clone().contiguous()  # inputs arrive as 0..255 block sums
        first.bias.data = torch.cat([a.bias, b.bias]).detach().clone()
        convs = [first] + [_grouped(a.conv, b.conv) for a, b in zip(a_blocks[1:], b_blocks[1:])]
        self.convs = nn.ModuleList(convs)
        self.acts = nn.ModuleList(blk.act for blk in a_blocks)
        self.split = a_blocks[-1].conv.out_channels
        self.keypoints = cfg.keypoints
        if cfg.keypoints:
            branches = (encoder.image_encoder.keypoints, encoder.reward_encoder.keypoints)
            self.keypoint_convs = nn.Sequential(
                _grouped(*(b.convs[0] for b in branches)), branches[0].convs[1], _grouped(*(b.convs[2] for b in branches), scales=[torch.exp(-b.log_temperature) for b in branches]))
        latent = cfg.latent_dim
        self.heads = nn.ModuleList()
        for fc, mean, std in ((encoder.image_encoder.fc, encoder.state_mean[:latent], encoder.state_std[:latent]), (encoder.reward_encoder.fc, encoder.state_mean[latent:], encoder.state_std[latent:])):
            head = nn.Linear(fc.in_features, fc.out_features)
            head.weight.data = (fc.weight / std[:, None]).detach().clone()
            head.bias.data = ((fc.bias - mean) / std).detach().clone()
            self.heads.append(head)
        self.requires_grad_(False)
        self.eval()

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        x = images.float()
        k = self.factor
        if k > 1:  # sum over k x k blocks by strided slices (the 1/k² is in the first filters)
            blocks = [x[:, :, i::k, j::k] for i in range(k) for j in range(k)]
            x = blocks[0]
            for block in blocks[1:]:
                x = x + block
        points = None
        for i, (conv, act) in enumerate(zip(self.convs, self.acts)):
            x = act(F.max_pool2d(conv(x), 2))
            if i == 0 and self.keypoints:
                points = spatial_softmax(self.keypoint_convs(x))  # temperatures folded into the filters
        parts = [x[:, : self.split].flatten(1), x[:, self.split :].flatten(1)]
        if points is not None:
            k2 = 2 * self.keypoints
            parts = [torch.cat([parts[0], points[:, :k2]], dim=1), torch.cat([parts[1], points[:, k2:]], dim=1)]
        return torch.cat([head(part) for head, part in zip(self.heads, parts)], dim=1)

    def compiled(self, example: torch.Tensor):
        """This network traced on `example` and optimized for CPU inference (any batch size
        works afterwards); the eager module where tracing is not possible."""
        try:
            with torch.no_grad(), warnings.catch_warnings():
                # torch marks TorchScript deprecated in favour of torch.compile, which needs
                # a C++ toolchain and tens of seconds per model on a CPU; while it lasts,
                # TorchScript is the cheap way to oneDNN here
                warnings.simplefilter("ignore", DeprecationWarning)
                traced = torch.jit.trace(self, example.float(), check_trace=False)
                return torch.jit.optimize_for_inference(traced.eval())
        except (RuntimeError, AttributeError, torch.jit.Error):
            return self


def _grouped(a: nn.Conv2d, b: nn.Conv2d, scales=(1.0, 1.0)) -> nn.Conv2d:
    """Two same-shaped convolutions as one with groups=2 (each half sees its own input
    channels), the outputs of each multiplied by its scale."""
    conv = nn.Conv2d(2 * a.in_channels, 2 * a.out_channels, a.kernel_size, padding=a.padding, groups=2)
    conv.weight.data = torch.cat([a.weight * scales[0], b.weight * scales[1]]).detach().clone().contiguous()
    conv.bias.data = torch.cat([a.bias * scales[0], b.bias * scales[1]]).detach().clone()
    return conv


def check_images(images: torch.Tensor, cfg: SRModelConfig) -> None:
    """ValueError unless `images` has the shape (N, 3, image_size, image_size)."""
    if images.ndim != 4 or images.shape[1] != 3 or images.shape[2] != cfg.image_size or images.shape[3] != cfg.image_size:
        raise ValueError(f"images must have shape (N, 3, {cfg.image_size}, {cfg.image_size}) (RGB, channels first), got {tuple(images.shape)}")


def model_input(images: torch.Tensor, cfg: SRModelConfig) -> torch.Tensor:
    """(N, 3, image_size, image_size) images, 0..255 -> float (N, 3, s, s) in [0, 1]."""
    check_images(images, cfg)
    return area_downsample(images.float(), cfg.downsample) / 255.0


class SRModel(nn.Module):
    """Autoencoder + reward predictor + the reward normalization, trained jointly."""

    def __init__(self, cfg: SRModelConfig) -> None:
        super().__init__()
        self.config = cfg
        self.autoencoder = ConvAutoencoder(cfg)
        self.reward_model = RewardPredictor(cfg)
        self.register_buffer("reward_mean", torch.zeros((), dtype=torch.float64))
        self.register_buffer("reward_std", torch.ones((), dtype=torch.float64))
        self.register_buffer("state_mean", torch.zeros(cfg.state_dim))
        self.register_buffer("state_std", torch.ones(cfg.state_dim))
        self.to(memory_format=torch.channels_last)

    def set_reward_normalization(self, mean: float, std: float) -> None:
        """R_norm = (R - mean) / std; std must be > 0."""
        if not (torch.isfinite(torch.tensor([mean, std])).all() and std > 0):
            raise ValueError(f"reward normalization needs a finite mean and std > 0, got mean={mean!r}, std={std!r}")
        self.reward_mean.fill_(float(mean))
        self.reward_std.fill_(float(std))

    def set_state_normalization(self, mean: torch.Tensor, std: torch.Tensor) -> None:
        """S_out = (S - mean) / std per component, applied by :meth:`state_encoder`."""
        mean, std = torch.as_tensor(mean, dtype=torch.float32), torch.as_tensor(std, dtype=torch.float32)
        if mean.shape != (self.config.state_dim,) or std.shape != mean.shape or not (torch.isfinite(mean).all() and torch.isfinite(std).all() and (std > 0).all()):
            raise ValueError(f"state normalization needs finite mean and std > 0 of shape ({self.config.state_dim},), got {tuple(mean.shape)} and {tuple(std.shape)}")
        self.state_mean.copy_(mean)
        self.state_std.copy_(std)

    def normalize_reward(self, reward: torch.Tensor) -> torch.Tensor:
        return ((reward.double() - self.reward_mean) / self.reward_std).float()

    def denormalize_reward(self, value: torch.Tensor) -> torch.Tensor:
        return value.double() * self.reward_std + self.reward_mean

    def state_encoder(self) -> StateEncoder:
        """A frozen copy of the two encoders as one module (training this model goes on
        unaffected)."""
        return StateEncoder(self.config, copy.deepcopy(self.autoencoder.encoder), copy.deepcopy(self.reward_model.encoder), self.state_mean, self.state_std)


def measure_state_encoder_ms(encoder: StateEncoder, batch_size: int = 1, repeats: int = 7, number: int = 50) -> float:
    """Median wall time (ms) per frame of ``encoder`` on random uint8 images of the model's
    size, in batches of `batch_size`, with the current torch thread setting. The images are
    laid out as the env hands them over: (N, H, W, 3) memory seen channels-first."""
    size = encoder.config.image_size
    images = torch.randint(0, 256, (batch_size, size, size, 3), dtype=torch.uint8).permute(0, 3, 1, 2)
    number = max(1, number // batch_size)
    encoder(images)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            encoder(images)
        times.append((time.perf_counter() - t0) / (number * batch_size))
    return 1000.0 * statistics.median(times)
