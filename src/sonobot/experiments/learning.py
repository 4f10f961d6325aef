"""Shared machinery of the learning experiments (``pipelines``, ``f2d-vs-d2f``).

A *study* trains several variants ("arms": a pipeline and an action mode) with the same PPO
hyperparameters and budget for several seeds, evaluates every final policy on the same
seeded episodes, and draws the learning curves (mean and spread over seeds).

Every run lives in ``ROOT/{arm}__s{seed}/`` (a ``sonobot train`` run directory). Re-running
the experiment command skips finished runs, resumes interrupted ones from their last
checkpoint (``sonobot train --resume``) and reuses cached evaluations, so a study longer than
a session is finished by running the same command again. A resume goes through
:func:`sonobot.agents.train.train`: the run's logs are appended (rows past the checkpoint
dropped), its wall time sums the segments (wall_time.csv, summed by :func:`train_and_evaluate`),
a corrupt latest checkpoint is fallen back from, and a study re-run with other options than a
run's applies ``--envs`` and ``--checkpoint-every`` and refuses the rest, naming them.
"""

from __future__ import annotations

import csv
import json
import warnings
from dataclasses import dataclass, field, fields, make_dataclass
from functools import partial
from pathlib import Path

import numpy as np

from sonobot.agents.bc import BCConfig
from sonobot.agents.train import (PPOConfig, TrainConfig, add_env_arguments, add_expert_arguments, add_ppo_arguments, can_resume, env_options_from_args,
                                  expert_options_from_args, finished_checkpoint, ppo_config_from_args, train)
from sonobot.agents.rundir import wall_seconds
from sonobot.config import add_config_arguments, config_from_args
from sonobot.distributed import Spread, add_spread_arguments, fan_out
from sonobot.utils.timing import write_json


@dataclass(frozen=True)
class Arm:
    """One variant of a study."""

    name: str
    """Label in files and plots (e.g. "ours", "f2d")."""
    pipeline: str
    """Observation pipeline (see sonobot.agents.pipelines.PIPELINES)."""
    action_mode: str = "force"
    """"force" (F2D) or "position" (D2F)."""


@dataclass(frozen=True)
class StudyBudget:
    """Budget, seeds, evaluation and run folder of a study (the same for every arm)."""

    steps: int = 1_000_000
    """PPO steps per run (paper: 1M)."""
    seeds: int = 3
    """Training seeds per arm (0 .. seeds-1)."""
    episodes: int = 100
    """Evaluation episodes per trained policy."""
    eval_seed: int = 1000
    """Seed of the first evaluation episode (training uses seeds from 0)."""
    envs: int = 2
    """Environment processes per run."""
    root: str = "runs/study"
    """Folder of the run directories (re-run to resume)."""
    checkpoint_every: int = 20_000
    """Checkpoint period (steps): what an interruption can lose."""

    def __post_init__(self) -> None:
        if self.steps < 1 or self.seeds < 1 or self.episodes < 1 or self.envs < 1:
            raise ValueError(f"steps, seeds, episodes and envs must be >= 1, got {self.steps}, {self.seeds}, {self.episodes}, {self.envs}")


@dataclass(frozen=True)
class StudyConfig(StudyBudget):
    """A study as it runs: its budget and what every arm shares."""

    sr_checkpoint: str | None = None
    """SR checkpoint for the pipelines that need one."""
    env_options: tuple = ()
    """Env options as (key, value) pairs, the same for every arm."""
    ppo: PPOConfig = PPOConfig()
    """PPO hyperparameters, the same for every arm."""
    bc: BCConfig = BCConfig()
    """Warm start, the same for every arm that can use it (F2D only; none by default, as the paper)."""


@dataclass(frozen=True)
class StudyOptions(StudyBudget):
    """Settings of a learning experiment (the PPO, expert and env options of ``sonobot train`` are set by their option
    names: ``n_steps``, ``expert_press_force``, ``phantom``...)."""

    sr: str | None = None
    """SR checkpoint (ours, p2, p3); none: the shipped policy's."""
    bc_episodes: int = 0
    """Warm start: behaviour-cloning episodes of the privileged controller (F2D arms only; 0: none, as the paper)."""
    dagger_rounds: int = 0
    """Warm start: DAgger rounds after the behaviour cloning."""
    out_dir: str = "results"
    """Folder to write the study's CSV, JSON and PNG into."""


def add_study_arguments(parser, root: str | None = None, options: type = StudyOptions) -> None:
    """Options of a learning experiment: the hand-written ones of ``sonobot train`` (PPO, expert, env) and those
    generated from `options` (a :class:`StudyOptions`; `root` replaces its default run folder)."""
    add_ppo_arguments(parser)
    add_expert_arguments(parser)
    add_env_arguments(parser)
    add_spread_arguments(parser)
    if root is not None:
        options = make_dataclass(options.__name__, [("root", str, field(default=root))], bases=(options,), frozen=True)
    add_config_arguments(parser, options)


def study_from_args(args, **env_defaults) -> StudyConfig:
    """The study that parsed `args` ask for (``--config``, ``--set`` and the options; `env_defaults` under the env options)."""
    options = config_from_args(args)
    opts = {**env_defaults, **env_options_from_args(args)}
    if args.sr is None:
        from sonobot.agents.policy import PRETRAINED_DIR

        args.sr = str(PRETRAINED_DIR / "sr.pt")
    budget = {f.name: getattr(options, f.name) for f in fields(StudyBudget)}
    return StudyConfig(**budget, sr_checkpoint=args.sr, env_options=tuple(sorted(opts.items())),
                       ppo=ppo_config_from_args(args),
                       bc=BCConfig(episodes=args.bc_episodes, dagger_rounds=args.dagger_rounds, **expert_options_from_args(args)))


def train_config(study: StudyConfig, arm: Arm, seed: int) -> TrainConfig:
    """The `sonobot train` configuration of one run of the study."""
    return TrainConfig(pipeline=arm.pipeline, action_mode=arm.action_mode, steps=study.steps, seed=seed, envs=study.envs,
                       run_dir=str(Path(study.root) / f"{arm.name}__s{seed}"),
                       sr_checkpoint=study.sr_checkpoint if arm.pipeline != "p1" else None,
                       checkpoint_every=study.checkpoint_every, env_options=dict(study.env_options), ppo=study.ppo,
                       bc=study.bc if arm.action_mode == "force" else BCConfig())


def _finished(cfg: TrainConfig) -> Path | None:
    return finished_checkpoint(Path(cfg.run_dir), cfg.steps)


def train_and_evaluate(study: StudyConfig, arm: Arm, seed: int) -> dict:
    """Train (or resume, or skip) one run and evaluate its final policy (cached in the run dir)."""
    from sonobot.agents.policy import TrainedPolicy
    from sonobot.evaluation import evaluate

    cfg = train_config(study, arm, seed)
    run_dir = Path(cfg.run_dir)
    ckpt = _finished(cfg)
    if ckpt is None:  # train() appends its wall time to wall_time.csv
        ckpt = train(cfg, resume=can_resume(run_dir))
    cache = run_dir / f"eval_{ckpt.name}_{study.eval_seed}_{study.episodes}.json"
    if cache.exists():
        summary = json.loads(cache.read_text())
    else:
        policy = TrainedPolicy(ckpt)
        env = policy.make_env(terminate_on_success=True)
        summary, _ = evaluate(env, policy.act, study.episodes, study.eval_seed, desc=f"evaluate {arm.name} s{seed}")
        env.close()
        write_json(cache, summary)
    wall = wall_seconds(run_dir)
    bc_path = run_dir / "bc.json"
    warm = json.loads(bc_path.read_text()).get("wall_s") if bc_path.exists() else None
    if wall is not None and warm is not None:
        wall += warm  # the warm start (demonstrations, DAgger) is part of the training budget
    return {"arm": arm.name, "pipeline": arm.pipeline, "action_mode": arm.action_mode, "seed": seed,
            "checkpoint": str(ckpt), "train_wall_s": wall, **summary}


def learning_curve(run_dir: Path, bins: np.ndarray, max_timesteps: float = np.inf) -> dict[str, np.ndarray]:
    """Mean episode reward, success rate and ``coupled`` share (episodes with a coupled US image at some step: a
    mean force while coupled above 0) of the episodes ending in each bin of timesteps (those past the last edge count
    in the last bin), leaving out episodes ending after `max_timesteps`."""
    path = run_dir / "curves.csv"
    rows = [r for r in csv.DictReader(path.open()) if float(r["timesteps"]) <= max_timesteps] if path.exists() else []
    t = np.array([float(r["timesteps"]) for r in rows])
    values = {"episode_reward": lambda r: float(r["episode_reward"]), "success": lambda r: float(r["success"]),
              "coupled": lambda r: float(float(r["force_mean_n"]) > 0)}
    out = {}
    for key, value in values.items():
        v = np.array([value(r) for r in rows])
        idx = np.digitize(t, bins[1:-1]) if t.size else np.array([], dtype=int)
        out[key] = np.array([v[idx == i].mean() if np.any(idx == i) else np.nan for i in range(len(bins) - 1)])
    return out


def study_curves(study: StudyConfig, arms: list[Arm], n_bins: int = 20) -> tuple[np.ndarray, dict]:
    """Bin centres (steps) and, per arm, the curves of every seed stacked (seeds x bins)."""
    bins = np.linspace(0, study.steps, n_bins + 1)
    centres = 0.5 * (bins[1:] + bins[:-1])
    curves = {}
    for arm in arms:
        per_seed = [learning_curve(Path(train_config(study, arm, s).run_dir), bins) for s in range(study.seeds)]
        curves[arm.name] = {k: np.stack([c[k] for c in per_seed]) for k in ("episode_reward", "success")}
    return centres, curves


def checkpoint_budgets(study: StudyConfig) -> np.ndarray:
    """The budgets (steps) at which every run of `study` saved a checkpoint: multiples of its checkpoint period."""
    return np.arange(study.checkpoint_every, study.steps + 1, study.checkpoint_every)


def checkpoint_at(run_dir: Path, budget: int, every: int) -> Path | None:
    """The checkpoint a run saved at `budget` steps: its first at or past `budget` and short of `budget` + `every`
    (checkpoints are saved on the first step past each multiple of `every`); None if it has none there."""
    found = []
    for path in (run_dir / "checkpoints").glob("step_*"):
        steps = path.name.removeprefix("step_")
        if path.is_dir() and steps.isdigit() and budget <= int(steps) < budget + every:
            found.append((int(steps), path))
    return min(found)[1] if found else None


def episode_reward(env, act, seed: int) -> float:
    """Summed reward of one episode of `act` from ``env.reset(seed=seed)`` to termination or truncation."""
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        total += float(reward)
        done = terminated or truncated
    return total


def checkpoint_reward(ckpt: Path, episodes: int, eval_seed: int) -> float:
    """Mean summed reward of the policy at `ckpt` over `episodes` deterministic episodes (reset seeds `eval_seed`, +1,
    ...) in the run's own training env: the reward the run has reached at that budget. Each episode's reward is cached
    in the run directory (``reward_{checkpoint}_{eval_seed}_{episodes}.json``)."""
    from sonobot.agents.policy import TrainedPolicy

    cache = ckpt.parent.parent / f"reward_{ckpt.name}_{eval_seed}_{episodes}.json"
    if cache.exists():
        rewards = json.loads(cache.read_text())["episode_reward"]
    else:
        policy = TrainedPolicy(ckpt)
        env = policy.make_env()
        rewards = [round(episode_reward(env, policy.act, eval_seed + k), 4) for k in range(episodes)]
        env.close()
        write_json(cache, {"checkpoint": str(ckpt), "eval_seed": eval_seed, "episode_reward": rewards})
    return float(np.mean(rewards))


def study_checkpoint_rewards(study: StudyConfig, arms: list[Arm], episodes: int) -> tuple[np.ndarray, dict]:
    """The checkpoint budgets and, per arm, :func:`checkpoint_reward` of every seed at each (seeds x budgets; nan where
    a run has no checkpoint at a budget), on the same `episodes` episodes from the study's evaluation seed."""
    budgets = checkpoint_budgets(study)
    out = {}
    for arm in arms:
        rows = []
        for seed in range(study.seeds):
            run_dir = Path(train_config(study, arm, seed).run_dir)
            ckpts = [checkpoint_at(run_dir, int(b), study.checkpoint_every) for b in budgets]
            rows.append([np.nan if c is None else checkpoint_reward(c, episodes, study.eval_seed) for c in ckpts])
        out[arm.name] = {"checkpoint_reward": np.array(rows, dtype=float).reshape(study.seeds, budgets.size)}
    return budgets, out


def seed_mean(curve: np.ndarray) -> np.ndarray:
    """Mean over seeds (axis 0) of a (seeds x bins) curve; nan where no seed has an episode."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(curve, 0)


def seed_std(curve: np.ndarray) -> np.ndarray:
    """Population std over seeds (axis 0) of a (seeds x bins) curve, as for the success
    spreads; nan where no seed has an episode."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanstd(curve, 0)


CURVE_PANELS = (("episode_reward", "episode reward"), ("success", "rollout success rate"))
"""The panels of :func:`plot_curves` by default: (key of the curves, y label)."""


def plot_curves(centres: np.ndarray, curves: dict, path: Path, title: str, panels=CURVE_PANELS) -> None:
    """Mean over seeds (line) and min-max spread (band) of each panel's curve (default: reward and success rate)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(max(5.5 * len(panels), 7.0), 4), squeeze=False)
    axes = axes[0]
    keys = [key for key, _ in panels]
    for name, c in curves.items():
        for ax, key in zip(axes, keys):
            with warnings.catch_warnings():  # bins without episodes (all-nan columns) stay empty
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, hi = np.nanmin(c[key], 0), np.nanmax(c[key], 0)
            mean = seed_mean(c[key])
            ok = np.isfinite(mean)  # bins where some seed ended an episode: joined over the empty ones
            (line,) = ax.plot(centres[ok], mean[ok], label=name, marker="o" if not ok.all() else None, markersize=3)
            ax.fill_between(centres[ok], lo[ok], hi[ok], color=line.get_color(), alpha=0.2)
    for ax, (_, label) in zip(axes, panels):
        ax.set_ylabel(label)
        ax.set_xlabel("PPO steps")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run_study(study: StudyConfig, arms: list[Arm], spread: Spread = Spread()) -> list[dict]:
    """Every arm x seed, trained and evaluated; the per-run rows. `spread`: the runs as Ray tasks
    of ``study.envs`` CPUs each (their run folders on a disk every node sees), rows in the same order."""
    return fan_out(partial(_train_and_evaluate_run, study), [(arm, seed) for arm in arms for seed in range(study.seeds)], spread,
                   cpus=study.envs)


def _train_and_evaluate_run(study: StudyConfig, run: tuple[Arm, int]) -> dict:
    return train_and_evaluate(study, *run)


def aggregate(rows: list[dict], arms: list[Arm]) -> dict:
    """Per arm: mean and std over seeds of success rate and efficiency, and the per-seed values."""
    out = {}
    for arm in arms:
        mine = [r for r in rows if r["arm"] == arm.name]
        sr = np.array([r["success_rate"] for r in mine])
        eff = np.array([r["efficiency_mean"] for r in mine if r["efficiency_mean"] is not None])
        out[arm.name] = {"pipeline": arm.pipeline, "action_mode": arm.action_mode,
                         "success_rate": round(float(sr.mean()), 4), "success_rate_std": round(float(sr.std()), 4),
                         "success_rate_per_seed": sr.tolist(),
                         "efficiency_mean": round(float(eff.mean()), 4) if eff.size else None,
                         "safety_violations": int(sum(r["safety_violations"] for r in mine)),
                         "train_wall_s": [r["train_wall_s"] for r in mine]}
    return out
