"""Warm start for PPO: behaviour cloning of the privileged scripted controller.

The privileged controller reads the true target (it cannot be deployed); the policy
learns to imitate it from the pipeline's observation only (for ``ours``: the 256-D SR
state of the RGB image). The executed actions carry extra noise (DART, Laskey et al.
2017) so the demonstrations also show how to recover from small errors; the labels are
the controller's clean actions. PPO then fine-tunes on the environment reward.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm import tqdm


@dataclass(frozen=True)
class BCConfig:
    """Behaviour-cloning warm start."""

    episodes: int = 0
    """Demonstration episodes (0: no warm start)."""
    noise_std: float = 2.0
    """Std (N per axis) of the noise added to the executed demonstration actions."""
    epochs: int = 30
    """Passes over the demonstrations."""
    batch_size: int = 256
    """Minibatch size."""
    learning_rate: float = 1e-3
    """Adam learning rate of the actor."""

    def __post_init__(self) -> None:
        if self.episodes < 0 or self.epochs < 1 or self.batch_size < 1 or not (0 <= self.noise_std <= 15):
            raise ValueError(f"BCConfig needs episodes >= 0, epochs >= 1, batch_size >= 1, 0 <= noise_std <= 15 N, got {self}")


def collect_demonstrations(env, episodes: int, seed: int, noise_std: float, progress: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(observations, actions in the env stack's [-1, 1] scaling) from the privileged controller
    driving `env` (a pipeline stack from sonobot.agents.pipelines.make_env)."""
    from sonobot.baselines.scripted import PrivilegedController

    rng = np.random.default_rng(seed)
    ctrl = PrivilegedController(env.unwrapped)
    bound = float(env.unwrapped.action_space.high[0])
    obs_list, act_list = [], []
    for k in tqdm(range(episodes), desc="demonstrations", disable=not progress, leave=False):
        obs, info = env.reset(seed=seed + k)
        done = False
        while not done:
            label = ctrl.act(info) / bound
            executed = np.clip(label + rng.normal(0.0, noise_std / bound, 3), -1.0, 1.0).astype(np.float32)
            obs_list.append(np.asarray(obs, dtype=np.float32))
            act_list.append(label.astype(np.float32))
            obs, _, terminated, truncated, info = env.step(executed)
            done = terminated or truncated
    return np.stack(obs_list), np.stack(act_list)


def pretrain_actor(model, obs: np.ndarray, actions: np.ndarray, cfg: BCConfig, seed: int) -> float:
    """Regress the policy's mean action onto `actions` (MSE); returns the final loss."""
    import torch

    torch.manual_seed(seed)
    policy = model.policy
    params = list(policy.mlp_extractor.policy_net.parameters()) + list(policy.action_net.parameters()) + list(policy.features_extractor.parameters())
    opt = torch.optim.Adam(params, lr=cfg.learning_rate)
    x = torch.as_tensor(obs, dtype=torch.float32)
    y = torch.as_tensor(actions, dtype=torch.float32)
    n = x.shape[0]
    gen = torch.Generator().manual_seed(seed)
    loss = torch.tensor(0.0)
    policy.train()
    for _ in range(cfg.epochs):
        perm = torch.randperm(n, generator=gen)
        for i in range(0, n, cfg.batch_size):
            idx = perm[i : i + cfg.batch_size]
            features = policy.extract_features(x[idx], policy.pi_features_extractor)
            latent_pi = policy.mlp_extractor.forward_actor(features)
            mean = policy.action_net(latent_pi)
            loss = torch.mean((mean - y[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
    return float(loss.detach())
