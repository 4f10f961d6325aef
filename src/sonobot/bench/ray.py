"""``sonobot bench ray``: seeded evaluation episodes serially and on Ray workers.

Runs the same ``--episodes`` episodes (seeds ``--seed`` ..) of a policy (default: the shipped
one; ``sonobot evaluate``'s recipe, :func:`sonobot.agents.evaluate.policy_episodes`) in this
process and then with ``--workers`` Ray workers (a local Ray of that many CPUs, or the cluster
at ``--ray-address``), and reports:

* ``identical``: whether the per-episode results, as JSON, are byte for byte the same;
* ``serial_s`` and ``ray_s``: wall time of each, ``ray_s`` including starting Ray and every
  worker loading the policy and building its env (what a user waits for), and ``speedup``;
  ``ray_start_s`` and ``ray_stop_s``: starting and stopping Ray, parts of ``ray_s``;
* ``load_avg_before``/``after``: the machine's 1-minute load average around the runs. Above
  the core count, other jobs shared the cores and the speed-up reads low.

Target (issue 48): identical results and a speed-up of at least 1.8 with 2 workers on 2 free cores.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from functools import partial

from sonobot.distributed import Spread, map_episodes, ray_session
from sonobot.utils.timing import machine, write_json


def add_arguments(parser) -> None:
    from sonobot.agents.policy import POLICY_HELP
    from sonobot.distributed import add_spread_arguments

    parser.add_argument("--policy", default=None, help=POLICY_HELP)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first episode")
    parser.add_argument("--max-episode-seconds", type=float, default=None, help="episode time limit (s; default: the env's)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the figures to FILE as JSON")
    add_spread_arguments(parser)
    parser.set_defaults(workers=2)


def bench(make, seeds: list[int], spread: Spread) -> dict:
    """The figures of the module docstring for the episodes `seeds` of the recipe `make`."""
    if spread.serial:
        raise ValueError("the benchmark compares the serial run with Ray workers: give --workers >= 2 or --ray-address")
    load_before = os.getloadavg()[0]
    t0 = time.perf_counter()
    serial = map_episodes(make, seeds, Spread())
    t1 = time.perf_counter()
    with ray_session(spread):  # map_episodes runs in it; its start and stop are timed apart
        started = time.perf_counter()
        spread_out = map_episodes(make, seeds, spread)
        finished = time.perf_counter()
    t2 = time.perf_counter()
    rows = [json.dumps([asdict(r) for r in runs]) for runs in (serial, spread_out)]
    return {"episodes": len(seeds), "seed": seeds[0], "workers": spread.workers, "ray_address": spread.address,
            "identical": rows[0] == rows[1], "serial_s": round(t1 - t0, 2), "ray_s": round(t2 - t1, 2),
            "speedup": round((t1 - t0) / (t2 - t1), 3), "ray_start_s": round(started - t1, 2), "ray_stop_s": round(t2 - finished, 2), "load_avg_before": round(load_before, 2),
            "load_avg_after": round(os.getloadavg()[0], 2), "success_rate": round(sum(r.success for r in serial) / len(serial), 4)}


def run(args) -> int:
    from sonobot.agents.evaluate import policy_episodes
    from sonobot.agents.policy import policy_label
    from sonobot.distributed import spread_from_args

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    options = {} if args.max_episode_seconds is None else {"max_episode_seconds": args.max_episode_seconds}
    make = partial(policy_episodes, args.policy, [], options)
    out = bench(make, list(range(args.seed, args.seed + args.episodes)), spread_from_args(args))
    out.update(policy=policy_label(args.policy), env_options=options, machine=machine())
    for k, v in out.items():
        print(f"{k:<18} {v}")
    write_json(args.json, out)
    return 0
