"""``sonobot experiment ppo-runs``: PPO runs of one training config over seeds, on held-out episodes.

Trains one ``sonobot train`` run per seed from one training config in ``RUN_DIRS/{name}_s{seed}``:
a finished run is skipped, an interrupted one resumed (``--resume``), so the command finishes a
study longer than a session when run again (commit the run folders' resumable state as it goes).
Each run evaluates its policy alone every ``eval_every`` PPO steps on the same held-out seeded
episodes (``eval_seed`` ..), and its last policy on ``final_episodes`` episodes from that seed.

Two uses (configs/finetune.toml, configs/scratch.toml):

- **PPO fine-tuning** (configs/train/ppo_finetune.toml: PPO from the shipped ``general``, a
  behaviour-cloning + DAgger warm start of the privileged controller, with an asymmetric critic).
  A training config with ``init_from`` has a warm start: it is evaluated on the same episodes
  (step 0 of every curve, and the finals), and the target is read: the mean final success over
  seeds at least the warm start's plus one standard error (sqrt(p (1 - p) / n)), the mean
  efficiency not lower.
- **PPO from scratch** (configs/train/ppo_scratch.toml: the paper's pipeline, no demonstrations,
  the actor on the SR state of the RGB image alone; ``sr``: its SR model, default the shipped one).

Writes ``--json`` (default results/ppo_runs.json): ``warm_start`` (its summaries, or null),
``runs`` (per seed: PPO steps, the held-out curve, the training curve of episode reward and
success, the final summary), ``final`` (mean, min and max over seeds) and ``target`` (or null);
and the PNG beside it (held-out success and efficiency and training reward vs PPO steps: mean
over seeds, min-max band, the warm start's line).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.agents.rundir import run_folder, wall_seconds
from sonobot.agents.train import finished_checkpoint
from sonobot.utils.timing import machine, write_json

CURVE_KEYS = ("success_rate", "efficiency_mean", "force_mean", "force_std", "time_to_image_s", "safety_violations", "touchdown_offset_mm")
"""What the curve and the finals keep of an evaluation summary."""


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment ppo-runs``."""

    train_config: str = "configs/train/ppo_finetune.toml"
    """The ``sonobot train --config`` file of every run (its ``init_from``, if any, is the warm start)."""
    name: str = "ft"
    """Prefix of the run folders, ``{name}_s{seed}``."""
    seeds: tuple[int, ...] = (1, 2, 3)
    """Training seeds, one run each."""
    steps: int = 204_800
    """PPO steps per run."""
    envs: int = 2
    """Environment processes per run (SB3; RLlib: env_runners)."""
    engine: Literal["sb3", "rllib"] = "sb3"
    """PPO's engine (``sonobot train --engine``); an unfinished run resumes on either."""
    env_runners: int = 2
    """RLlib: sampling processes, one env each."""
    checkpoint_every: int = 8192
    """Checkpoint period (steps): what an interruption can lose."""
    eval_every: int = 16_384
    """PPO steps between two held-out evaluations of a run (0: none during training; RLlib runs have none)."""
    eval_episodes: int = 40
    """Episodes of each held-out evaluation of the curve."""
    eval_seed: int = 70_000
    """Seed of the first held-out episode (training uses 0 .. and 100 000 ..); fixed before the runs, never tuned on."""
    final_episodes: int = 100
    """Episodes of the final evaluations (the warm start's and each run's last policy), from eval_seed."""
    sets: tuple[str, ...] = ()
    """``--set KEY=VALUE`` overrides of the training config (e.g. a tiny PPO for a smoke run)."""
    sr: str | None = None
    """SR checkpoint of runs without a warm start, for the pipelines that read one (none: the shipped sr.pt)."""
    curve_bins: int = 20
    """Bins of PPO steps of the training curve (episode reward and success of the rollouts)."""
    run_dirs: str = "results/runs"
    """Folder of the runs ``{name}_s{seed}`` (their resumable state is committed there as they go)."""
    json: str = "results/ppo_runs.json"
    """The JSON to write (and the PNG beside it)."""


def add_arguments(parser) -> None:
    add_config_arguments(parser, Config)


def train_config_path(name: str) -> Path:
    """`name` as given, else under the repository (configs/train/... from any working directory)."""
    from sonobot.reproduce import ROOT

    for path in (Path(name), ROOT / name):
        if path.is_file():
            return path
    raise ValueError(f"--train-config {name!r}: no such file (here or under {ROOT})")


def _summary(d: dict) -> dict:
    return {k: d.get(k) for k in CURVE_KEYS} | {"episodes": d["episodes"]}


def evaluated(policy_path: str, env_options: dict, episodes: int, seed: int, cache: Path) -> dict:
    """The summary of `episodes` seeded episodes (from `seed`) of the policy at `policy_path` alone on
    `env_options`, cached in `cache` (one JSON)."""
    if cache.exists():
        return json.loads(cache.read_text())
    from sonobot.agents.policy import policy_or_shipped
    from sonobot.evaluation import evaluate

    policy = policy_or_shipped(policy_path)
    env = policy.make_env(terminate_on_success=True, **env_options)
    summary, _ = evaluate(env, policy.act, episodes, seed, desc=f"evaluate {Path(policy_path).name}")
    env.close()
    write_json(cache, summary)
    return summary


def train_run(cfg: Config, seed: int, sr: str | None) -> Path:
    """Train, resume or skip the run of `seed` (from the SR checkpoint `sr` if not None); its last checkpoint."""
    import argparse

    from sonobot.agents import train as T

    run_dir = run_folder(cfg.run_dirs, cfg.name, seed)
    last = finished_checkpoint(run_dir, cfg.steps)
    if last is not None:
        return last
    argv = ["--run-dir", str(run_dir), "--seed", str(seed), "--steps", str(cfg.steps), "--checkpoint-every", str(cfg.checkpoint_every)]
    if cfg.engine == "rllib":
        argv += ["--engine", "rllib", "--env-runners", str(cfg.env_runners), "--envs-per-env-runner", "1"]
    else:
        argv += ["--envs", str(cfg.envs), "--eval-every", str(cfg.eval_every), "--eval-episodes", str(cfg.eval_episodes),
                 "--eval-seed", str(cfg.eval_seed)]
    if T.can_resume(run_dir):
        argv.append("--resume")
    else:
        argv += ["--config", str(train_config_path(cfg.train_config))] + [a for s in cfg.sets for a in ("--set", s)]
        argv += ["--sr", sr] if sr else []
    parser = argparse.ArgumentParser(prog="sonobot train")
    T.add_arguments(parser)
    T.run(parser.parse_args(argv))
    return T.latest_checkpoint(run_dir)


def curve(run_dir: Path, warm: dict | None) -> list[dict]:
    """The run's held-out evaluations by PPO step (the warm start's at step 0, if any)."""
    rows = [{"step": 0, **_summary(warm)}] if warm else []
    for path in (run_dir / "eval").glob("step_*/summary.json"):
        rows.append({"step": int(path.parent.name.removeprefix("step_")), **_summary(json.loads(path.read_text()))})
    return sorted(rows, key=lambda r: r["step"])


def training_curve(run_dir: Path, steps: int, bins: int) -> dict:
    """Mean episode reward and success of the training rollouts ending in each of `bins` bins of PPO steps
    (an RLlib run: the mean of its iterations' ``episode_return_mean``, success unknown)."""
    import csv

    from sonobot.experiments.learning import learning_curve

    edges = np.linspace(0, steps, bins + 1)
    if (run_dir / "rllib.json").exists():
        rows = [r for r in csv.DictReader((run_dir / "progress.csv").open()) if r["episode_return_mean"]]
        t = np.array([float(r["timesteps"]) for r in rows])
        v = np.array([float(r["episode_return_mean"]) for r in rows])
        idx = np.digitize(t, edges[1:-1]) if t.size else np.array([], dtype=int)
        c = {"episode_reward": np.array([v[idx == i].mean() if np.any(idx == i) else np.nan for i in range(bins)]),
             "success": np.full(bins, np.nan)}
    else:
        c = learning_curve(run_dir, edges)
    return {"step": ((edges[:-1] + edges[1:]) / 2).tolist(),
            **{k: [None if np.isnan(v) else round(float(v), 4) for v in c[k]] for k in ("episode_reward", "success")}}


def spread(values: list) -> dict:
    """Mean, min and max of the values that are not None (None where none is)."""
    v = [x for x in values if x is not None]
    return {"mean": round(float(np.mean(v)), 4), "min": min(v), "max": max(v)} if v else {"mean": None, "min": None, "max": None}


def verdict(warm: dict, finals: list[dict]) -> dict:
    """The target: mean final success >= the warm start's + one standard error, mean efficiency not lower."""
    p, n = warm["success_rate"], warm["episodes"]
    se = math.sqrt(p * (1 - p) / n)
    success = spread([f["success_rate"] for f in finals])["mean"]
    efficiency, before = spread([f["efficiency_mean"] for f in finals])["mean"], warm["efficiency_mean"]
    return {"warm_start_success": p, "standard_error": round(se, 4), "needed_success": round(p + se, 4), "final_success_mean": success,
            "warm_start_efficiency": before, "final_efficiency_mean": efficiency,
            "met": bool(success >= p + se and efficiency is not None and (before is None or efficiency >= before))}


def _value(row: dict, key: str) -> float:
    return np.nan if row.get(key) is None else float(row[key])


def plot(out: dict, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    panels = (("success_rate", "held-out success rate"), ("efficiency_mean", "held-out path efficiency"), ("episode_reward", "training episode reward"))
    for ax, (key, label) in zip(axes, panels):
        rows = [run["training_curve"] for run in out["runs"]] if key == "episode_reward" else None
        if rows is None:
            steps = sorted({r["step"] for run in out["runs"] for r in run["curve"]})
            values = np.array([[_value(next((r for r in run["curve"] if r["step"] == s), {}), key) for s in steps] for run in out["runs"]], float)
        else:
            steps = rows[0]["step"]
            values = np.array([[np.nan if v is None else v for v in r[key]] for r in rows], float)
        ok = np.isfinite(values).any(axis=0)
        x = np.array(steps)[ok]
        mean = np.nanmean(values[:, ok], axis=0) if ok.any() else np.array([])
        (line,) = ax.plot(x, mean, marker="o", markersize=3, label=f"mean of {len(out['runs'])} seeds")
        ax.fill_between(x, np.nanmin(values[:, ok], 0) if ok.any() else x, np.nanmax(values[:, ok], 0) if ok.any() else x,
                        color=line.get_color(), alpha=0.2, label="min-max over seeds")
        if out["warm_start"] and rows is None:
            ax.axhline(_value(out["warm_start"]["curve"], key), color="k", ls="--", lw=1, label="imitation warm start")
        ax.set_xlabel("PPO steps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{title}: the policy alone on {out['eval_episodes']} held-out episodes (seeds {out['eval_seed']}..)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def study(cfg: Config) -> dict:
    """Train, resume or skip every run of `cfg`, evaluate, and return what the JSON holds."""
    from sonobot import config as cf
    from sonobot.agents.config import TrainConfig
    from sonobot.agents.pipelines import needs_sr

    if not cfg.seeds or min(cfg.steps, cfg.eval_episodes, cfg.final_episodes, cfg.curve_bins, cfg.env_runners) < 1 or cfg.eval_every < 0:
        raise ValueError("seeds must name at least one; steps, eval_episodes, final_episodes, curve_bins and env_runners must be >= 1, "
                         "eval_every >= 0")
    path = train_config_path(cfg.train_config)
    data = cf.merge(cf.read_toml(path), cf.nest({k: cf.parse_value(v) for k, v in (cf.split_assignment(a) for a in cfg.sets)}))
    sr = None
    if not data.get("init_from") and needs_sr(data.get("pipeline", "ours")) and not data.get("sr_checkpoint"):
        from sonobot.agents.policy import PRETRAINED_DIR

        sr = cfg.sr or str(PRETRAINED_DIR / "sr.pt")
        if not Path(sr).is_file():
            raise ValueError(f"--sr {sr!r}: no such file")
        data["sr_checkpoint"] = sr
    try:  # refuses a bad file or --set before any training
        base = cf.from_dict(TrainConfig, data)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    t0 = time.perf_counter()
    root = Path(cfg.run_dirs)
    options, warm = base.env_kwargs(0), None
    if base.init_from:
        cache = root / f"{cfg.name}_warm_start_{Path(base.init_from).name}"
        warm = {n: evaluated(base.init_from, options, episodes, cfg.eval_seed, cache / f"eval_{cfg.eval_seed}_{episodes}.json")
                for n, episodes in (("curve", cfg.eval_episodes), ("final", cfg.final_episodes))}
    runs = []
    for seed in cfg.seeds:
        last = train_run(cfg, seed, sr)
        run_dir = last.parent.parent
        final = evaluated(str(last), {}, cfg.final_episodes, cfg.eval_seed, run_dir / f"eval_{last.name}_{cfg.eval_seed}_{cfg.final_episodes}.json")
        steps = json.loads((last / "run.json").read_text())["timesteps"]
        runs.append({"seed": seed, "run_dir": str(run_dir), "ppo_steps": steps, "train_wall_s": wall_seconds(run_dir),
                     "curve": curve(run_dir, warm and warm["curve"]),
                     "training_curve": training_curve(run_dir, cfg.steps, cfg.curve_bins), "final": _summary(final)})
    finals = [r["final"] for r in runs]
    out = {"warm_start": warm and {"policy": base.init_from, "curve": _summary(warm["curve"]), "final": _summary(warm["final"])},
           "runs": runs, "final": {k: spread([f[k] for f in finals]) for k in ("success_rate", "efficiency_mean", "force_mean", "force_std")},
           "target": warm and verdict(warm["final"], finals), "eval_seed": cfg.eval_seed, "eval_episodes": cfg.eval_episodes,
           "final_episodes": cfg.final_episodes, "train_config": cfg.train_config, "sets": list(cfg.sets), "pipeline": base.pipeline,
           "acts": "the policy alone (no assists)" + (": the imitation warm start, then PPO from it" if warm else ": PPO from scratch"),
           "engine": cfg.engine, "machine": machine(), "wall_s": round(time.perf_counter() - t0, 1)}
    return out


def run(args) -> int:
    cfg = config_from_args(args, Config)
    out = study(cfg)
    warm = out["warm_start"]
    write_json(cfg.json, out)
    plot(out, Path(cfg.json).with_suffix(".png"), "PPO from the imitation warm start" if warm else f"PPO from scratch ({out['pipeline']})")
    s = out["final"]["success_rate"]
    line = f"after PPO (mean of {len(out['runs'])} seeds) success {s['mean']} (min {s['min']}, max {s['max']})"
    if warm:
        t = out["target"]
        line = (f"warm start {t['warm_start_success']} / {t['warm_start_efficiency']}; {line}, efficiency {t['final_efficiency_mean']}; "
                f"target {'met' if t['met'] else 'not met'}")
    print(f"{line}; wrote {cfg.json}")
    return 0
