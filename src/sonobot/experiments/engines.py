"""``sonobot experiment engines``: SB3 against RLlib PPO on the same env, seeds and hyperparameters.

Runs :mod:`sonobot.experiments.ppo_runs` twice on one training config (default
configs/train/ppo_paper.toml: the paper's pipeline from scratch, with nothing only one engine
offers): on SB3 (``results/runs/sb3_s{seed}``, ``envs`` processes) and on RLlib
(``results/runs/rllib_s{seed}``, ``env_runners`` sampling processes of one env each). Each final
policy runs alone on ``final_episodes`` held-out episodes. The engines agree where their ranges
over seeds (min to max) overlap, for the training reward of the last bin of PPO steps (SB3: the
mean return of the episodes ending there; RLlib: the mean of its iterations' running
``episode_return_mean``) and for the final success.

Writes ``--json`` (default results/engines.json: ``sb3``, ``rllib`` (each a ppo-runs result),
``agree``) and the PNG beside it (training reward vs PPO steps, mean and min-max band per engine).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.experiments import ppo_runs
from sonobot.utils.timing import write_json


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment engines``."""

    train_config: str = "configs/train/ppo_paper.toml"
    """The ``sonobot train --config`` file of every run (both engines must support it)."""
    seeds: tuple[int, ...] = (0, 1, 2)
    """Training seeds, one run per engine each."""
    steps: int = 100_000
    """PPO steps per run."""
    envs: int = 2
    """SB3: environment processes per run."""
    env_runners: int = 2
    """RLlib: sampling processes per run, one env each."""
    checkpoint_every: int = 20_000
    """Checkpoint (SB3) and export (RLlib) period in steps."""
    final_episodes: int = 100
    """Held-out episodes of each final policy."""
    eval_seed: int = 70_000
    """Seed of the first held-out episode."""
    curve_bins: int = 10
    """Bins of PPO steps of the training-reward curves."""
    sets: tuple[str, ...] = ()
    """``--set KEY=VALUE`` overrides of the training config (e.g. a tiny PPO for a smoke run)."""
    run_dirs: str = "results/runs"
    """Folder of the runs ``sb3_s{seed}`` and ``rllib_s{seed}``."""
    json: str = "results/engines.json"
    """The JSON to write (and the PNG beside it)."""


ENGINES = ("sb3", "rllib")


def add_arguments(parser) -> None:
    add_config_arguments(parser, Config)


def last_rewards(result: dict) -> list[float]:
    """Each run's training reward in the last bin that has one."""
    out = []
    for run in result["runs"]:
        values = [v for v in run["training_curve"]["episode_reward"] if v is not None]
        if values:
            out.append(values[-1])
    return out


def overlap(a: list[float], b: list[float]) -> bool:
    """Whether the ranges [min, max] of `a` and of `b` meet (False if either is empty)."""
    return bool(a and b and max(min(a), min(b)) <= min(max(a), max(b)))


def plot(out: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for engine in ENGINES:
        curves = [run["training_curve"] for run in out[engine]["runs"]]
        x = np.array(curves[0]["step"])
        values = np.array([[np.nan if v is None else v for v in c["episode_reward"]] for c in curves], float)
        ok = np.isfinite(values).any(axis=0)
        if not ok.any():
            continue
        (line,) = ax.plot(x[ok], np.nanmean(values[:, ok], 0), marker="o", markersize=3, label=f"{engine}, mean of {len(curves)} seeds")
        ax.fill_between(x[ok], np.nanmin(values[:, ok], 0), np.nanmax(values[:, ok], 0), color=line.get_color(), alpha=0.2)
    ax.set_xlabel("PPO steps")
    ax.set_ylabel("training episode reward")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("PPO from scratch on SB3 and on RLlib: same env, seeds and settings (band: min-max over seeds)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args) -> int:
    cfg = config_from_args(args, Config)
    base = ppo_runs.Config(train_config=cfg.train_config, seeds=cfg.seeds, steps=cfg.steps, envs=cfg.envs, env_runners=cfg.env_runners,
                           checkpoint_every=cfg.checkpoint_every, eval_every=0, final_episodes=cfg.final_episodes, eval_seed=cfg.eval_seed,
                           sets=cfg.sets, curve_bins=cfg.curve_bins, run_dirs=cfg.run_dirs)
    out = {engine: ppo_runs.study(replace(base, engine=engine, name=engine)) for engine in ENGINES}
    rewards = {e: last_rewards(out[e]) for e in ENGINES}
    success = {e: [r["final"]["success_rate"] for r in out[e]["runs"]] for e in ENGINES}
    out["agree"] = {"last_reward": {**rewards, "overlap": overlap(rewards["sb3"], rewards["rllib"])},
                    "final_success": {**success, "overlap": overlap(success["sb3"], success["rllib"])}}
    out["agree"]["within_spread"] = out["agree"]["last_reward"]["overlap"] and out["agree"]["final_success"]["overlap"]
    write_json(cfg.json, out)
    plot(out, Path(cfg.json).with_suffix(".png"))
    for e in ENGINES:
        print(f"{e:<6} last-bin reward {rewards[e]}  final success {success[e]}")
    print(f"within the seeds' spread: {out['agree']['within_spread']}; wrote {cfg.json}")
    return 0
