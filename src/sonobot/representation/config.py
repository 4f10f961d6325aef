"""Settings of the state-representation (SR) model: architecture, training, collection.

Every dataclass here is frozen, validates itself (a bad value raises ``ValueError`` naming
the field) and round-trips through plain dicts (:func:`config_to_dict` /
:func:`config_from_dict`), which is how a checkpoint and a dataset manifest store them.

>>> cfg = SRModelConfig()
>>> cfg.state_dim, cfg.downsample, cfg.grid
(256, 2, 8)
>>> config_from_dict(SRModelConfig, config_to_dict(cfg)) == cfg
True
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, TypeVar

ACTIVATIONS: tuple[str, ...] = ("relu", "leaky_relu", "elu")
"""Allowed activations. All are monotone non-decreasing, so they commute with max-pooling:
act(maxpool(x)) == maxpool(act(x)). The encoder applies the activation after the pooling,
on a quarter of the values (see :class:`sonobot.representation.models.ConvBlock`)."""

PRECISIONS: tuple[str, ...] = ("auto", "fp32", "bf16")
"""Training arithmetic: "bf16" autocasts convolutions to bfloat16 (fast on CPUs with AMX /
AVX512-BF16), "fp32" never does, "auto" uses bf16 where the CPU supports it natively."""

REWARD_LOSSES: tuple[str, ...] = ("mse", "huber")
"""Loss of the reward predictor on the normalized reward."""

REWARD_TARGETS: tuple[str, ...] = ("dense", "full")
"""What the reward predictor learns: "full" is the env's reward R_t, "dense" is R_t without
its one-off safety-penalty term (see :attr:`SRTrainConfig.reward_target`)."""

C = TypeVar("C")


def _check(ok: bool, owner: str, name: str, requirement: str, value: Any) -> None:
    if not ok:
        raise ValueError(f"{owner}.{name} must be {requirement}, got {value!r}")


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_int(owner: str, name: str, value: Any, lo: int, hi: int) -> None:
    _check(_is_int(value) and lo <= value <= hi, owner, name, f"an integer in [{lo}, {hi}]", value)


def _check_float(owner: str, name: str, value: Any, lo: float, hi: float, *, open_lo: bool = False) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value > lo if open_lo else value >= lo) and value <= hi
    _check(ok, owner, name, f"a number in {'(' if open_lo else '['}{lo}, {hi}]", value)


def _check_choice(owner: str, name: str, value: Any, allowed: tuple[str, ...]) -> None:
    _check(value in allowed, owner, name, f"one of {allowed}", value)


@dataclass(frozen=True)
class SRModelConfig:
    """Architecture of the SR model (paper Section II-B, Fig. 2)."""

    image_size: int = 128
    """Side (pixels) of the square RGB camera image the model accepts (the env's
    ``image_size``); a checkpoint refuses an env with another size."""
    model_size: int = 64
    """Side (pixels) at which the networks run: the input is area-averaged (mean over
    ``downsample`` × ``downsample`` blocks) from ``image_size`` to this size first. 64 keeps
    training on 100k frames within the 2-core budget; 128 runs the paper's resolution at
    ~4x the cost. Must divide ``image_size`` and be a multiple of 8 (three 2x poolings)."""
    channels: tuple[int, int, int] = (16, 32, 32)
    """Output channels of the three convolution layers of each encoder; the decoder mirrors
    them. 32 in the third layer (not 64) halves the flattened feature map the latent layers
    read (2048 inputs), their largest cost per frame at batch 1: the state encoder's
    single-frame time falls from ~1.05 to ~0.8 ms with the held-out reward R² above 0.8
    (docs/results.md "State representation", docs/performance.md "State encoder").
    Checkpoints store their own channels, so older (16, 32, 64) models load unchanged."""
    kernel_size: int = 3
    """Side of the (odd, same-padded) convolution kernels."""
    latent_dim: int = 128
    """Size of each latent: S^I (autoencoder) and S^R (reward encoder); the state is 2x this."""
    reward_hidden: tuple[int, int] = (128, 64)
    """Widths of the first two of the reward predictor's three fully connected layers (the
    third outputs the normalized reward)."""
    activation: str = "relu"
    """Activation after every layer but the outputs; one of :data:`ACTIVATIONS`."""
    keypoints: int = 0
    """Spatial-softmax keypoints per encoder (Levine et al., deep spatial autoencoders). 0
    (default) is the paper's encoder: three conv blocks, flatten, linear. K > 0 adds a
    branch on the first block's feature map (``model_size`` / 2 per side, before the later
    poolings): two convolutions to K maps, each reduced by a softmax over its pixels to the
    expected (x, y) image coordinates, in [-1, 1]; the 2K coordinates join the flattened
    features in front of the latent layer. The coordinates are sub-pixel by construction,
    where the flattened map after three max-poolings holds positions only to its 8-pixel
    cells; the state stays ``2 * latent_dim``."""

    def __post_init__(self) -> None:
        o = "SRModelConfig"
        _check_int(o, "image_size", self.image_size, 16, 512)
        _check_int(o, "model_size", self.model_size, 8, 512)
        _check(self.model_size % 8 == 0, o, "model_size", "a multiple of 8", self.model_size)
        _check(self.image_size % self.model_size == 0, o, "model_size", f"a divisor of image_size={self.image_size}", self.model_size)
        _check(len(self.channels) == 3 and all(_is_int(c) and 1 <= c <= 1024 for c in self.channels), o, "channels", "three integers in [1, 1024]", self.channels)
        _check(_is_int(self.kernel_size) and self.kernel_size % 2 == 1 and 1 <= self.kernel_size <= 9, o, "kernel_size", "an odd integer in [1, 9]", self.kernel_size)
        _check_int(o, "latent_dim", self.latent_dim, 1, 4096)
        _check(len(self.reward_hidden) == 2 and all(_is_int(c) and 1 <= c <= 4096 for c in self.reward_hidden), o, "reward_hidden", "two integers in [1, 4096]", self.reward_hidden)
        _check_choice(o, "activation", self.activation, ACTIVATIONS)
        _check_int(o, "keypoints", self.keypoints, 0, 256)

    @property
    def downsample(self) -> int:
        """Area-downsampling factor from ``image_size`` to ``model_size``."""
        return self.image_size // self.model_size

    @property
    def grid(self) -> int:
        """Side of the last feature map (``model_size`` after three 2x poolings)."""
        return self.model_size // 8

    @property
    def state_dim(self) -> int:
        """Size of the state S_t = [S^I_t, S^R_t]."""
        return 2 * self.latent_dim


@dataclass(frozen=True)
class SRTrainConfig:
    """How ``sonobot train-sr`` fits the autoencoder and the reward predictor (jointly)."""

    epochs: int = 5
    """Passes over the training transitions (5 keeps 100k frames within ~20 min on 2 busy
    cores, see the module docs of :mod:`sonobot.representation.train`)."""
    batch_size: int = 128
    """Transitions per optimizer step (the batch holds their frames, each encoded once)."""
    segment_length: int = 8
    """Transitions per contiguous piece of an episode in a batch: a segment of L transitions
    needs only L + 1 frames, so I_t and I_{t+1} are encoded once each, not twice."""
    learning_rate: float = 1e-3
    """Adam step size."""
    weight_decay: float = 0.0
    """Adam L2 penalty."""
    reward_target: str = "dense"
    """One of :data:`REWARD_TARGETS`. "dense" (default) drops the −50 safety penalty: it
    hits ~0.1% of transitions (the probe sliding off the phantom to the table), ~25 std
    below the mean, so under MSE those few events are most of the loss and training chases
    them (with "full" on 100k frames the predictor reached R² 0.39 even on its own training
    episodes). The paper motivates S^R by the positive terms (US coupling, lesion
    similarity, contact), which "dense" keeps; the safety stop still reaches the agent
    through the penalty and the termination. "full" is the paper's literal target; the
    report gives R² against both."""
    reward_loss: str = "mse"
    """Loss on the normalized reward; one of :data:`REWARD_LOSSES`."""
    reward_weight: float = 1.0
    """Weight of the reward loss relative to the reconstruction BCE (mean per pixel)."""
    val_fraction: float = 0.1
    """Fraction of episodes (not frames) held out for validation and for the report."""
    seed: int = 0
    """Seed of the split, the initial weights and the batch order."""
    precision: str = "auto"
    """Training arithmetic; one of :data:`PRECISIONS`."""
    threads: int = 1
    """Torch CPU threads; 0 keeps torch's default (all cores). One by default: on this
    2-core machine shared with other jobs, 2 threads trained ~7x slower than 1 (OpenMP
    threads wait for each other on busy cores), while on an idle machine they would gain
    at most ~2x."""
    max_minutes: float = 0.0
    """Stop training after this many minutes (wall clock), 0 for no limit; the report still
    runs on what was trained."""
    offset_weight: float = 0.0
    """Weight of an auxiliary loss beside the reward loss: a linear read-out of S^R (the
    reward encoder's latent) predicts the probe's offset from the target (the dataset's
    ``probe_offset``, clipped to ±``offset_clip`` per axis and divided by it) under MSE.
    0 (default) is the paper's SR: reconstruction and reward only. The reward already
    supervises S^R with the true probe-target distance (R_distance, Eq. 6), but a distance
    has no direction, and the reconstruction gives a 40 mm probe in a 128-px view (3.6 mm
    per pixel, 7 mm at the 64-px model input) little weight; the offset makes S^R carry
    where the target is from the probe. Like the reward, it comes from the simulator in
    training only: the read-out is dropped and the agent still sees only S^I and S^R of the
    RGB image. Needs data collected with the offset recorded (``sonobot collect`` since
    session 8)."""
    offset_clip: float = 0.05
    """Per-axis clip (m) of the offset target: precision near the target is what the agent
    needs, so offsets farther than this do not dominate the loss (within ±5 cm the probe is
    over the phantom)."""
    yaw_weight: float = 0.0
    """Weight of a second auxiliary loss on the same read-out of S^R: it also predicts the
    phantom's yaw ψ as (sin kψ, cos kψ) (the dataset's ``yaw_feature``, k the shape's order of
    symmetry about z), under MSE, on the frames where the yaw can be seen (not the dome). 0
    (default) leaves it out. Where the lesion lies off the phantom's centre, the yaw moves it
    sideways (20 mm × sin ψ on phantoms 1 and 2, whose yaw is drawn in ±20°), and with the
    phantoms squared to the table a policy on the offset SR images phantom 2 in 93-97% of
    the episodes instead of 80-87% (docs/results.md, Table I). With the loss the state
    carries the yaw (2.5° RMS from a linear probe, against 6.1° without) and the policy's
    success on phantom 2 no longer depends on the yaw, but it did not rise (same section).
    Training only, like the offset; needs data collected with the yaw recorded (``sonobot
    collect`` since session 9)."""
    keep_best: bool = True
    """End with the weights of the epoch with the lowest validation loss (BCE + reward_weight ×
    reward loss on the held-out episodes), not those of the last epoch: the reward predictor
    can overfit in later epochs (measured: held-out reward loss 0.137 after epoch 4, 0.217
    after epoch 5 on 110k frames)."""

    def __post_init__(self) -> None:
        o = "SRTrainConfig"
        _check_int(o, "epochs", self.epochs, 1, 100_000)
        _check_int(o, "batch_size", self.batch_size, 2, 65_536)
        _check_int(o, "segment_length", self.segment_length, 1, 4096)
        _check_float(o, "learning_rate", self.learning_rate, 0.0, 10.0, open_lo=True)
        _check_float(o, "weight_decay", self.weight_decay, 0.0, 10.0)
        _check_choice(o, "reward_target", self.reward_target, REWARD_TARGETS)
        _check_choice(o, "reward_loss", self.reward_loss, REWARD_LOSSES)
        _check_float(o, "reward_weight", self.reward_weight, 0.0, 1e6)
        _check_float(o, "val_fraction", self.val_fraction, 0.0, 0.9, open_lo=True)
        _check_int(o, "seed", self.seed, 0, 2**63 - 1)
        _check_choice(o, "precision", self.precision, PRECISIONS)
        _check_int(o, "threads", self.threads, 0, 1024)
        _check_float(o, "max_minutes", self.max_minutes, 0.0, 1e6)
        _check_float(o, "offset_weight", self.offset_weight, 0.0, 1e6)
        _check_float(o, "offset_clip", self.offset_clip, 0.0, 10.0, open_lo=True)
        _check_float(o, "yaw_weight", self.yaw_weight, 0.0, 1e6)
        if not isinstance(self.keep_best, bool):
            raise ValueError(f"{o}.keep_best must be True or False, got {self.keep_best!r}")


@dataclass(frozen=True)
class CollectConfig:
    """What ``sonobot collect`` rolls out. A dataset folder records it in its manifest, and a
    resumed collection must ask for the same (``episodes`` may grow)."""

    episodes: int = 100
    """Episodes to collect (episode ids 0 .. episodes-1)."""
    episodes_per_chunk: int = 5
    """Episodes per chunk file: the unit of work of a worker and of resumption."""
    env_id: str = "sonobot/UltrasoundScan-v0"
    """Gymnasium id; the env must emit RGB images (obs_mode "rgb") and the info keys listed
    in :mod:`sonobot.representation.dataset`."""
    env_options: dict[str, Any] = field(default_factory=dict)
    """Keyword options for ``gym.make`` (e.g. phantom, image_size, max_episode_seconds)."""
    policy_mix: dict[str, float] = field(default_factory=lambda: {"random": 0.2, "press": 0.2, "privileged": 0.4, "epsilon": 0.2})
    """Policy kind -> weight; each episode draws one kind with these probabilities (see
    :mod:`sonobot.representation.policies` for the kinds and why this mix)."""
    noise_std: tuple[float, float] = (0.5, 4.0)
    """Range (N) of the per-episode std of the Gaussian noise on the privileged controller's
    force command (drawn uniformly per episode)."""
    seed: int = 0
    """Master seed: episode e is reset and driven from seeds derived from (seed, e) alone, so
    any chunk can be recollected identically, in any order, by any worker."""

    def __post_init__(self) -> None:
        o = "CollectConfig"
        _check_int(o, "episodes", self.episodes, 1, 10_000_000)
        _check_int(o, "episodes_per_chunk", self.episodes_per_chunk, 1, 10_000)
        _check(isinstance(self.env_id, str) and bool(self.env_id), o, "env_id", "a non-empty string", self.env_id)
        _check(isinstance(self.env_options, dict) and all(isinstance(k, str) for k in self.env_options), o, "env_options", "a dict with string keys", self.env_options)
        _check(isinstance(self.policy_mix, dict) and bool(self.policy_mix), o, "policy_mix", "a non-empty dict kind -> weight", self.policy_mix)
        for kind, w in self.policy_mix.items():
            _check_float(o, f"policy_mix[{kind!r}]", w, 0.0, 1e6)
        _check(sum(self.policy_mix.values()) > 0, o, "policy_mix", "weights with a positive sum", self.policy_mix)
        lo_hi = tuple(self.noise_std)
        _check(len(lo_hi) == 2 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in lo_hi) and 0 <= lo_hi[0] <= lo_hi[1] <= 100, o, "noise_std", "(lo, hi) with 0 <= lo <= hi <= 100 N", self.noise_std)
        _check_int(o, "seed", self.seed, 0, 2**63 - 1)

    @property
    def n_chunks(self) -> int:
        """Number of chunk files of the full collection."""
        return -(-self.episodes // self.episodes_per_chunk)

    def chunk_episodes(self, chunk: int) -> range:
        """Episode ids of chunk `chunk` (the last chunk may be shorter)."""
        if not (_is_int(chunk) and 0 <= chunk < self.n_chunks):
            raise ValueError(f"chunk must be an integer in [0, {self.n_chunks}), got {chunk!r}")
        start = chunk * self.episodes_per_chunk
        return range(start, min(start + self.episodes_per_chunk, self.episodes))


def config_to_dict(cfg: Any) -> dict[str, Any]:
    """A dataclass as a dict of plain values (tuples become lists), for JSON and checkpoints."""

    def plain(v: Any) -> Any:
        if isinstance(v, (tuple, list)):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        return v

    return {f.name: plain(getattr(cfg, f.name)) for f in dataclasses.fields(cfg)}


def config_from_dict(cls: type[C], data: dict[str, Any], source: str = "config") -> C:
    """Rebuild `cls` from :func:`config_to_dict` output; unknown keys are refused (named),
    missing keys take the defaults, lists become tuples where the field is a tuple."""
    if not isinstance(data, dict):
        raise ValueError(f"{source}: expected a dict for {cls.__name__}, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ValueError(f"{source}: unknown {cls.__name__} field(s) {unknown}")
    kwargs = {}
    for name, value in data.items():
        is_tuple = str(fields[name].type).startswith("tuple")
        kwargs[name] = tuple(value) if is_tuple and isinstance(value, list) else value
    return cls(**kwargs)
