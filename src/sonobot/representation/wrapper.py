"""The 256-D state S_t = [S^I_t, S^R_t] for the agent, three ways:

:class:`SRStateWrapper`
    A Gymnasium observation wrapper: the env's uint8 (H, W, 3) camera image becomes a
    float32 (256,) vector, encoded once per step. Preferred for PPO: the rollout buffer
    then stores 1 KiB states instead of 48 KiB images, and the frozen encoders run once per
    frame instead of once per frame and optimisation epoch.
:class:`SRStateVecEnv`
    The same for an SB3 ``VecEnv`` (e.g. ``SubprocVecEnv`` of raw image envs): the frames
    of all envs are encoded in one batch, which costs less per frame than one by one
    (see ``timing.state_encoder`` of the training report).
:class:`SRFeaturesExtractor`
    An SB3 ``BaseFeaturesExtractor`` for policies that take the raw image observation
    (``policy_kwargs=dict(features_extractor_class=SRFeaturesExtractor,
    features_extractor_kwargs=dict(checkpoint="sr.pt"))``). Its encoders are frozen
    (no gradients), so PPO trains only the policy and value heads.

Either way the agent sees only what comes from the RGB image.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from sonobot.representation.checkpoint import SRCheckpoint, as_sr_model
from sonobot.representation.models import SRModel, StateEncoder

CheckpointLike = str | Path | SRCheckpoint | SRModel
"""A checkpoint path, a loaded :class:`SRCheckpoint`, or an :class:`SRModel`."""


def state_space(dim: int) -> spaces.Box:
    """The observation space of the SR state: unbounded float32 (dim,)."""
    return spaces.Box(-np.inf, np.inf, shape=(dim,), dtype=np.float32)


def _image_side(space: gym.Space, layout: str) -> int:
    """The square side of an RGB image space in `layout` ("hwc" or "chw"), or ValueError."""
    shape = getattr(space, "shape", None)
    ok = isinstance(space, spaces.Box) and shape is not None and len(shape) == 3
    if ok:
        h, w, c = shape if layout == "hwc" else (shape[1], shape[2], shape[0])
        ok = c == 3 and h == w
    if not ok:
        want = "(S, S, 3)" if layout == "hwc" else "(3, S, S)"
        raise ValueError(f"observation_space must be a Box RGB image of shape {want}, got {space}")
    return int(h)


def _encoder_for(space: gym.Space, checkpoint: CheckpointLike) -> StateEncoder:
    """The frozen state encoder for uint8 (S, S, 3) image observations of `space`."""
    side = _image_side(space, "hwc")
    if space.dtype != np.uint8:
        raise ValueError(f"observation_space must hold uint8 images, got dtype {space.dtype}")
    return as_sr_model(checkpoint, image_size=side).state_encoder()


def encode_images(encoder: StateEncoder, images: np.ndarray) -> np.ndarray:
    """uint8 (N, H, W, 3) camera images -> float32 (N, state_dim) states."""
    batch = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2)
    return encoder(batch).numpy()


class SRStateWrapper(gym.ObservationWrapper):
    """Replace the camera image by the SR state S_t (float32, shape (2 * latent_dim,)).

    >>> import numpy as np, gymnasium as gym
    >>> from sonobot.representation.config import SRModelConfig
    >>> class Cam(gym.Env):
    ...     observation_space = gym.spaces.Box(0, 255, (32, 32, 3), np.uint8)
    ...     action_space = gym.spaces.Box(-1, 1, (3,), np.float32)
    ...     def reset(self, *, seed=None, options=None):
    ...         return self.observation_space.sample(), {}
    >>> env = SRStateWrapper(Cam(), SRModel(SRModelConfig(image_size=32, model_size=16, channels=(4, 4, 4))))
    >>> env.observation_space.shape, env.reset()[0].dtype
    ((256,), dtype('float32'))
    """

    def __init__(self, env: gym.Env, checkpoint: CheckpointLike) -> None:
        super().__init__(env)
        self.encoder = _encoder_for(env.observation_space, checkpoint)
        self.observation_space = state_space(self.encoder.state_dim)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return encode_images(self.encoder, observation[None])[0]


class SRStateVecEnv(VecEnvWrapper):
    """SB3 VecEnv wrapper: (n_envs, H, W, 3) uint8 frames -> (n_envs, state_dim) states, in
    one batch; ``infos[i]["terminal_observation"]`` (used to bootstrap truncated episodes)
    is encoded too, in the same batch."""

    def __init__(self, venv: VecEnv, checkpoint: CheckpointLike) -> None:
        self.encoder = _encoder_for(venv.observation_space, checkpoint)
        super().__init__(venv, observation_space=state_space(self.encoder.state_dim))

    def reset(self) -> np.ndarray:
        return encode_images(self.encoder, self.venv.reset())

    def step_wait(self):
        observations, rewards, dones, infos = self.venv.step_wait()
        terminal = [i for i, info in enumerate(infos) if "terminal_observation" in info]
        frames = np.concatenate([observations, np.stack([infos[i]["terminal_observation"] for i in terminal])]) if terminal else observations
        states = encode_images(self.encoder, frames)
        for k, i in enumerate(terminal):
            infos[i]["terminal_observation"] = states[len(observations) + k]
        return states[: len(observations)], rewards, dones, infos


class SRFeaturesExtractor(BaseFeaturesExtractor):
    """SB3 features extractor: image observations -> the SR state (frozen encoders).

    SB3 hands image observations over channels-first (its ``VecTransposeImage``) and, with
    the policy's default ``normalize_images=True``, divided by 255: set
    ``images_normalized=False`` if the policy is built with ``normalize_images=False``.
    A channels-last observation space is accepted too.
    """

    def __init__(self, observation_space: spaces.Box, checkpoint: CheckpointLike, images_normalized: bool = True) -> None:
        shape = getattr(observation_space, "shape", None) or ()
        self.channels_last = len(shape) == 3 and shape[-1] == 3 and shape[0] != 3
        side = _image_side(observation_space, "hwc" if self.channels_last else "chw")
        encoder = as_sr_model(checkpoint, image_size=side).state_encoder()
        dummy = torch.zeros(1, 3, side, side)
        super().__init__(observation_space, features_dim=int(encoder(dummy).shape[1]))
        self.encoder = encoder
        self.scale = 255.0 if images_normalized else 1.0

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        x = observations.permute(0, 3, 1, 2) if self.channels_last else observations
        return self.encoder(x * self.scale)

    def train(self, mode: bool = True) -> SRFeaturesExtractor:
        """The encoders stay in eval mode whatever SB3 asks."""
        super().train(mode)
        self.encoder.eval()
        return self

    def apply(self, fn) -> SRFeaturesExtractor:
        """Skip the pretrained encoders: SB3 policies (``ortho_init=True``, the default)
        re-initialize every layer of the features extractor through ``apply``, which would
        erase the trained weights."""
        fn(self)
        return self
