"""The four observation pipelines of the paper's Section III-B and their env stacks.

* ``ours``: the SR state [S^I, S^R] (256-D, frozen CAE + reward-prediction encoders) from
  the RGB image alone → MLP policy with three hidden layers;
* ``p1``: the raw RGB image straight into the agent (SB3's CNN policy);
* ``p2``: the CAE latent S^I plus the direct force and US state;
* ``p3``: the CAE latent S^I only.

Every stack rescales the action to [-1, 1] (SB3's recommendation; the env's bounds are kept
in the run config) and records per-episode success and mean contact force for the curves.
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


def make_env(pipeline: str, env_options: dict, sr_checkpoint: str | None, render_mode: str | None = None) -> gym.Env:
    """One environment with the pipeline's observation stack (not yet vectorized)."""
    import sonobot.env  # noqa: F401

    if pipeline not in PIPELINES:
        raise ValueError(f"pipeline must be one of {sorted(PIPELINES)}, got {pipeline!r}")
    if needs_sr(pipeline) and not sr_checkpoint:
        raise ValueError(f"pipeline {pipeline!r} needs a state-representation checkpoint (--sr CKPT from `sonobot train-sr`)")
    options = dict(env_options)
    options["obs_mode"] = "rgb_force_us" if pipeline == "p2" else "rgb"
    env = gym.make(ENV_ID, render_mode=render_mode, **options)
    env = EpisodeStats(env)
    n = env.action_space.shape[0]
    env = gym.wrappers.RescaleAction(env, np.full(n, -1.0, np.float32), np.full(n, 1.0, np.float32))
    if pipeline == "ours":
        from sonobot.representation.wrapper import SRStateWrapper

        env = SRStateWrapper(env, sr_checkpoint)
    elif pipeline in ("p2", "p3"):
        env = LatentObservation(env, sr_checkpoint, with_force_us=pipeline == "p2")
    return env
