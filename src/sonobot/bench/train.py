"""``sonobot bench train``: end-to-end PPO throughput beside the env-only rate of the same envs.

For each process layout (``1proc``: the ``--envs`` envs in this process; ``2proc``: two worker
processes of ``--envs / 2`` envs each, :mod:`sonobot.agents.vecenv`), in one run:

* ``env_only_steps_per_s``: the training VecEnv of ``sonobot train`` (the pipeline's observation
  stack, SR encoding included, Monitor, auto-reset) stepped with uniform random actions, no
  policy: the rate the envs allow;
* ``ppo_steps_per_s``: ``sonobot train`` itself (:func:`sonobot.agents.train.train`: rollouts
  with the policy, VecNormalize, PPO updates, logs; one final checkpoint) on the same envs,
  env steps over its PPO wall time (``wall_time.csv``; building the envs is not in it);
* ``ppo_over_env_only``: the ratio of the two (goal >= 0.8), and ``scaling_2proc`` the 2-process
  rate over the 1-process one for each (goal >= 1.7).

The two layouts and the two measurements alternate over ``--repeats`` rounds and each figure is
the median, so a load that comes and goes on shared cores falls on all of them alike;
``load_average`` is the machine's 1-minute load at the start and the end (the run's own
processes are part of it).
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from sonobot.utils.timing import add_bench_arguments, machine, write_json

LAYOUTS = ("1proc", "2proc")
"""The process layouts timed: every env in this process; two workers with half the envs each."""


def add_arguments(parser) -> None:
    add_bench_arguments(parser, default_repeats=3)
    parser.add_argument("--pipeline", default="ours", help="pipeline trained (sonobot.agents.pipelines); default ours")
    parser.add_argument("--envs", type=int, default=4, help="environments in all (even, split over 2 workers in the 2proc layout)")
    parser.add_argument("--steps", type=int, default=2048, help="env steps per measurement (over all envs)")
    parser.add_argument("--n-steps", type=int, default=256, help="PPO rollout length per env (an update every n_steps x envs steps)")
    parser.add_argument("--image-size", type=int, default=128, help="camera image side (px); the SR checkpoint must match")
    parser.add_argument("--sr", default=None, metavar="CKPT", help="SR checkpoint (default: the shipped src/sonobot/pretrained/sr.pt)")
    parser.add_argument("--device", default="cpu", help="torch device of PPO's policy and updates (TrainConfig.device): cpu (default), cuda or cuda:N")


def _config(args, layout: str, run_dir: Path):
    from sonobot.agents.config import PPOConfig, TrainConfig
    from sonobot.agents.pipelines import needs_sr
    from sonobot.agents.policy import PRETRAINED_DIR

    sr = (args.sr or str(PRETRAINED_DIR / "sr.pt")) if needs_sr(args.pipeline) else None
    per_worker = args.envs if layout == "1proc" else args.envs // 2
    return TrainConfig(pipeline=args.pipeline, steps=args.steps, envs=args.envs, envs_per_worker=per_worker, device=args.device, run_dir=str(run_dir),
                       sr_checkpoint=sr, checkpoint_every=10 * args.steps, env_options={"image_size": args.image_size},
                       ppo=PPOConfig(n_steps=args.n_steps, batch_size=min(128, args.n_steps * args.envs)))


def _env_only(cfg) -> float:
    """Env steps/s of the training VecEnv of `cfg` under uniform random actions (after a reset and a warm-up step)."""
    from sonobot.agents.train import _vec_env

    venv = _vec_env(cfg, cfg.sr_checkpoint, cfg.envs, cfg.seed)
    try:
        rng = np.random.default_rng(cfg.seed)
        low, high = venv.action_space.low, venv.action_space.high
        venv.reset()
        venv.step(rng.uniform(low, high, (cfg.envs, *low.shape)).astype(np.float32))
        rounds = max(1, cfg.steps // cfg.envs)
        t0 = time.perf_counter()
        for _ in range(rounds):
            venv.step(rng.uniform(low, high, (cfg.envs, *low.shape)).astype(np.float32))
        return rounds * cfg.envs / (time.perf_counter() - t0)
    finally:
        venv.close()


def _ppo(cfg) -> float:
    """Env steps/s of ``sonobot train`` with `cfg` (its PPO wall time, from wall_time.csv)."""
    from sonobot.agents.train import train

    train(cfg, progress=False)
    steps, seconds = (Path(cfg.run_dir) / "wall_time.csv").read_text().strip().splitlines()[-1].split(",")
    return int(steps) / float(seconds)


def run(args) -> int:
    if args.envs < 2 or args.envs % 2:
        raise ValueError(f"--envs must be an even number >= 2 (split over two workers), got {args.envs}")
    if args.steps < args.envs or args.n_steps < 2:
        raise ValueError(f"--steps must be >= --envs and --n-steps >= 2, got {args.steps} and {args.n_steps}")
    repeats = max(1, int(args.repeats))
    t_start = time.perf_counter()
    load0 = os.getloadavg()[0]
    env_only: dict[str, list[float]] = {k: [] for k in LAYOUTS}
    ppo: dict[str, list[float]] = {k: [] for k in LAYOUTS}
    with tempfile.TemporaryDirectory(prefix="bench_train_") as tmp:
        for r in range(repeats):
            for layout in LAYOUTS:
                env_only[layout].append(_env_only(_config(args, layout, Path(tmp) / "unused")))
                ppo[layout].append(_ppo(_config(args, layout, Path(tmp) / f"{layout}_{r}")))
    env_rate = {k: round(statistics.median(v), 2) for k, v in env_only.items()}
    ppo_rate = {k: round(statistics.median(v), 2) for k, v in ppo.items()}
    result = {
        "pipeline": args.pipeline,
        "device": args.device,
        "envs": args.envs,
        "envs_per_worker": {"1proc": args.envs, "2proc": args.envs // 2},
        "image_size": args.image_size,
        "steps": args.steps,
        "n_steps": args.n_steps,
        "repeats": repeats,
        "env_only_steps_per_s": env_rate,
        "ppo_steps_per_s": ppo_rate,
        "ppo_over_env_only": {k: round(ppo_rate[k] / env_rate[k], 3) for k in LAYOUTS},
        "scaling_2proc": {"env_only": round(env_rate["2proc"] / env_rate["1proc"], 3), "ppo": round(ppo_rate["2proc"] / ppo_rate["1proc"], 3)},
        "runs": {"env_only_steps_per_s": {k: [round(x, 2) for x in v] for k, v in env_only.items()},
                 "ppo_steps_per_s": {k: [round(x, 2) for x in v] for k, v in ppo.items()}},
        "load_average": [round(load0, 2), round(os.getloadavg()[0], 2)],
        "machine": machine(),
        "wall_s": round(time.perf_counter() - t_start, 1),
    }
    for layout in LAYOUTS:
        print(f"{layout}: env only {env_rate[layout]:.1f} steps/s, PPO {ppo_rate[layout]:.1f} steps/s "
              f"(x{result['ppo_over_env_only'][layout]:.2f} of env only)")
    print(f"2 processes / 1: env only x{result['scaling_2proc']['env_only']:.2f}, PPO x{result['scaling_2proc']['ppo']:.2f}"
          f"  (load average {result['load_average'][0]} -> {result['load_average'][1]})")
    write_json(args.json, result)
    return 0
