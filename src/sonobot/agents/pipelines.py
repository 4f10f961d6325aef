"""The four observation pipelines of the paper's Section III-B and their env stacks.

* ``ours``: the SR state [S^I, S^R] (256-D, frozen CAE + reward-prediction encoders) from
  the RGB image alone → MLP policy with three hidden layers;
* ``p1``: the raw RGB image straight into the agent (SB3's CNN policy);
* ``p2``: the CAE latent S^I plus the direct force and US state;
* ``p3``: the CAE latent S^I only;
* ``us`` (ours, not the paper's): the SR state of ``ours`` plus a learned encoding of the US
  image (a frozen autoencoder, :mod:`sonobot.representation.us`) and the measured F/T force.

Every stack rescales the action to [-1, 1] (SB3's recommendation; the env's bounds are kept
in the run config) and records per-episode success and mean contact force for the curves.
The vector pipelines can add a short memory (``history``, :class:`HistoryObservation`): the
last observations and the agent's own last actions, still nothing the camera does not show.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

PIPELINES: dict[str, str] = {
    "ours": "SR state [S^I, S^R] (256) -> MLP",
    "p1": "raw RGB -> CNN",
    "p2": "S^I (128) + force + US state -> MLP",
    "p3": "S^I (128) -> MLP",
    "us": "SR state [S^I, S^R] (256) + US image encoding + F/T force -> MLP",
}
ENV_ID = "sonobot/UltrasoundScan-v0"
FORCE_SCALE = 15.0
"""Force features of p2 are divided by this (N), the action bound."""


WORKER_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_workers() -> None:
    """Make environment worker processes started from now on use one BLAS/OpenMP thread.

    Each env step does small matrix products (ultrasound PSF); with the default threads per
    process, K workers on K cores oversubscribe and spin (measured: 2 workers gave 0.46x one
    process). Spawned workers read these variables when they import numpy."""
    import os

    for var in WORKER_THREAD_VARS:
        os.environ[var] = "1"


def needs_sr(pipeline: str) -> bool:
    """Whether the pipeline needs a state-representation checkpoint."""
    return pipeline != "p1"


def needs_us(pipeline: str) -> bool:
    """Whether the pipeline needs a US image encoder checkpoint (``sonobot train-us``)."""
    return pipeline == "us"


class USObservation(gym.Wrapper):
    """A vector observation with the encoding of the probe's US image (a frozen
    :class:`~sonobot.representation.us.USEncoder`; zeros-image encoding without contact, as the
    machine shows a black image) and the measured F/T force (N / FORCE_SCALE) appended. The US
    image is the probe's own sensor output (``env.unwrapped.us_image``), the force the top-level
    info's ``contact_force``: nothing privileged."""

    def __init__(self, env: gym.Env, encoder: Any) -> None:
        super().__init__(env)
        from sonobot.representation.us import USEncoder, load_us_encoder

        self.encoder = encoder if isinstance(encoder, USEncoder) else load_us_encoder(encoder)
        space = env.observation_space
        if not (isinstance(space, spaces.Box) and len(space.shape) == 1):
            raise ValueError(f"USObservation needs a 1-D Box observation, got {space}")
        n = space.shape[0] + self.encoder.config.latent_dim + 3
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float32)

    def _obs(self, obs, info: dict) -> np.ndarray:
        z = self.encoder.encode(self.env.unwrapped.us_image[None])[0]
        force = np.asarray(info["contact_force"], np.float32) / FORCE_SCALE
        return np.concatenate([np.asarray(obs, np.float32), z, force]).astype(np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._obs(obs, info), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._obs(obs, info), reward, terminated, truncated, info


class EpisodeStats(gym.Wrapper):
    """Adds ``episode_success`` and ``episode_force_mean`` (N, over steps with a coupled US
    image) to the info of the last step of an episode, for the learning curves."""

    def reset(self, **kw):
        self._forces: list[float] = []
        self._success = False
        return self.env.reset(**kw)

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        if info.get("us_coupled"):
            self._forces.append(float(info["normal_force"]))
        self._success |= bool(info.get("is_success"))
        if term or trunc:
            info = dict(info, episode_success=float(self._success),
                        episode_force_mean=float(np.mean(self._forces)) if self._forces else 0.0)
        return obs, r, term, trunc, info


class LatentObservation(gym.ObservationWrapper):
    """The image latent S^I of the SR checkpoint (p3), optionally with the env's direct
    force (N / FORCE_SCALE) and US state appended (p2, needs obs_mode="rgb_force_us")."""

    def __init__(self, env: gym.Env, checkpoint: Any, with_force_us: bool) -> None:
        super().__init__(env)
        from sonobot.representation.checkpoint import as_sr_model

        self.with_force_us = with_force_us
        image_space = env.observation_space["image"] if with_force_us else env.observation_space
        model = as_sr_model(checkpoint, image_size=int(image_space.shape[0]))
        self.encoder = model.state_encoder()
        self.latent_dim = self.encoder.state_dim // 2
        extra = 3 + env.observation_space["us"].shape[0] if with_force_us else 0
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self.latent_dim + extra,), dtype=np.float32)

    def observation(self, observation):
        from sonobot.representation.wrapper import encode_images

        image = observation["image"] if self.with_force_us else observation
        z = encode_images(self.encoder, image[None])[0, : self.latent_dim]
        if not self.with_force_us:
            return z.astype(np.float32)
        return np.concatenate([z, observation["force"] / FORCE_SCALE, observation["us"]]).astype(np.float32)


MAX_HISTORY = 8
"""Most past steps :class:`HistoryObservation` keeps."""


def _check_history_length(history: int) -> None:
    if not isinstance(history, int) or isinstance(history, bool) or not 0 <= history <= MAX_HISTORY:
        raise ValueError(f"history must be an integer in [0, {MAX_HISTORY}], got {history!r}")


def check_history(pipeline: str, history: int) -> None:
    """ValueError unless `history` is a valid memory length for `pipeline` (p1 has none)."""
    _check_history_length(history)
    if history and pipeline == "p1":
        raise ValueError("history needs a vector observation: pipeline 'p1' (raw image) has none")


class HistoryObservation(gym.Wrapper):
    """A vector observation with the last `history` observations and actions appended:
    ``[o_t, o_{t-1}, ..., o_{t-h}, a_{t-1}, ..., a_{t-h}]`` (float32; after a reset the past
    observations repeat the first one and the past actions are zero).

    The actions are the agent's own (as the env stack receives them): with F2D the last
    commanded forces, from which the policy can keep an integral of its own, e.g. press a
    little harder each step while the image stays poor, as the privileged controller does.

    >>> import numpy as np, gymnasium as gym
    >>> class Count(gym.Env):
    ...     observation_space = gym.spaces.Box(-9, 9, (1,), np.float32)
    ...     action_space = gym.spaces.Box(-1, 1, (2,), np.float32)
    ...     def reset(self, *, seed=None, options=None):
    ...         self.t = 0
    ...         return np.zeros(1, np.float32), {}
    ...     def step(self, action):
    ...         self.t += 1
    ...         return np.full(1, self.t, np.float32), 0.0, False, False, {}
    >>> env = HistoryObservation(Count(), history=2)
    >>> env.reset()[0].tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    >>> env.step(np.array([0.5, -0.5]))[0].tolist()
    [1.0, 0.0, 0.0, 0.5, -0.5, 0.0, 0.0]
    """

    def __init__(self, env: gym.Env, history: int) -> None:
        super().__init__(env)
        obs_space, act_space = env.observation_space, env.action_space
        if not (isinstance(obs_space, spaces.Box) and len(obs_space.shape) == 1):
            raise ValueError(f"HistoryObservation needs a 1-D Box observation, got {obs_space}")
        if not (isinstance(act_space, spaces.Box) and len(act_space.shape) == 1):
            raise ValueError(f"HistoryObservation needs a 1-D Box action, got {act_space}")
        _check_history_length(history)
        self.history = history
        self._obs_dim, self._act_dim = obs_space.shape[0], act_space.shape[0]
        lo = np.concatenate([np.tile(obs_space.low, history + 1), np.tile(act_space.low, history)])
        hi = np.concatenate([np.tile(obs_space.high, history + 1), np.tile(act_space.high, history)])
        self.observation_space = spaces.Box(lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32)
        self._observations = np.zeros((history + 1, self._obs_dim), np.float32)
        self._actions = np.zeros((history, self._act_dim), np.float32)

    def _stacked(self) -> np.ndarray:
        return np.concatenate([self._observations.ravel(), self._actions.ravel()])

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._observations[:] = obs
        self._actions[:] = 0.0
        return self._stacked(), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._observations[1:] = self._observations[:-1].copy()
        self._observations[0] = obs
        if self.history:
            self._actions[1:] = self._actions[:-1].copy()
            self._actions[0] = np.asarray(action, np.float32).reshape(self._act_dim)
        return self._stacked(), reward, terminated, truncated, info


def make_env(pipeline: str, env_options: dict, sr_checkpoint: str | None, render_mode: str | None = None,
             history: int = 0, encode: bool = True, us_encoder: str | None = None) -> gym.Env:
    """One environment with the pipeline's observation stack (not yet vectorized); `history`
    past steps appended to the observation (:class:`HistoryObservation`; 0 = none). `encode`
    False leaves ``ours``'s camera frames unencoded, for a VecEnv wrapper that encodes several
    envs' frames in one batch (:class:`~sonobot.representation.wrapper.SRStateVecEnv`);
    `us_encoder`: the US encoder checkpoint of pipeline ``us``."""
    import sonobot.env  # noqa: F401

    if pipeline not in PIPELINES:
        raise ValueError(f"pipeline must be one of {sorted(PIPELINES)}, got {pipeline!r}")
    check_history(pipeline, history)
    if needs_sr(pipeline) and not sr_checkpoint:
        raise ValueError(f"pipeline {pipeline!r} needs a state-representation checkpoint (--sr CKPT from `sonobot train-sr`)")
    if needs_us(pipeline) and not us_encoder:
        raise ValueError(f"pipeline {pipeline!r} needs a US image encoder checkpoint (--us-encoder CKPT from `sonobot train-us`)")
    options = dict(env_options)
    options["obs_mode"] = "rgb_force_us" if pipeline == "p2" else "rgb"
    env = gym.make(ENV_ID, render_mode=render_mode, **options)
    env = EpisodeStats(env)
    n = env.action_space.shape[0]
    env = gym.wrappers.RescaleAction(env, np.full(n, -1.0, np.float32), np.full(n, 1.0, np.float32))
    if pipeline == "ours" and not encode:
        if history:
            raise ValueError("make_env: encode=False needs history 0 (the history would stack unencoded frames)")
    elif pipeline in ("ours", "us"):
        from sonobot.representation.wrapper import SRStateWrapper

        env = SRStateWrapper(env, sr_checkpoint)
        if pipeline == "us":
            env = USObservation(env, us_encoder)
    elif pipeline in ("p2", "p3"):
        env = LatentObservation(env, sr_checkpoint, with_force_us=pipeline == "p2")
    if history:
        env = HistoryObservation(env, history)
    return env
