"""An asymmetric actor-critic for PPO: the critic sees privileged simulator state in training,
the actor never does.

During training the env stack's observation becomes a Dict (:class:`PrivilegedCritic`):
``"actor"``, the pipeline's own observation (what the policy sees at test time), and
``"privileged"``, a vector of simulator state from ``info["privileged"]`` (the true target
relative to the probe, the phantom pose, noise-free contact, occlusion and push flags, the
referee's similarity and imaging flag) plus bookkeeping the critic needs to value a state of
a finite episode (the time left, the coupled steps so far that R_maintain grows with, whether
the episode has succeeded). A value function that knows where the target is gives advantages
with less noise than one that must infer it from the camera (Pinto et al. 2018, "Asymmetric
actor critic for image-based robot learning").

:class:`AsymmetricCriticPolicy` is an SB3 ``ActorCriticPolicy`` whose actor network reads
``obs["actor"]`` alone and whose value network reads ``[obs["actor"], obs["privileged"]]``.
At test time :func:`actor_action` runs the actor on the pipeline's plain observation: the
privileged part is neither needed nor available (``sonobot evaluate`` builds the plain stack).

:class:`CriticWarmup` keeps the actor frozen for the first PPO steps so that a fresh critic is
fitted before its advantages move a warm-started actor (a fresh critic's advantages are noise).

:class:`ExpertLabel` and :class:`DemonstrationAnchor` (``ppo.anchor_coef``) add a third key in
training, ``"expert"``: the privileged controller's action for the state, read by neither net but
by an imitation fit of the actor's mean after PPO's update on each rollout, so that PPO's updates change what the
reward pays and leave the warm start's labelled behaviour where the reward is silent.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

ACTOR_KEY, PRIVILEGED_KEY, EXPERT_KEY = "actor", "privileged", "expert"

PRIVILEGED_FEATURES: tuple[tuple[str, str], ...] = (
    ("target_dx", "true target minus probe position, x (m / 0.1)"),
    ("target_dy", "true target minus probe position, y (m / 0.1)"),
    ("target_dz", "true target minus probe position, z (m / 0.1)"),
    ("phantom_x", "phantom position x (m / 0.1)"),
    ("phantom_y", "phantom position y (m / 0.1)"),
    ("phantom_yaw", "phantom yaw (rad)"),
    ("in_contact", "noise-free contact of probe and phantom (0/1)"),
    ("occluded", "camera view blocked now (0/1)"),
    ("pushing", "robot pushed now (0/1)"),
    ("us_similarity", "the referee's relative MI with the true template"),
    ("imaging", "the success criterion holds now (0/1)"),
    ("succeeded", "the episode has succeeded (0/1)"),
    ("time_left", "fraction of the episode's time limit left"),
    ("coupled_fraction", "coupled steps so far over the time limit's steps (what R_maintain grows with)"),
    ("normal_force", "measured normal force (N / 15)"),
)
"""The critic's privileged vector, in order: (name, meaning and scaling)."""


class PrivilegedCritic(gym.Wrapper):
    """Observation ``{"actor": obs, "privileged": vector}`` (:data:`PRIVILEGED_FEATURES`), read
    from the step's info; a training-time wrapper only (the critic's input), never at test time.
    `max_steps`: the episode's time limit in agent steps (for the time left)."""

    def __init__(self, env: gym.Env, max_steps: int) -> None:
        super().__init__(env)
        if not isinstance(env.observation_space, spaces.Box):
            raise ValueError(f"PrivilegedCritic needs a Box observation (the pipeline's), got {env.observation_space}")
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"PrivilegedCritic max_steps must be an integer >= 1, got {max_steps!r}")
        self.max_steps = max_steps
        n = len(PRIVILEGED_FEATURES)
        self.observation_space = spaces.Dict({ACTOR_KEY: env.observation_space,
                                              PRIVILEGED_KEY: spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float32)})

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._steps, self._coupled = 0, 0
        return self._dict(obs, info), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        self._coupled += bool(info.get("us_coupled"))
        return self._dict(obs, info), reward, terminated, truncated, info

    def _dict(self, obs, info: dict) -> dict:
        p = info["privileged"]
        rel = (np.asarray(p["target_position"], float) - np.asarray(info["probe_position"], float)) / 0.1
        pose = np.asarray(p["phantom_pose"], float)
        vec = [*rel, pose[0] / 0.1, pose[1] / 0.1, pose[2], float(p["in_contact"]), float(p["occluded"]), float(p["pushing"]),
               float(p["us_similarity"]), float(p["imaging"]), float(bool(info.get("is_success"))),
               1.0 - self._steps / self.max_steps, self._coupled / self.max_steps, float(info.get("normal_force", 0.0)) / 15.0]
        return {ACTOR_KEY: np.asarray(obs, np.float32), PRIVILEGED_KEY: np.asarray(vec, np.float32)}


class ExpertLabel(gym.Wrapper):
    """Adds ``"expert"`` to a :class:`PrivilegedCritic` observation: the privileged controller's clean
    action for the state (ScriptedConfig `expert`, divided by `bound`: the actions' [-1, 1] scale), one
    controller following this env's episodes (it restarts at each reset by itself, as in
    sonobot.agents.bc.rollout_labelled). A training-time wrapper only: the label reads the true target."""

    def __init__(self, env: gym.Env, expert, bound: float) -> None:
        from sonobot.baselines.scripted import PrivilegedController

        super().__init__(env)
        space = env.observation_space
        if not (isinstance(space, spaces.Dict) and set(space.spaces) == {ACTOR_KEY, PRIVILEGED_KEY}):
            raise ValueError(f"ExpertLabel wraps a PrivilegedCritic env (a Dict of {ACTOR_KEY!r} and {PRIVILEGED_KEY!r}), got {space}")
        if not (isinstance(bound, (int, float)) and np.isfinite(bound) and bound > 0):
            raise ValueError(f"ExpertLabel bound must be a finite number > 0 (the action scale), got {bound!r}")
        self.bound = float(bound)
        self._controller = PrivilegedController(config=expert)
        shape = env.action_space.shape
        self.observation_space = spaces.Dict({**space.spaces, EXPERT_KEY: spaces.Box(-1.0, 1.0, shape=shape, dtype=np.float32)})

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._labelled(obs, info), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._labelled(obs, info), reward, terminated, truncated, info

    def _labelled(self, obs: dict, info: dict) -> dict:
        label = np.clip(self._controller.act(info) / self.bound, -1.0, 1.0)
        return {**obs, EXPERT_KEY: label.astype(np.float32)}


class KeyFeatures(BaseFeaturesExtractor):
    """The named keys of a Dict observation, flattened and concatenated in the order given."""

    def __init__(self, observation_space: spaces.Dict, keys: tuple[str, ...] = (ACTOR_KEY,)) -> None:
        dims = [int(np.prod(observation_space[k].shape)) for k in keys]
        super().__init__(observation_space, features_dim=sum(dims))
        self.keys = tuple(keys)

    def forward(self, observations: dict) -> th.Tensor:
        return th.cat([th.flatten(observations[k], start_dim=1) for k in self.keys], dim=1)


def _mlp(in_dim: int, widths: list[int], activation) -> nn.Sequential:
    """Linear/activation layers as SB3's MlpExtractor builds them (so that its weights load by name)."""
    layers: list[nn.Module] = []
    for w in widths:
        layers += [nn.Linear(in_dim, w), activation()]
        in_dim = w
    return nn.Sequential(*layers)


class SplitMlpExtractor(nn.Module):
    """SB3's MlpExtractor with separate inputs: ``policy_net`` on the actor's features,
    ``value_net`` on the critic's (wider) features; the same parameter names as MlpExtractor."""

    def __init__(self, actor_dim: int, critic_dim: int, pi: list[int], vf: list[int], activation_fn) -> None:
        super().__init__()
        self.policy_net = _mlp(actor_dim, pi, activation_fn)
        self.value_net = _mlp(critic_dim, vf, activation_fn)
        self.latent_dim_pi = pi[-1] if pi else actor_dim
        self.latent_dim_vf = vf[-1] if vf else critic_dim

    def forward(self, features):
        pi_features, vf_features = features
        return self.forward_actor(pi_features), self.forward_critic(vf_features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self.value_net(features)


class AsymmetricCriticPolicy(ActorCriticPolicy):
    """Actor on ``obs["actor"]``, critic on ``[obs["actor"], obs["privileged"]]`` (see the module doc).
    `net_arch`: ``{"pi": [...], "vf": [...]}`` or one list for both."""

    def __init__(self, observation_space: spaces.Dict, action_space, lr_schedule, net_arch=None, **kwargs) -> None:
        keys = set(observation_space.spaces) if isinstance(observation_space, spaces.Dict) else None
        if keys not in ({ACTOR_KEY, PRIVILEGED_KEY}, {ACTOR_KEY, PRIVILEGED_KEY, EXPERT_KEY}):
            raise ValueError(f"AsymmetricCriticPolicy needs a Dict observation of {ACTOR_KEY!r} and {PRIVILEGED_KEY!r} "
                             f"(and {EXPERT_KEY!r}, which neither net reads), got {observation_space}")
        for key in ("features_extractor_class", "features_extractor_kwargs", "share_features_extractor"):
            kwargs.pop(key, None)  # fixed here (a saved model passes them back when it is loaded)
        super().__init__(observation_space, action_space, lr_schedule, net_arch=net_arch, features_extractor_class=KeyFeatures,
                         features_extractor_kwargs={"keys": (ACTOR_KEY,)}, share_features_extractor=False, **kwargs)

    def _build(self, lr_schedule) -> None:
        self.vf_features_extractor = KeyFeatures(self.observation_space, keys=(ACTOR_KEY, PRIVILEGED_KEY))
        super()._build(lr_schedule)

    def _build_mlp_extractor(self) -> None:
        arch = self.net_arch
        pi, vf = (list(arch.get("pi", [])), list(arch.get("vf", []))) if isinstance(arch, dict) else (list(arch), list(arch))
        self.mlp_extractor = SplitMlpExtractor(self.pi_features_extractor.features_dim, self.vf_features_extractor.features_dim,
                                               pi, vf, self.activation_fn)

    def actor_parameters(self) -> list[nn.Parameter]:
        """What the actor is made of: its MLP, action head and log std."""
        return [*self.mlp_extractor.policy_net.parameters(), *self.action_net.parameters(), self.log_std]

    def actor_mean_tensor(self, actor_obs: th.Tensor) -> th.Tensor:
        """The Gaussian's mean (unclipped, with gradient) for a batch of normalized actor observations."""
        return self.action_net(self.mlp_extractor.forward_actor(th.flatten(actor_obs, start_dim=1)))

    @th.no_grad()
    def actor_mean(self, actor_obs: np.ndarray) -> np.ndarray:
        """The deterministic action (clipped to the action space) for a batch of actor
        observations alone, already normalized: the privileged part is not read."""
        mean = self.actor_mean_tensor(th.as_tensor(np.asarray(actor_obs, np.float32))).numpy()
        return np.clip(mean, self.action_space.low, self.action_space.high)


def is_asymmetric(model) -> bool:
    """Whether the SB3 model's policy is an :class:`AsymmetricCriticPolicy`."""
    return isinstance(model.policy, AsymmetricCriticPolicy)


def actor_space(model) -> spaces.Space:
    """The observation space of what the model's actor reads (the plain stack's)."""
    return model.observation_space[ACTOR_KEY] if is_asymmetric(model) else model.observation_space


def predict_actor(model, obs: np.ndarray) -> np.ndarray:
    """The model's deterministic action for the actor observation `obs` (normalized as in training;
    one observation or a batch): an asymmetric policy's actor alone, or SB3's predict."""
    if not is_asymmetric(model):
        return model.predict(obs, deterministic=True)[0]
    obs = np.asarray(obs, np.float32)
    single = obs.shape == actor_space(model).shape
    action = model.policy.actor_mean(obs[None] if single else obs)
    return action[0] if single else action


def normalize_actor_obs(venv, obs: np.ndarray) -> np.ndarray:
    """`obs` (the actor's part) normalized by the training VecNormalize `venv` (unchanged without one)."""
    rms = getattr(venv, "obs_rms", None) if getattr(venv, "norm_obs", False) else None
    if rms is None:
        return obs
    rms = rms[ACTOR_KEY] if isinstance(rms, dict) else rms
    return np.clip((obs - rms.mean) / np.sqrt(rms.var + venv.epsilon), -venv.clip_obs, venv.clip_obs).astype(np.float32)


class FrozenRunningMeanStd(RunningMeanStd):
    """Running statistics that no longer update: the actor's observation normalization of a
    warm start kept as its actor was fitted on (an updating one shifts the inputs under it)."""

    def update(self, arr: np.ndarray) -> None:  # noqa: D401 - frozen
        return None


def frozen(rms: RunningMeanStd) -> FrozenRunningMeanStd:
    out = FrozenRunningMeanStd(shape=rms.mean.shape)
    out.mean, out.var, out.count = rms.mean.copy(), rms.var.copy(), rms.count
    return out


def load_actor(model, source_zip: str) -> list[str]:
    """Copy the actor (policy MLP, action head, log std) of the SB3 model in `source_zip` into
    `model`'s asymmetric policy, leaving its critic fresh; returns the parameter names copied.
    ValueError naming the parameter whose shape differs."""
    from stable_baselines3.common.save_util import load_from_zip_file

    _, params, _ = load_from_zip_file(source_zip, device="cpu", load_data=False)
    theirs = params["policy"]
    ours = model.policy.state_dict()
    names = [k for k in ours if k.startswith(("mlp_extractor.policy_net.", "action_net.")) or k == "log_std"]
    for k in names:
        if k not in theirs:
            raise ValueError(f"{source_zip}: the actor parameter {k} is missing")
        if tuple(theirs[k].shape) != tuple(ours[k].shape):
            raise ValueError(f"{source_zip}: actor parameter {k} has shape {tuple(theirs[k].shape)}, this policy's {tuple(ours[k].shape)}")
        ours[k] = theirs[k].clone()
    model.policy.load_state_dict(ours)
    return names


def actor_parameters(model) -> list[nn.Parameter]:
    """The actor's parameters of any SB3 actor-critic (its features extractor when not shared with the critic)."""
    p = model.policy
    if isinstance(p, AsymmetricCriticPolicy):
        return p.actor_parameters()
    extra = [] if p.share_features_extractor else list(p.pi_features_extractor.parameters())
    return [*p.mlp_extractor.policy_net.parameters(), *p.action_net.parameters(), p.log_std, *extra]


class CriticWarmup(BaseCallback):
    """The actor frozen (no gradient) in every PPO update whose rollout ends at or before
    `steps` environment steps: only the critic learns there. Decided from the model's step
    count before each update, so a resumed run freezes exactly where one that never stopped does."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps
        self.frozen_updates = 0

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        freeze = self.model.num_timesteps <= self.steps
        for param in actor_parameters(self.model):
            param.requires_grad_(not freeze)
        self.frozen_updates += freeze
        self.logger.record("train/actor_frozen", float(freeze))

    def _on_training_end(self) -> None:
        for param in actor_parameters(self.model):
            param.requires_grad_(True)


class DemonstrationAnchor(BaseCallback):
    """After PPO's update on each rollout: `epochs` passes over that rollout's states, in minibatches of
    PPO's batch size, of `coef` times the mean squared error between the actor's mean action and the
    ``"expert"`` label (:class:`ExpertLabel`), each a step of PPO's own optimizer (its gradient clipped as
    PPO's). The states and labels are kept when the rollout ends and fitted when the next rollout starts
    (SB3 has no hook between the update and the next rollout; the last rollout's fit runs at the end of
    training), so PPO's update starts from the policy that collected its rollout: a fit before it would
    move the policy away from the rollout's log-probabilities, and PPO's target_kl would stop the update
    before its first step. Skipped for rollouts whose update kept the actor frozen (:class:`CriticWarmup`,
    which must come first). The minibatches are drawn from a generator seeded by the run's seed and step
    count, so a resumed run fits as one that never stopped. Logs ``train/anchor_mse`` (before the fit) and
    ``train/anchor_mse_after``; ``fits`` counts the fits."""

    def __init__(self, coef: float, epochs: int = 1) -> None:
        super().__init__()
        if not (isinstance(coef, (int, float)) and np.isfinite(coef) and coef > 0):
            raise ValueError(f"DemonstrationAnchor coef must be a finite number > 0, got {coef!r}")
        if isinstance(epochs, bool) or not isinstance(epochs, int) or epochs < 1:
            raise ValueError(f"DemonstrationAnchor epochs must be an integer >= 1, got {epochs!r}")
        self.coef, self.epochs = float(coef), epochs
        self.fits = 0
        self._pending: tuple[np.ndarray, np.ndarray, int] | None = None

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        buffer = self.model.rollout_buffer
        if EXPERT_KEY not in buffer.observations:
            raise ValueError(f"DemonstrationAnchor: the training observation has no {EXPERT_KEY!r} labels (wrap the envs in ExpertLabel)")
        if not any(p.requires_grad for p in self.model.policy.actor_parameters()):
            return  # the critic's warm-up: the actor takes no step
        x = buffer.observations[ACTOR_KEY]
        x = x.reshape(-1, *x.shape[2:]).copy()  # the buffer is refilled (reset) before the next rollout
        self._pending = (x, buffer.observations[EXPERT_KEY].reshape(len(x), -1).copy(), int(self.model.num_timesteps))

    def _on_rollout_start(self) -> None:
        self._fit()

    def _on_training_end(self) -> None:
        if self._fit():  # the last rollout's fit, in a row of its own (SB3 writes none after the last update)
            self.logger.record("time/total_timesteps", self.model.num_timesteps)
            self.logger.dump(self.model.num_timesteps)

    def _fit(self) -> bool:
        """The pending fit, if there is one; whether there was."""
        if self._pending is None:
            return False
        policy = self.model.policy
        x, y, steps = self._pending
        self._pending = None
        x, y = th.as_tensor(x, device=policy.device), th.as_tensor(y, device=policy.device)
        gen = th.Generator().manual_seed(int(self.model.seed or 0) * 1_000_003 + steps)
        batch = self.model.batch_size
        with th.no_grad():
            before = float(((policy.actor_mean_tensor(x) - y) ** 2).mean())
        policy.set_training_mode(True)
        for _ in range(self.epochs):
            order = th.randperm(len(x), generator=gen)
            for start in range(0, len(x), batch):
                rows = order[start:start + batch]
                loss = self.coef * ((policy.actor_mean_tensor(x[rows]) - y[rows]) ** 2).mean()
                policy.optimizer.zero_grad()
                loss.backward()
                th.nn.utils.clip_grad_norm_(policy.parameters(), self.model.max_grad_norm)
                policy.optimizer.step()
        policy.set_training_mode(False)
        with th.no_grad():
            after = float(((policy.actor_mean_tensor(x) - y) ** 2).mean())
        self.fits += 1
        self.logger.record("train/anchor_mse", before)
        self.logger.record("train/anchor_mse_after", after)
        return True
