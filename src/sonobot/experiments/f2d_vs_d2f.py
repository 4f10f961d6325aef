"""``sonobot experiment f2d-vs-d2f``: force-to-displacement against displacement-to-force
control (paper Section III-C, Fig. 6).

The ours pipeline trained with action_mode "force" (F2D: the action is a desired contact
force) and "position" (D2F: the action is a displacement increment) on soft phantoms whose
stiffness is drawn per episode and unknown to the agent; same PPO hyperparameters, budget
and seeds. Neither arm is warm-started (the privileged demonstrations exist only for F2D).
Writes ``results/f2d_vs_d2f.json``, ``results/f2d_vs_d2f.csv`` and ``results/f2d_vs_d2f.png``
(reward and success curves of the training episodes). With ``--budget-episodes N`` also the reward each run's
policy has reached at every checkpoint budget, on N deterministic episodes (``results/f2d_vs_d2f_checkpoints.png``):
the training curves' first bins average the still untrained policy. Re-run to resume.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from sonobot.agents.bc import BCConfig
from sonobot.distributed import spread_from_args
from sonobot.experiments.learning import (Arm, StudyOptions, add_study_arguments, aggregate, plot_curves, run_study, seed_mean, seed_std,
                                          study_checkpoint_rewards, study_curves, study_from_args)
from sonobot.utils.timing import machine, write_csv, write_json

ARMS = [Arm(name="f2d", pipeline="ours", action_mode="force"), Arm(name="d2f", pipeline="ours", action_mode="position")]
SOFT_STIFFNESS = (1.0, 6.0)
"""N/mm: the range the phantom stiffness is drawn from per episode (as in the force-tracking experiment)."""


def rounded(values) -> list:
    """`values` rounded for JSON, NaN as None."""
    return [None if np.isnan(v) else round(float(v), 3) for v in values]


@dataclass(frozen=True)
class Config(StudyOptions):
    """Settings of ``sonobot experiment f2d-vs-d2f``."""

    root: str = "runs/f2d_vs_d2f"
    """Folder of the run directories (re-run to resume)."""
    budget_episodes: int = 0
    """Also evaluate every run's checkpoint at each checkpoint budget on this many deterministic episodes (the reward reached at that budget; cached in the run dirs); 0: not."""


def add_arguments(parser) -> None:
    add_study_arguments(parser, options=Config)


def higher_everywhere(f: np.ndarray, d: np.ndarray) -> bool:
    """Whether curve `f` is above curve `d` wherever both have a value (and they share one)."""
    both = ~np.isnan(f) & ~np.isnan(d)
    return bool(both.any() and np.all(f[both] > d[both]))


def add_checkpoint_rewards(study, summary: dict, out: Path, episodes: int) -> None:
    """The reward each run reached at every checkpoint budget (`episodes` per checkpoint) into `summary`, and its plot."""
    budgets, rewards = study_checkpoint_rewards(study, ARMS, episodes)
    for name in ("f2d", "d2f"):
        per_seed = rewards[name]["checkpoint_reward"]
        summary[name]["checkpoint_reward_mean"] = rounded(seed_mean(per_seed))
        summary[name]["checkpoint_reward_per_seed"] = [rounded(row) for row in per_seed]
        summary[name]["checkpoint_reward_seed_std"] = rounded(seed_std(per_seed))
    summary["checkpoint_steps"] = [int(b) for b in budgets]
    summary["checkpoint_episodes"] = episodes
    summary["f2d_higher_checkpoint_reward_at_every_budget"] = higher_everywhere(
        np.array(summary["f2d"]["checkpoint_reward_mean"], float), np.array(summary["d2f"]["checkpoint_reward_mean"], float))
    plot_curves(budgets, rewards, out / "f2d_vs_d2f_checkpoints.png",
                f"F2D vs D2F: each checkpoint, {episodes} episodes, {study.seeds} seeds",
                panels=(("checkpoint_reward", "episode reward of the checkpoint"),))


def run(args) -> int:
    study_from_args(args)  # resolves the options first (--config, --set)
    if args.budget_episodes < 0:
        raise ValueError(f"--budget-episodes must be >= 0, got {args.budget_episodes}")
    study = replace(study_from_args(args, stiffness_range=SOFT_STIFFNESS), bc=BCConfig())
    rows = run_study(study, ARMS, spread_from_args(args))
    out = Path(args.out_dir)
    write_csv(out / "f2d_vs_d2f.csv", rows, ("arm", "action_mode", "seed", "success_rate", "efficiency_mean", "force_mean",
                                              "force_std", "safety_violations", "episodes", "train_wall_s"))
    centres, curves = study_curves(study, ARMS, n_bins=10)
    summary = aggregate(rows, ARMS)
    for name in ("f2d", "d2f"):
        per_seed = curves[name]["episode_reward"]
        summary[name]["reward_curve_mean"] = rounded(seed_mean(per_seed))
        summary[name]["reward_curve_per_seed"] = [rounded(row) for row in per_seed]
        summary[name]["reward_curve_seed_std"] = rounded(seed_std(per_seed))
    summary["budget_steps"] = [round(float(c)) for c in centres]
    summary["f2d_higher_reward_at_every_budget"] = higher_everywhere(
        np.array(summary["f2d"]["reward_curve_mean"], float), np.array(summary["d2f"]["reward_curve_mean"], float))
    if args.budget_episodes:
        add_checkpoint_rewards(study, summary, out, args.budget_episodes)
    summary["study"] = {"steps": study.steps, "seeds": study.seeds, "episodes": study.episodes, "eval_seed": study.eval_seed,
                        "env_options": dict(study.env_options)}
    summary["machine"] = machine()  # of this run; cached evaluations may come from an earlier one
    write_json(out / "f2d_vs_d2f.json", summary)
    plot_curves(centres, curves, out / "f2d_vs_d2f.png", f"F2D vs D2F (Fig. 6): stiffness {SOFT_STIFFNESS} N/mm unknown, {study.seeds} seeds")
    for a in ARMS:
        s = summary[a.name]
        print(f"{a.name}: success {100 * s['success_rate']:5.1f}% ± {100 * s['success_rate_std']:.1f}")
    print(f"F2D above D2F at every budget: {summary['f2d_higher_reward_at_every_budget']}")
    if args.budget_episodes:
        print(f"F2D's checkpoints above D2F's at every budget: {summary['f2d_higher_checkpoint_reward_at_every_budget']}")
    print(f"wrote {out / 'f2d_vs_d2f.json'}, {out / 'f2d_vs_d2f.csv'}, {out / 'f2d_vs_d2f.png'}")
    return 0
