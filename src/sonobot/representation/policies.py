"""The behaviour policies that collect data for the SR model, and the registry of them.

The SR model must see every situation the agent will meet: free space, first contact,
pressing (too little, enough, too much), and imaging on and off the lesion. The paper
collected its data during RL training; before any policy exists we mix three kinds, one
drawn per episode with the weights of :attr:`CollectConfig.policy_mix`:

``random`` (default weight 0.2)
    Uniform random force commands over the whole action box, each held for 1-5 agent
    steps (piecewise constant, so the probe travels instead of jittering in place). Covers
    free space: with zero-mean vertical commands and the 3 cm/s speed limit the probe
    rarely reaches the phantom from its start ~11 cm above it.
``press`` (0.2)
    Random lateral commands (held 1-5 steps) while pushing down with a force drawn per
    hold from [2, 15] N. Covers first contact and pressing (weak to hard) at random places,
    mostly off the lesion, and sliding over the surface.
``privileged`` (0.4)
    :class:`sonobot.baselines.scripted.PrivilegedController` (it reads the true target)
    with Gaussian noise on its command, std drawn per episode from
    :attr:`CollectConfig.noise_std`. Covers approach, first contact, steady pressing and
    imaging on the lesion — the rewarding states that random actions almost never reach.
``epsilon`` (0.2)
    The noisy privileged controller, interrupted by random bursts: at each step, with a
    probability ε drawn per episode in [0.02, 0.15], a random command is held for 1-5 steps.
    Covers sliding off the lesion while coupled, breaking and remaking contact, and the
    recovery from both.

Policy checkpoints (once agents exist) plug in the same way: write a factory
``(env, rng, config) -> policy`` whose policy has ``act(obs, info) -> action`` and call
:func:`register_policy`; ``sonobot collect --mix`` then accepts its name.

>>> sorted(POLICIES)
['epsilon', 'press', 'privileged', 'random']
"""

from __future__ import annotations

from typing import Any, Callable, Protocol

import gymnasium as gym
import numpy as np

from sonobot.representation.config import CollectConfig

HOLD_STEPS = (1, 5)
"""Inclusive range of agent steps a random command is held for."""
EPSILON_RANGE = (0.02, 0.15)
"""Range of the per-step probability of a random burst in the ``epsilon`` policy."""
PRESS_RANGE = (2.0, 15.0)
"""Range (N) of the downward force of the ``press`` policy, drawn per hold."""


class CollectPolicy(Protocol):
    """What collection needs from a behaviour policy (one instance per episode)."""

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """The action for the current observation and info (the env's own action units)."""
        ...


PolicyFactory = Callable[[gym.Env, np.random.Generator, CollectConfig], CollectPolicy]
"""Builds the policy for one episode, right after ``env.reset``."""


class RandomPolicy:
    """Uniform random actions in ``action_space``, each held for 1-5 steps."""

    def __init__(self, action_space: gym.spaces.Box, rng: np.random.Generator) -> None:
        if not isinstance(action_space, gym.spaces.Box):
            raise ValueError(f"action_space must be a gymnasium Box, got {type(action_space).__name__}")
        self.space = action_space
        self.rng = rng
        self._action = np.zeros(action_space.shape, dtype=action_space.dtype)
        self._left = 0

    @property
    def holding(self) -> bool:
        """Whether the current command has steps left to be held."""
        return self._left > 0

    def draw(self) -> np.ndarray:
        """A new command, uniform in the action box."""
        return self.rng.uniform(self.space.low, self.space.high)

    def act(self, obs: Any = None, info: dict[str, Any] | None = None) -> np.ndarray:
        if self._left <= 0:
            self._action = np.clip(self.draw(), self.space.low, self.space.high).astype(self.space.dtype)
            self._left = int(self.rng.integers(HOLD_STEPS[0], HOLD_STEPS[1] + 1))
        self._left -= 1
        return self._action.copy()


class PressPolicy(RandomPolicy):
    """Random lateral commands while pressing down (z: −[2, 15] N), each held 1-5 steps.
    The action's third component is the vertical (world z) force, negative = pressing."""

    def draw(self) -> np.ndarray:
        action = super().draw()
        action[2] = -self.rng.uniform(*PRESS_RANGE)
        return action


class PrivilegedPolicy:
    """The privileged scripted controller with Gaussian command noise."""

    def __init__(self, env: gym.Env, rng: np.random.Generator, noise_std: float) -> None:
        from sonobot.baselines.scripted import PrivilegedController

        self.controller = PrivilegedController(env.unwrapped, noise_std=noise_std, rng=rng)

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        return self.controller.act(info)


class EpsilonPolicy:
    """The noisy privileged controller, with random bursts started with probability ε."""

    def __init__(self, env: gym.Env, rng: np.random.Generator, noise_std: float, epsilon: float) -> None:
        self.privileged = PrivilegedPolicy(env, rng, noise_std)
        self.random = RandomPolicy(env.action_space, rng)
        self.rng = rng
        self.epsilon = float(epsilon)

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        if self.random.holding or self.rng.random() < self.epsilon:
            return self.random.act()
        return self.privileged.act(obs, info)


def _noise(rng: np.random.Generator, cfg: CollectConfig) -> float:
    return float(rng.uniform(*cfg.noise_std))


POLICIES: dict[str, PolicyFactory] = {
    "random": lambda env, rng, cfg: RandomPolicy(env.action_space, rng),
    "press": lambda env, rng, cfg: PressPolicy(env.action_space, rng),
    "privileged": lambda env, rng, cfg: PrivilegedPolicy(env, rng, _noise(rng, cfg)),
    "epsilon": lambda env, rng, cfg: EpsilonPolicy(env, rng, _noise(rng, cfg), float(rng.uniform(*EPSILON_RANGE))),
}
"""Policy kind -> factory; :attr:`CollectConfig.policy_mix` names kinds from here."""


def register_policy(name: str, factory: PolicyFactory) -> None:
    """Add a policy kind (e.g. a trained checkpoint) that ``policy_mix`` may name."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"policy name must be an identifier, got {name!r}")
    if not callable(factory):
        raise ValueError(f"policy factory for {name!r} must be callable, got {type(factory).__name__}")
    POLICIES[name] = factory


def check_mix(mix: dict[str, float]) -> None:
    """Refuse a policy mix naming an unknown kind."""
    unknown = sorted(set(mix) - set(POLICIES))
    if unknown:
        raise ValueError(f"policy_mix names unknown kind(s) {unknown}; known: {sorted(POLICIES)}")


def draw_kind(mix: dict[str, float], rng: np.random.Generator) -> str:
    """One policy kind drawn with the mix's weights (kinds in sorted order, for stability)."""
    kinds = sorted(mix)
    weights = np.array([mix[k] for k in kinds], dtype=float)
    return kinds[int(rng.choice(len(kinds), p=weights / weights.sum()))]


def parse_mix(text: str) -> dict[str, float]:
    """``"random=0.3,privileged=0.7"`` -> ``{"random": 0.3, "privileged": 0.7}``.

    >>> parse_mix("random=1, privileged=3")
    {'random': 1.0, 'privileged': 3.0}
    """
    mix: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, sep, weight = part.partition("=")
        try:
            value = float(weight)
        except ValueError:
            value = float("nan")
        if not sep or not name.strip() or not np.isfinite(value) or value < 0:
            raise ValueError(f"--mix: expected KIND=WEIGHT with WEIGHT >= 0, got {part!r}")
        mix[name.strip()] = value
    if not mix:
        raise ValueError(f"--mix: no KIND=WEIGHT pairs in {text!r}")
    check_mix(mix)
    return mix
