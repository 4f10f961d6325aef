"""Warm start for PPO: behaviour cloning and DAgger from the privileged scripted controller.

The privileged controller reads the true target (it cannot be deployed); the policy
learns to imitate it from the pipeline's observation only (for ``ours``: the 256-D SR
state of the RGB image). Round 0 executes the controller's actions with extra noise
(DART, Laskey et al. 2017) so the demonstrations also show how to recover from small
errors; the labels are always the controller's clean actions. Rounds 1.. are DAgger
(Ross et al. 2011): the *policy* drives, the controller labels every state the policy
visits, the data are aggregated and the actor is refitted. Cloning alone compounds its
errors (measured: 50% rollout success after round 0); DAgger teaches the policy to act in
the states its own mistakes lead to. PPO then fine-tunes on the environment reward.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from sonobot.baselines.scripted import BOOST_MODES, PrivilegedController, ScriptedConfig


@dataclass(frozen=True)
class BCConfig:
    """Behaviour-cloning / DAgger warm start."""

    episodes: int = 0
    """Demonstration episodes of round 0 (0: no round 0; with no DAgger rounds either, no warm
    start)."""
    noise_std: float = 2.0
    """Std (N per axis) of the noise added to the executed demonstration actions."""
    epochs: int = 30
    """Passes over the aggregated data after each round."""
    batch_size: int = 256
    """Minibatch size."""
    learning_rate: float = 1e-3
    """Adam learning rate of the actor."""
    dagger_rounds: int = 0
    """DAgger rounds after the demonstrations (0: plain behaviour cloning). Without
    demonstrations (episodes 0) the policy the model starts with drives from round 1 on: a
    fine-tune of a trained policy, which a first fit on the labeller's states alone would
    partly undo."""
    dagger_episodes: int = 20
    """Episodes the policy drives per DAgger round."""
    dagger_noise_std: float = 0.5
    """Std (N per axis) of the noise added to the policy's actions in DAgger rounds."""
    expert_boost: str = "integral"
    """ScriptedConfig.boost_mode of the privileged controller that labels the states:
    "proportional" gives labels a single image can explain (see ScriptedConfig.boost_mode)."""
    expert_press_force: float = ScriptedConfig.press_force
    """ScriptedConfig.press_force of the labelling controller (N): the normal force it presses
    with before any image feedback."""
    expert_max_boost: float = ScriptedConfig.max_press_boost
    """ScriptedConfig.max_press_boost of the labelling controller (N): the most its image
    feedback adds; 0 turns the feedback off, so the labels depend on no US image at all."""
    expert_recover_force: float | None = ScriptedConfig.recover_force
    """ScriptedConfig.recover_force of the labelling controller (N): the light normal force it
    slides back with when it touches far from the target (None: the imaging force everywhere)."""
    expert_yaw_blind: str = ScriptedConfig.yaw_blind
    """ScriptedConfig.yaw_blind of the labelling controller: "unseen" labels the dome's states
    with what the camera can show (the target as at yaw 0), not with its true target."""
    expert_sweep: float = ScriptedConfig.sweep_amplitude
    """ScriptedConfig.sweep_amplitude of the labelling controller (m): its search along the
    target's arc while blind to the yaw (0: none)."""
    val_fraction: float = 0.0
    """Fraction of each round's episodes held out of the actor's fits (whole episodes, the same
    ones at every fit and on a resume): each fit reports its MSE on them (``val_mse`` per round
    in bc.json, and ``val_r2``: 1 minus that over the held-out labels' variance, 0 for a policy
    that predicts no better than their mean) and keeps the weights of its epoch with the lowest
    held-out MSE, so a policy that memorises its episodes instead of learning what generalises
    shows it and is stopped early. 0: every episode is fitted, with the last epoch's weights."""

    def __post_init__(self) -> None:
        for name in ("episodes", "epochs", "batch_size", "dagger_rounds", "dagger_episodes"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ValueError(f"BCConfig.{name} must be an integer, got {v!r}")
        for name in ("noise_std", "learning_rate", "dagger_noise_std", "val_fraction"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"BCConfig.{name} must be a finite number, got {v!r}")
        if self.episodes < 0 or self.epochs < 1 or self.batch_size < 1 or not (0 <= self.noise_std <= 15) or not self.learning_rate > 0:
            raise ValueError(f"BCConfig needs episodes >= 0, epochs >= 1, batch_size >= 1, 0 <= noise_std <= 15 N, learning_rate > 0, got {self}")
        if self.dagger_rounds < 0 or self.dagger_episodes < 1 or not (0 <= self.dagger_noise_std <= 15):
            raise ValueError(f"BCConfig needs dagger_rounds >= 0, dagger_episodes >= 1, 0 <= dagger_noise_std <= 15 N, got {self}")
        if not 0 <= self.val_fraction < 1:
            raise ValueError(f"BCConfig.val_fraction must be in [0, 1), got {self.val_fraction}")
        if self.expert_boost not in BOOST_MODES:
            raise ValueError(f"BCConfig.expert_boost must be one of {BOOST_MODES}, got {self.expert_boost!r}")
        try:
            self.expert_config()  # refuses a bad press force, or a boost beyond the controller's limit
        except ValueError as exc:  # named as the options that set it (--expert-press-force: expert_press_force)
            raise ValueError(f"the labelling controller (BCConfig.expert_*, --expert-* options): {exc}") from None

    @property
    def active(self) -> bool:
        """Whether there is a warm start at all (demonstrations or DAgger rounds)."""
        return bool(self.episodes or self.dagger_rounds)

    def expert_config(self) -> ScriptedConfig:
        """The ScriptedConfig of the labelling controller."""
        return ScriptedConfig(boost_mode=self.expert_boost, press_force=self.expert_press_force, max_press_boost=self.expert_max_boost,
                              recover_force=self.expert_recover_force, yaw_blind=self.expert_yaw_blind, sweep_amplitude=self.expert_sweep)


def _base_venv(venv):
    """The innermost VecEnv (wrappers such as VecNormalize keep their own reset_infos)."""
    while hasattr(venv, "venv"):
        venv = venv.venv
    return venv


@dataclass
class Rollout:
    """What :func:`rollout_labelled` recorded, one row per visited state (all envs)."""

    obs: np.ndarray
    """Raw (unnormalized) observations: uint8 images as the env gives them, vectors as float32."""
    labels: np.ndarray
    """The privileged controller's clean actions, in [-1, 1]."""
    returns: np.ndarray
    """Discounted returns of the rewards the VecEnv gave (normalized if it normalizes)."""
    complete: np.ndarray
    """Whether the state's episode ended within the rollout (its return is complete)."""
    success: list[float]
    """Per finished episode: 1.0 if it reached a stable image."""
    episode: np.ndarray
    """Per row, its episode's index within the rollout (0, 1, ...; an episode unfinished when the
    rollout stopped has one too)."""


def rollout_labelled(venv, episodes: int, act, noise_std: float, bound: float, rng: np.random.Generator,
                     progress: bool = True, desc: str = "rollouts", gamma: float = 0.98, expert=None) -> Rollout:
    """Run `episodes` episodes on `venv` (SB3 VecEnv, possibly VecNormalize-wrapped).

    `act(obs) -> actions in [-1, 1]` drives (None: the privileged controller drives);
    every visited state is labelled with the privileged controller's clean action (its
    ScriptedConfig `expert`, default the default one)."""
    base = _base_venv(venv)
    ctrls = [PrivilegedController(config=expert) for _ in range(venv.num_envs)]  # one per env: it follows its episodes
    raw = getattr(venv, "get_original_obs", None)
    obs = venv.reset()
    infos = list(base.reset_infos)
    xs, ys, rewards, ends, success, episode_ids = [], [], [], [], [], []
    current = list(range(venv.num_envs))  # each env's episode index
    bar = tqdm(total=episodes, desc=desc, disable=not progress, leave=False)
    while len(success) < episodes:
        labels = np.stack([ctrl.act(info) / bound for ctrl, info in zip(ctrls, infos)]).astype(np.float32)
        x = np.asarray(raw() if raw else obs)
        xs.append(x if x.dtype == np.uint8 else np.asarray(x, dtype=np.float32))  # images stay uint8: 4x less memory
        ys.append(labels)
        episode_ids.append(list(current))
        drive = labels if act is None else np.asarray(act(obs), dtype=np.float32)
        executed = np.clip(drive + rng.normal(0.0, noise_std / bound, drive.shape), -1.0, 1.0).astype(np.float32)
        obs, reward, dones, step_infos = venv.step(executed)
        rewards.append(np.asarray(reward, dtype=np.float64))
        ends.append(np.asarray(dones, dtype=bool))
        infos = list(step_infos)
        for i, done in enumerate(dones):
            if done:
                success.append(float(step_infos[i].get("episode_success", 0.0)))
                infos[i] = base.reset_infos[i]
                current[i] = max(current) + 1
                bar.update(1)
    bar.close()
    r, d = np.stack(rewards), np.stack(ends)  # (steps, envs)
    g = np.zeros_like(r)
    running, complete = np.zeros(r.shape[1]), np.zeros(r.shape, dtype=bool)
    finished = np.zeros(r.shape[1], dtype=bool)
    for t in range(len(r) - 1, -1, -1):
        finished |= d[t]
        running = r[t] + gamma * running * (~d[t])
        g[t], complete[t] = running, finished
    return Rollout(np.concatenate(xs), np.concatenate(ys), g.reshape(-1).astype(np.float32), complete.reshape(-1), success[:episodes],
                   np.asarray(episode_ids, dtype=np.int64).reshape(-1))


def held_out_rows(ro: Rollout, fraction: float, seed: int) -> np.ndarray:
    """Rows of `ro` whose episodes are held out of the fits (`fraction` of its episodes, at least
    one if `fraction` > 0 and the rollout has two or more), drawn with `seed`."""
    episodes = np.unique(ro.episode)
    n = min(len(episodes) - 1, math.ceil(fraction * len(episodes))) if fraction > 0 else 0
    held = np.random.default_rng(seed).choice(episodes, size=n, replace=False) if n > 0 else episodes[:0]
    return np.isin(ro.episode, held)


def _mse(predict, x, y, batch: int = 1024, device=None) -> float:
    """The MSE between predict(x) and y, in batches on `device` (default: where they are), without gradients."""
    import torch

    with torch.no_grad():
        total = sum(float(torch.sum((predict(x[i : i + batch].to(device).float()) - y[i : i + batch].to(device)) ** 2))
                    for i in range(0, len(x), batch))
    return total / max(1, y.numel())


def _fit(params, predict, x, y, cfg: "BCConfig", seed: int, val: tuple | None = None) -> float | tuple[float, float, int]:
    """Minibatch Adam on the MSE between predict(x[idx]) and y[idx]; returns the last loss.

    With `val` = (x_val, y_val): the held-out MSE after every epoch, the weights of the epoch
    with the lowest one restored at the end; returns (last loss, that MSE, its epoch from 1)."""
    import torch

    torch.manual_seed(seed)
    device = params[0].device  # the data stay on the CPU, each minibatch goes where the network is
    opt = torch.optim.Adam(params, lr=cfg.learning_rate)
    x = torch.as_tensor(x)  # images stay uint8 until their minibatch is drawn
    y = torch.as_tensor(y, dtype=torch.float32)
    gen = torch.Generator().manual_seed(seed)
    loss = torch.tensor(0.0)
    if val is not None:
        xv, yv = torch.as_tensor(val[0]), torch.as_tensor(val[1], dtype=torch.float32)
        best = (math.inf, 0, None)  # held-out MSE, epoch, weights
    for epoch in range(1, cfg.epochs + 1):
        perm = torch.randperm(x.shape[0], generator=gen)
        for i in range(0, x.shape[0], cfg.batch_size):
            idx = perm[i : i + cfg.batch_size]
            loss = torch.mean((predict(x[idx].to(device).float()) - y[idx].to(device)) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
        if val is not None:
            mse = _mse(predict, xv, yv, device=device)
            if mse < best[0]:
                best = (mse, epoch, [p.detach().clone() for p in params])
    if val is None:
        return float(loss.detach())
    with torch.no_grad():
        for p, kept in zip(params, best[2]):
            p.copy_(kept)
    return float(loss.detach()), best[0], best[1]


def pretrain_critic(model, obs: np.ndarray, returns: np.ndarray, cfg: "BCConfig", seed: int) -> dict:
    """Regress the value net onto Monte-Carlo returns of the policy's own rollouts, so that
    PPO's first advantages are not those of an untrained critic (which would push the
    cloned policy around at random). Returns the fit MSE and explained variance."""
    import torch

    policy = model.policy
    policy.set_training_mode(True)
    params = list(policy.mlp_extractor.value_net.parameters()) + list(policy.value_net.parameters())

    def value(x):
        return policy.predict_values(x).squeeze(-1)

    loss = _fit(params, value, obs, returns, cfg, seed)
    policy.set_training_mode(False)
    with torch.no_grad():
        pred = value(torch.as_tensor(obs).to(policy.device).float()).cpu().numpy()
    ev = 1.0 - float(np.var(returns - pred)) / max(float(np.var(returns)), 1e-12)
    return {"critic_mse": loss, "critic_explained_variance": round(ev, 4), "critic_samples": int(len(returns))}


def pretrain_actor(model, obs: np.ndarray, actions: np.ndarray, cfg: BCConfig, seed: int, val: tuple | None = None):
    """Regress the policy's mean action onto `actions` (MSE); returns the final loss (with `val`,
    held-out observations and actions: :func:`_fit`'s triple, the best epoch's weights kept)."""
    policy = model.policy
    policy.set_training_mode(True)
    params = list(policy.mlp_extractor.policy_net.parameters()) + list(policy.action_net.parameters()) + list(policy.features_extractor.parameters())

    def mean_action(x):
        features = policy.extract_features(x, policy.pi_features_extractor)
        return policy.action_net(policy.mlp_extractor.forward_actor(features))

    loss = _fit(params, mean_action, obs, actions, cfg, seed, val)
    policy.set_training_mode(False)
    return loss


class WarmStartState:
    """The progress of a warm start on disk, written after every round so that a stopped run
    resumes at the next round (``sonobot train --resume``), with the same result as one that
    never stopped: each round's data, the model and normalization after its fit, the noise
    generator's state and the per-round figures. ``progress.json`` is written last (renamed
    into place), so a stop while a round is saved leaves the previous round's state intact."""

    def __init__(self, folder) -> None:
        self.folder = Path(folder)

    @property
    def _progress(self):
        return self.folder / "progress.json"

    def exists(self) -> bool:
        """Whether at least one round has been saved."""
        return self._progress.exists()

    def save(self, k: int, ro: Rollout, model, venv, rng: np.random.Generator, rounds: list[dict]) -> None:
        """Save round `k` (its rollout `ro`) and the state after its fit."""
        self.folder.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(self.folder / f"round_{k}.npz", obs=ro.obs, labels=ro.labels, returns=ro.returns, complete=ro.complete,
                 success=np.asarray(ro.success), episode=ro.episode)
        model.save(self.folder / f"model_{k}.zip")
        norm = {"obs_rms": getattr(venv, "obs_rms", None), "ret_rms": getattr(venv, "ret_rms", None)}
        (self.folder / f"norm_{k}.pkl").write_bytes(pickle.dumps(norm))
        tmp = self._progress.with_suffix(".tmp")
        tmp.write_text(json.dumps({"rounds_done": k + 1, "rng": rng.bit_generator.state, "rounds": rounds}))
        os.replace(tmp, self._progress)
        for old in (f"model_{k - 1}.zip", f"norm_{k - 1}.pkl"):
            (self.folder / old).unlink(missing_ok=True)

    def load(self, model, venv, rng: np.random.Generator) -> tuple[int, list[Rollout], list[dict]]:
        """Restore model, normalization and `rng` in place; returns (rounds done, their
        rollouts, their figures). ValueError naming the folder if it is incomplete or corrupt."""
        try:
            progress = json.loads(self._progress.read_text())
            done = int(progress["rounds_done"])
            model.set_parameters(str(self.folder / f"model_{done - 1}.zip"), exact_match=True, device="cpu")
            norm = pickle.loads((self.folder / f"norm_{done - 1}.pkl").read_bytes())
            rollouts = []
            for k in (int(r["round"]) for r in progress["rounds"]):  # from round 1 on when there were no demonstrations
                with np.load(self.folder / f"round_{k}.npz") as z:
                    episode = z["episode"] if "episode" in z.files else np.zeros(len(z["labels"]), dtype=np.int64)  # saved before episodes were: one
                    rollouts.append(Rollout(z["obs"], z["labels"], z["returns"], z["complete"], [float(v) for v in z["success"]], episode))
            rng.bit_generator.state = progress["rng"]
        except (OSError, KeyError, TypeError, ValueError, EOFError, pickle.UnpicklingError) as exc:
            raise ValueError(f"the warm start saved in {self.folder} is incomplete or corrupt ({exc}); "
                             f"delete the folder to start the warm start over") from None
        for key, value in norm.items():
            if value is not None:
                setattr(venv, key, value)
        return done, rollouts, progress["rounds"]

    def remove(self) -> None:
        """Delete the saved state (once the warm start is done and checkpointed)."""
        shutil.rmtree(self.folder, ignore_errors=True)


def warm_start(model, venv, cfg: BCConfig, bound: float, seed: int, progress: bool = True, state: WarmStartState | None = None) -> dict:
    """Round 0 (noisy demonstrations; none when `cfg.episodes` is 0, for a `model` that
    already drives) and `cfg.dagger_rounds` DAgger rounds on `venv`; fits the actor of
    `model` after each. Returns a summary with per-round figures and the
    wall time (of all rounds, those before a stop included).

    With `state`, every round is saved there and a warm start saved there before resumes
    after its last saved round."""
    from stable_baselines3.common.preprocessing import maybe_transpose

    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    # a VecNormalize without norm_obs (p1's images) would only deep-copy the whole data set
    norm = venv.normalize_obs if getattr(venv, "norm_obs", False) else None
    rollouts, rounds, start = [], [], 0 if cfg.episodes else 1  # no demonstrations: the policy drives from round 1
    if state is not None and state.exists():
        start, rollouts, rounds = state.load(model, venv, rng)
        if progress:
            print(f"warm start: resuming after round {start - 1} from {state.folder}", flush=True)
    before = rounds[-1]["wall_s"] if rounds else 0.0  # wall time of the rounds run before a stop

    def wall() -> float:
        return round(before + time.perf_counter() - t0, 1)

    def policy_input(obs: np.ndarray) -> np.ndarray:
        # what the networks take: normalized vectors, or images channel first (the envs give
        # HWC; SB3's predict transposes on its own, the fits here must do it themselves)
        return maybe_transpose(norm(obs) if norm else obs, model.observation_space)

    def act(obs):
        return model.predict(obs, deterministic=True)[0]

    for k in range(start, cfg.dagger_rounds + 1):
        venv.seed(seed + 10_000 * k)
        expert = k == 0
        ro = rollout_labelled(venv, cfg.episodes if expert else cfg.dagger_episodes, None if expert else act,
                              cfg.noise_std if expert else cfg.dagger_noise_std, bound, rng, progress,
                              desc="demonstrations" if expert else f"DAgger round {k}", gamma=model.gamma,
                              expert=cfg.expert_config())
        rollouts.append(ro)
        numbers = [r["round"] for r in rounds] + [k]  # the round each rollout came from
        held = np.concatenate([held_out_rows(r, cfg.val_fraction, seed + 7919 * n) for r, n in zip(rollouts, numbers)])
        data, labels = np.concatenate([r.obs for r in rollouts]), np.concatenate([r.labels for r in rollouts])
        figures = {}
        if held.any():
            loss, val_mse, val_epoch = pretrain_actor(model, policy_input(data[~held]), labels[~held], cfg, seed + k,
                                                      (policy_input(data[held]), labels[held]))
            spread = float(labels[held].var(axis=0).mean())  # what predicting the held-out labels' mean would score
            figures = {"val_mse": val_mse, "val_r2": round(1.0 - val_mse / spread, 4) if spread > 0 else None, "val_epoch": val_epoch,
                       "val_samples": int(held.sum())}
        else:
            loss = pretrain_actor(model, policy_input(data), labels, cfg, seed + k)
        rounds.append({"round": k, "driver": "expert" if expert else "policy", "episodes": len(ro.success),
                       "rollout_success": float(np.mean(ro.success)), "samples": int(len(data)), "final_mse": loss, **figures, "wall_s": wall()})
        if state is not None:
            state.save(k, ro, model, venv, rng, rounds)
        if progress:
            r = rounds[-1]
            held_out = f", held-out MSE {r['val_mse']:.4f} (R² {r['val_r2']}, epoch {r['val_epoch']})" if "val_mse" in r else ""
            print(f"warm start round {k} ({r['driver']} drives): rollout success {r['rollout_success']:.2f}, "
                  f"{r['samples']} samples, fit MSE {loss:.4f}{held_out}", flush=True)
    last = rollouts[-1]  # the critic learns the values of the last (best) rollouts
    x = last.obs[last.complete]
    critic = pretrain_critic(model, policy_input(x), last.returns[last.complete], cfg, seed)
    return {"samples": int(sum(len(r.labels) for r in rollouts)), "final_mse": rounds[-1]["final_mse"], "rounds": rounds, **critic,
            "wall_s": wall()}
