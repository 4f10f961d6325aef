"""A sim-trained policy (``sonobot train`` checkpoint, ensemble, or shipped name) on real observations.

The policy's own env stack (:meth:`TrainedPolicy.make_env`: episode statistics, action
rescaling, the SR encoder or latent, history) is built as in the simulator, and the
simulated scan env at its bottom is swapped for :class:`RealObservationEnv`, which serves
the frame and measurements of the current agent step. So the real camera image goes
through exactly the wrappers the policy was trained behind, and nothing is re-implemented:
the encoded observation and the action are those the policy would give the same image in
simulation (tested). The action comes back in the env's units (N for F2D, m for D2F, world
frame) for the loop's velocity law.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import gymnasium as gym
import numpy as np

CONTACT_FORCE_N = 1.0
"""Normal force (N) above which the probe counts as in contact (``info["in_contact"]``)."""
COUPLED_GRAY = 8
"""A US column whose mean gray level exceeds this counts as coupled (``us`` state of p2)."""


class RealObservationEnv(gym.Env):
    """The bottom of a policy's env stack on the real robot: :meth:`step` applies nothing
    (the loop does) and returns the observation and info last given to :meth:`set`."""

    metadata = {"render_modes": []}

    def __init__(self, observation_space: gym.Space, action_space: gym.Space) -> None:
        self.observation_space, self.action_space = observation_space, action_space
        self._obs = self._info = None
        self.us_image: np.ndarray | None = None
        """The current US frame, uint8 gray: what a us pipeline's
        :class:`~sonobot.agents.pipelines.USObservation` reads as the sim env's ``us_image``."""

    def set(self, obs, info: dict, us_image: np.ndarray | None = None) -> None:
        """The observation (in the sim env's format), info and US frame of the current agent step."""
        self._obs, self._info, self.us_image = obs, info, us_image

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        return self._obs, dict(self._info)

    def step(self, action):
        return self._obs, 0.0, False, False, dict(self._info)


def _base(env: gym.Env) -> tuple[gym.Env, gym.Env]:
    """(the innermost wrapper, the env it wraps) of a wrapper chain."""
    outer = env
    while isinstance(outer.env, gym.Wrapper):
        outer = outer.env
    return outer, outer.env


@dataclass(frozen=True)
class StackInfo:
    """What the sim env at the bottom of a policy's stack was."""

    obs_mode: str
    """"rgb" or "rgb_force_us"."""
    image_size: int
    """Camera image side (pixels)."""
    agent_hz: float
    """Agent rate (Hz)."""
    action_mode: str
    """"force" or "position"."""
    action_bound: float
    """Per-axis action bound (N or m)."""


def policy_stack(policy, bottom: Callable[[gym.Space, gym.Space], gym.Env]) -> tuple[gym.Env, gym.Env, StackInfo]:
    """The policy's env stack (``policy.make_env()``) with its sim env replaced by
    ``bottom(observation_space, action_space)``: (stack, the new bottom env, what the sim env was)."""
    stack = policy.make_env()
    inner, sim = _base(stack)
    cfg = sim.unwrapped.cfg
    space = sim.observation_space
    info = StackInfo(cfg.obs_mode, int((space["image"] if cfg.obs_mode != "rgb" else space).shape[0]), float(cfg.agent_hz),
                     sim.unwrapped.controller_config.action_mode, float(sim.action_space.high[0]))
    new = bottom(sim.observation_space, sim.action_space)
    inner.env = new
    sim.close()
    return stack, new, info


def us_coupled_columns(us: np.ndarray | None) -> np.ndarray:
    """Which US columns (scanlines) show an image: mean gray above COUPLED_GRAY; one False without a frame."""
    return (us.mean(axis=0) > COUPLED_GRAY) if us is not None else np.zeros(1, bool)


def sim_observation(obs, info: StackInfo, t0: float) -> tuple[object, dict]:
    """The sim env's observation and info (the keys the wrappers and sweeps read) for a
    :class:`~sonobot.real.loop.Observation`; `t0`: the episode's start (s, robot clock)."""
    side = info.image_size
    if obs.camera is None:
        raise ValueError("a trained policy needs camera frames (--camera)")
    if obs.camera.shape != (side, side, 3):
        raise ValueError(f"camera frames must be {side}x{side} RGB for this policy, got {obs.camera.shape}")
    normal = max(0.0, -float(obs.force[2]))
    cols = us_coupled_columns(obs.us)
    similarity = 0.0 if not np.isfinite(obs.similarity) else float(obs.similarity)
    env_info = {"is_success": False, "contact_force": np.asarray(obs.force, dtype=float), "normal_force": normal,
                "in_contact": normal > CONTACT_FORCE_N, "us_coupled": bool(cols.any()), "us_similarity": similarity,
                "probe_position": np.asarray(obs.position, dtype=float), "time_s": obs.time - t0}
    if info.obs_mode == "rgb":
        return obs.camera, env_info
    state = np.array([float(cols.any()), similarity, float(cols.mean())], dtype=np.float32)
    return {"image": obs.camera, "force": np.clip(obs.force, -100, 100).astype(np.float32), "us": np.clip(state, 0, 10)}, env_info


def find_wrapper(env: gym.Env, kind: type) -> gym.Wrapper:
    """The outermost wrapper of type `kind` in a chain; ValueError if none."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, kind):
            return env
        env = env.env
    raise ValueError(f"the policy's env stack has no {kind.__name__}")


class CheckpointPolicy:
    """A trained policy as a :class:`~sonobot.real.loop.Policy` (see the module docstring).

    Args:
        path: a checkpoint or ensemble folder, or a shipped policy's name ("phantom1", ...).

    Attributes:
        image_size: the camera frame side (pixels) the policy was trained on.
        action_mode: "force" or "position".
        agent_hz: the agent rate (Hz) it was trained at.
        action_bound: its per-axis action bound (N or m).
        us_shape: the US frame (rows, cols) it reads, or None for a policy that reads no US image.
    """

    def __init__(self, path: str) -> None:
        from sonobot.agents.policy import policy_or_shipped

        self.policy = policy_or_shipped(path)
        self.stack, self.real, self.info = policy_stack(self.policy, RealObservationEnv)
        i = self.info
        self.image_size, self.agent_hz, self.action_mode, self.action_bound = i.image_size, i.agent_hz, i.action_mode, i.action_bound
        self._rescale = find_wrapper(self.stack, gym.wrappers.RescaleAction)
        from sonobot.agents.pipelines import USObservation

        try:
            self.us_shape: tuple[int, int] | None = tuple(find_wrapper(self.stack, USObservation).encoder.image_shape)
        except ValueError:  # a policy that does not read the US image
            self.us_shape = None
        self._us: np.ndarray | None = None
        self._started = False
        self._last = np.zeros(3, dtype=np.float32)
        self._t0 = 0.0

    def reset(self) -> None:
        """Start of an episode: the stack (history, statistics) starts over at the next step."""
        self._started = False
        self._us = None
        self._last = np.zeros(3, dtype=np.float32)

    def act(self, obs) -> np.ndarray:
        """The policy's action (env units, world frame) for the current agent step."""
        if not self._started:
            self._t0 = obs.time
        sim_obs, info = sim_observation(obs, self.info, self._t0)
        self.real.set(sim_obs, info, self._us_frame(obs.us))
        if not self._started:
            x, info = self.stack.reset()
            self._started = True
        else:
            x, _, _, _, info = self.stack.step(self._last)
        a = np.asarray(self.policy.act(x, info), dtype=np.float32)
        self._last = a
        return np.asarray(self._rescale.action(a), dtype=float)

    def _us_frame(self, frame: np.ndarray | None) -> np.ndarray | None:
        """The US frame the policy reads: `frame`, or where a frame is missing the last one (black,
        as without contact, before the first); None for a policy that reads none. ValueError if its
        shape is not the encoder's."""
        if self.us_shape is None:
            return None
        if frame is not None:
            if frame.shape != self.us_shape:
                raise ValueError(f"US frames must be {self.us_shape[0]}x{self.us_shape[1]} gray for this policy, got {frame.shape}")
            self._us = np.asarray(frame, dtype=np.uint8)
        elif self._us is None:
            self._us = np.zeros(self.us_shape, dtype=np.uint8)
        return self._us

    def close(self) -> None:
        """Free the stack."""
        self.stack.close()
