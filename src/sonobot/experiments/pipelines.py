"""``sonobot experiment pipelines``: the paper's pipeline comparison (Table II, Fig. 5).

Trains ours (SR state), p1 (raw RGB → CNN), p2 (CAE latent + direct force and US state) and
p3 (CAE latent only) with the same PPO hyperparameters and budget for several seeds,
evaluates each on the same seeded trials with randomly placed targets, and writes
``results/pipelines.csv`` (pipeline, seed, success rate, efficiency),
``results/pipelines.json`` and ``results/pipelines_curves.png``. Re-run to resume.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

from sonobot.distributed import spread_from_args
from sonobot.experiments.learning import (Arm, StudyOptions, add_study_arguments, aggregate, plot_curves, run_study, study_curves,
                                          study_from_args)
from sonobot.utils.timing import machine, write_csv, write_json

PAPER_TABLE_II = {"p1": 0.63, "p2": 0.83, "p3": 0.85, "ours": 0.93}
"""Success rates of the paper's Table II."""


@dataclass(frozen=True)
class Config(StudyOptions):
    """Settings of ``sonobot experiment pipelines``."""

    root: str = "runs/pipelines"
    """Folder of the run directories (re-run to resume)."""
    pipelines: tuple[Literal["ours", "p1", "p2", "p3"], ...] = ("ours", "p1", "p2", "p3")
    """Pipelines to train and evaluate (Table II's rows)."""


def add_arguments(parser) -> None:
    add_study_arguments(parser, options=Config)


def run(args) -> int:
    study = study_from_args(args)
    arms = [Arm(name=p, pipeline=p) for p in args.pipelines]
    rows = run_study(study, arms, spread_from_args(args))
    out = Path(args.out_dir)
    write_csv(out / "pipelines.csv", rows, ("pipeline", "seed", "success_rate", "efficiency_mean", "efficiency_std",
                                             "time_to_image_s", "force_mean", "safety_violations", "episodes", "train_wall_s"))
    summary = aggregate(rows, arms)
    for name, s in summary.items():
        s["paper_success_rate"] = PAPER_TABLE_II[name]
    summary["study"] = {"steps": study.steps, "seeds": study.seeds, "episodes": study.episodes, "eval_seed": study.eval_seed,
                        "bc": asdict(study.bc), "env_options": dict(study.env_options),
                        "ppo": {k: v for k, v in asdict(study.ppo).items() if k != "net_arch"}}
    summary["machine"] = machine()  # of this run; cached evaluations may come from an earlier one
    write_json(out / "pipelines.json", summary)
    centres, curves = study_curves(study, arms)
    plot_curves(centres, curves, out / "pipelines_curves.png", f"Pipelines (Fig. 5): {study.seeds} seeds, {study.steps} steps")
    for a in arms:
        s = summary[a.name]
        print(f"{a.name:<5} success {100 * s['success_rate']:5.1f}% ± {100 * s['success_rate_std']:.1f}  (paper {100 * PAPER_TABLE_II[a.name]:.0f}%)")
    print(f"wrote {out / 'pipelines.csv'}, {out / 'pipelines.json'}, {out / 'pipelines_curves.png'}")
    return 0
