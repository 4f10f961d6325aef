"""``sonobot bench rllib``: RLlib PPO throughput (env steps/s) with 1 and with 2 env runners.

For each count of ``--runners`` it builds the RLlib PPO of ``sonobot train --engine rllib``
(pipeline ours, the shipped SR model unless ``--sr``; seed ``--seed``), runs one untimed
iteration (the runners start and build their envs), then times ``--iterations`` iterations of
``--n-steps`` steps per env: ``steps_per_s`` counts the env steps sampled over the wall time of
the iterations, sampling and update together. ``scaling`` is the rate of the last count over
the first. ``load_avg`` is the machine's 1-minute load average after each: above the core
count, other jobs shared the cores and the scaling reads low.

Target (issue 48): 2 env runners >= 1.6x the throughput of 1, on free cores.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path


def add_arguments(parser) -> None:
    parser.add_argument("--runners", type=int, nargs="+", default=[1, 2], help="env runner counts to time")
    parser.add_argument("--iterations", type=int, default=3, help="timed iterations per count")
    parser.add_argument("--n-steps", type=int, default=256, help="rollout length per env and iteration")
    parser.add_argument("--image-size", type=int, default=None, help="camera image size (px; default: the SR model's)")
    parser.add_argument("--sr", default=None, metavar="CKPT", help="SR checkpoint (default: the shipped policy's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="FILE", default=None, help="write the figures to FILE as JSON")


def throughput(sr: str, runners: int, iterations: int, n_steps: int, seed: int, env_options: dict) -> float:
    """Env steps per second of `iterations` RLlib PPO iterations with `runners` env runners (after an untimed one)."""
    from ray.tune.registry import register_env

    from sonobot.agents.rllib import ENV_NAME, RLlibConfig, algorithm_config, make_rllib_env
    from sonobot.agents.train import PPOConfig, TrainConfig

    with tempfile.TemporaryDirectory() as tmp:
        cfg = TrainConfig(pipeline="ours", steps=1, seed=seed, run_dir=str(Path(tmp) / "run"), sr_checkpoint=sr, env_options=env_options,
                          ppo=PPOConfig(n_steps=n_steps, batch_size=min(128, n_steps)))
        register_env(ENV_NAME, make_rllib_env)
        algo = algorithm_config(cfg, RLlibConfig(env_runners=runners), sr).build_algo()
        try:
            before = algo.train()["env_runners"]["num_env_steps_sampled_lifetime"]
            t0 = time.perf_counter()
            for _ in range(iterations):
                after = algo.train()["env_runners"]["num_env_steps_sampled_lifetime"]
            return (after - before) / (time.perf_counter() - t0)
        finally:
            algo.stop()


def run(args) -> int:
    from sonobot.agents.policy import PRETRAINED_DIR
    from sonobot.distributed import Spread, ray_session
    from sonobot.utils.timing import machine, write_json

    if args.iterations < 1 or args.n_steps < 1 or min(args.runners) < 1:
        raise ValueError(f"--iterations, --n-steps and --runners must be >= 1, got {args.iterations}, {args.n_steps}, {args.runners}")
    sr = str(Path(args.sr or PRETRAINED_DIR / "sr.pt").resolve())
    options = {} if args.image_size is None else {"image_size": args.image_size}
    out = {"runners": args.runners, "iterations": args.iterations, "n_steps": args.n_steps, "seed": args.seed, "env_options": options,
           "steps_per_s": [], "load_avg": []}
    with ray_session(Spread(workers=max(args.runners))):
        for runners in args.runners:
            out["steps_per_s"].append(round(throughput(sr, runners, args.iterations, args.n_steps, args.seed, options), 2))
            out["load_avg"].append(round(os.getloadavg()[0], 2))
            print(f"{runners} env runner(s): {out['steps_per_s'][-1]} env steps/s (load {out['load_avg'][-1]})")
    out["scaling"] = round(out["steps_per_s"][-1] / out["steps_per_s"][0], 3)
    out["machine"] = machine()
    print(f"scaling {out['scaling']}")
    write_json(args.json, out)
    return 0
