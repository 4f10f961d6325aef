"""``sonobot experiment robustness``: ours against the scene-reconstruction baseline (Table I).

Cells: phantoms 1-3 and the spine, each under Static, Interference-Static, Moved and
Interference-Moved. "Moved" is the env's ``motion="moving"`` (drift and shifts by hand);
"Interference" is the paper's anthropogenic camera occlusion (``interference="occlusion"``;
``--interference both`` adds pushes on the robot). Ours is the trained policy (default: the
shipped one) on F2D, its command finished by the assists (:mod:`sonobot.env.assists`): a
sweep with ``--sweep``, the search on the US similarity with ``--us-search``, centred by the US
image with ``--us-centre``, eased on a slope with ``--ease-press`` and scaled up across the
array with ``--across-gain``, and its force command taken in the surface's frame with
``--force-frame surface`` (:mod:`sonobot.control.surface`); the baseline is
:class:`sonobot.baselines.depth_camera.DepthCameraBaseline` (calibrated depth camera, model
fit, D2F approach and press). Every cell runs the same seeded trials (seeds seed .. seed+N-1)
for both methods, success ending the trial.
Writes ``results/robustness.csv`` (one row per cell and method), ``results/robustness.json``
and ``results/robustness_episodes.csv``. Per-cell results are cached in ``--cache-dir`` so an
interrupted run resumes; the cache is keyed by the policy's path and the digest of its files, so a
policy retrained or replaced at the same path runs again (and by the settings of what finishes
its command, so ours with the eased press, the centring or the search is cached apart); cells whose
phantom moves are keyed by the motion model's version too (:data:`sonobot.sim.motion.MOTION_VERSION`), and every
cell by the version of what the env's sensors give the acting side (:data:`sonobot.env.scan_env.SENSING_VERSION`).
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

from sonobot.agents.train import add_force_frame_argument
from sonobot.config import add_config_arguments, config_from_args
from sonobot.distributed import add_spread_arguments, fan_out, spread_from_args
from sonobot.env.scan_env import ScanConfig
from sonobot.evaluation import success_by_yaw
from sonobot.utils.timing import machine, write_csv, write_json

PHANTOMS = ("phantom1", "phantom2", "phantom3", "spine")
CONDITIONS: dict[str, dict] = {
    "static": {"motion": "static", "interference": "none"},
    "interference-static": {"motion": "static", "interference": "occlusion"},
    "moved": {"motion": "moving", "interference": "none"},
    "interference-moved": {"motion": "moving", "interference": "occlusion"},
}
METHODS = ("ours", "baseline")
PAPER_TABLE_I = "ours 60-100%, baseline (Ensenso N35) 50-80% per cell (paper Table I)"


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment robustness``. What finishes ours' command (``us_search``, ``us_centre``,
    ``ease_press``, ``across_gain`` and their ``*_settings`` tables) and ``force_frame`` are set by their option names."""

    trials: int = 30
    """Trials per cell and method (paper: >= 30 asked)."""
    seed: int = 5000
    """Seed of the first trial of every cell."""
    policy: str | None = None
    """Ours: a shipped policy's name (us_ppo, general, phantom1) or a checkpoint or ensemble folder; none: the default shipped one."""
    phantoms: tuple[Literal[PHANTOMS], ...] = PHANTOMS
    """Phantoms (rows of Table I)."""
    conditions: tuple[Literal[tuple(CONDITIONS)], ...] = tuple(CONDITIONS)
    """Conditions (columns of Table I)."""
    methods: tuple[Literal[METHODS], ...] = METHODS
    """Methods to run: ours (the policy) and the depth-camera baseline."""
    interference: Literal["occlusion", "both"] = "occlusion"
    """What 'Interference' means: camera occlusion, as in the paper, or both (occlusion and pushes on the robot)."""
    yaw_range_deg: float = ScanConfig().yaw_range_deg
    """Phantom yaw drawn in +- this many degrees per episode (ScanConfig.yaw_range_deg); 0 keeps every other draw the same."""
    out_dir: str = "results"
    """Folder to write robustness.csv, .json, .md and robustness_episodes.csv into."""
    cache_dir: str = "runs/robustness"
    """Per-cell results (re-run to resume)."""


def add_arguments(parser) -> None:
    from sonobot.agents.finishers import SEARCH_HELP, add_finisher_arguments

    add_finisher_arguments(parser, f"ours: {SEARCH_HELP}")
    add_force_frame_argument(parser, "ours: ")
    add_spread_arguments(parser)  # whole cells as Ray tasks (their cache dir on a disk every node sees)
    add_config_arguments(parser, Config)


def run_cell(method: str, phantom: str, options: dict, trials: int, seed: int, policy, assists: list = ()) -> tuple[dict, list]:
    """One cell: the summary and the episode results. `assists`: the list of assists that
    finish ours' command (:func:`sonobot.env.assists.apply_assists`)."""
    import gymnasium as gym

    from sonobot.env.assists import apply_assists
    from sonobot.evaluation import evaluate

    if method == "ours":
        env = apply_assists(policy.make_env(phantom=phantom, terminate_on_success=True, **options), list(assists))
        act = policy.act
    else:
        import sonobot.env  # noqa: F401
        from sonobot.baselines.depth_camera import DepthCameraBaseline

        env = gym.make("sonobot/UltrasoundScan-v0", action_mode="position", phantom=phantom, terminate_on_success=True, **options)
        act = DepthCameraBaseline(env, seed=seed).act
    summary, results = evaluate(env, act, trials, seed, desc=f"{method} {phantom}")
    env.close()
    return summary, results


@dataclass(frozen=True)
class CellJob:
    """Runs one cell ``(phantom, condition, method, env options, cache file)`` and writes its
    cache entry; it pickles, so that cells can run as Ray tasks (:func:`sonobot.distributed.fan_out`)."""

    policy: str | None
    """Ours' policy as --policy names it (None: the default shipped one)."""
    configs: dict
    """The finishers of ours' command (:func:`sonobot.agents.finishers.finisher_configs`)."""
    trials: int
    """Trials of the cell."""
    seed: int
    """Seed of its first trial."""
    who: dict
    """Per method, what the cache entry names as its policy."""
    machine: dict
    """The machine the entry names (the driver's)."""

    def __call__(self, cell: tuple) -> None:
        from sonobot.agents.finishers import assist_list

        phantom, _, method, options, key = cell
        policy = _loaded_policy(self.policy) if method == "ours" else None
        assists = assist_list(self.configs) if policy else ()
        summary, results = run_cell(method, phantom, options, self.trials, self.seed, policy, assists)
        write_json(key, {"summary": summary, "episodes": [asdict(r) for r in results], "policy": self.who[method], "machine": self.machine})


@functools.lru_cache(maxsize=2)
def _loaded_policy(name: str | None):
    """The policy --policy names, loaded once per process."""
    from sonobot.agents.policy import policy_or_shipped

    return policy_or_shipped(name)


def markdown_table(rows: list[dict]) -> str:
    """Table I as markdown: one line per phantom, success (time to image) per condition and method."""
    conds = list(dict.fromkeys(r["condition"] for r in rows))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    cell = {(r["phantom"], r["condition"], r["method"]): r for r in rows}
    head = "| phantom | " + " | ".join(f"{c}: {m}" for c in conds for m in methods) + " |"
    lines = [head, "|---" * (1 + len(conds) * len(methods)) + "|"]
    for phantom in dict.fromkeys(r["phantom"] for r in rows):
        vals = []
        for c in conds:
            for m in methods:
                r = cell.get((phantom, c, m))
                t = f" ({r['time_to_image_s']:.1f} s)" if r and r["time_to_image_s"] is not None else ""
                vals.append(f"{100 * r['success_rate']:.0f}%{t}" if r else "—")
        lines.append(f"| {phantom} | " + " | ".join(vals) + " |")
    return "\n".join(lines) + "\n"


def run(args) -> int:
    from sonobot.agents.finishers import check_fits, finisher_configs, finisher_settings
    from sonobot.env.scan_env import SENSING_VERSION
    from sonobot.sim.motion import MOTION_VERSION

    config_from_args(args, Config)
    args.interference_kind = args.interference
    if args.trials < 1:
        raise ValueError(f"--trials must be >= 1, got {args.trials}")
    configs = finisher_configs(args)
    finish = finisher_settings(configs)
    if finish and "ours" not in args.methods:
        raise ValueError(f"{', '.join('--' + k.replace('_', '-') for k in finish)} finishes ours' command: add ours to --methods")
    surface = args.force_frame != "world"
    if surface and "ours" not in args.methods:
        raise ValueError(f"--force-frame {args.force_frame} sets ours' force control (the baseline is D2F): add ours to --methods")
    default_yaw = args.yaw_range_deg == ScanConfig().yaw_range_deg
    ScanConfig(yaw_range_deg=args.yaw_range_deg)  # refuses a bad range before any policy loads
    policy, who, identity = None, {"baseline": "depth-camera"}, {"baseline": f"depth-camera:sensing{SENSING_VERSION}"}
    if "ours" in args.methods:
        from sonobot.agents.policy import check_acts_by_force, policy_digest, policy_or_shipped

        policy = policy_or_shipped(args.policy)
        who["ours"] = str(policy.path)
        identity["ours"] = f"{policy.path}:{policy_digest(policy)}:sensing{SENSING_VERSION}"  # a policy replaced at its path runs again
        if finish:  # and one finished otherwise is another method
            identity["ours"] += ":" + json.dumps(finish, sort_keys=True)
        if surface:  # so is one on another force control
            check_acts_by_force(policy.config.action_mode, f"--force-frame {args.force_frame} sets the frame of a desired force (policy {policy.path})")
            identity["ours"] += f":force_frame={args.force_frame}"
    if policy is not None:
        check_fits(policy, configs)  # refuses finishers that do not fit the policy (none without ours: refused above)
    tags = {m: hashlib.sha1(i.encode()).hexdigest()[:8] for m, i in identity.items()}  # one cache entry per policy
    cache = Path(args.cache_dir)
    cache.mkdir(parents=True, exist_ok=True)
    rows, episodes, by_yaw, t0, here, cells = [], [], {}, time.perf_counter(), machine(), []
    yaw_tag = "" if default_yaw else f"__yaw{args.yaw_range_deg:g}"
    for phantom in args.phantoms:
        for cond in args.conditions:
            options = dict(CONDITIONS[cond])
            if options["interference"] != "none":
                options["interference"] = args.interference_kind
            if not default_yaw:
                options["yaw_range_deg"] = args.yaw_range_deg
            motion_tag = "" if options["motion"] == "static" else f"__motion{MOTION_VERSION}"
            for method in args.methods:
                key = cache / f"{method}__{phantom}__{cond}__{options['interference']}__{args.seed}_{args.trials}__{tags[method]}{yaw_tag}{motion_tag}.json"
                cell_options = dict(options, force_frame=args.force_frame) if method == "ours" and surface else options
                cells.append((phantom, cond, method, cell_options, key))
    from_cache = sum(key.exists() for *_, key in cells)
    job = CellJob(args.policy, configs, args.trials, args.seed, who, here)
    fan_out(job, [c for c in cells if not c[-1].exists()], spread_from_args(args))  # each cell writes its cache entry
    for phantom, cond, method, _, key in cells:
        cached = json.loads(key.read_text())
        s = cached["summary"]
        rows.append({"phantom": phantom, "condition": cond, "method": method, **{k: s[k] for k in (
            "success_rate", "time_to_image_s", "efficiency_mean", "force_mean", "safety_violations", "episodes")}})
        episodes += [{"condition": cond, "method": method, **e} for e in cached["episodes"]]
        by_yaw[(phantom, cond, method)] = success_by_yaw(cached["episodes"])
        print(f"{phantom:<9} {cond:<20} {method:<8} success {100 * s['success_rate']:5.1f}%  time {s['time_to_image_s']} s")
    out = Path(args.out_dir)
    write_csv(out / "robustness.csv", rows)
    write_csv(out / "robustness_episodes.csv", episodes)
    table = {f"{r['phantom']}/{r['condition']}": {} for r in rows}
    for r in rows:
        table[f"{r['phantom']}/{r['condition']}"][r["method"]] = {"success_rate": r["success_rate"], "time_to_image_s": r["time_to_image_s"],
                                                                  **by_yaw[(r["phantom"], r["condition"], r["method"])]}
    write_json(out / "robustness.json", {"cells": table, "trials": args.trials, "seed": args.seed, "interference": args.interference_kind,
                                         "yaw_range_deg": args.yaw_range_deg, "force_frame": args.force_frame,
                                         "policy": str(policy.path) if policy else None, "paper": PAPER_TABLE_I,
                                         **finish, "machine": here, "cells_from_cache": from_cache,
                                         "wall_s": round(time.perf_counter() - t0, 1)})
    (out / "robustness.md").write_text(markdown_table(rows))
    print(f"wrote {out / 'robustness.csv'}, {out / 'robustness.json'}, {out / 'robustness_episodes.csv'}, {out / 'robustness.md'}")
    return 0
