"""``sonobot experiment generalisation``: a policy alone, and the privileged controller, outside the training draws.

Both run the same seeded episodes (seeds seed .. seed+N-1, success ending an episode) in each
condition of :data:`CONDITIONS`, on the env options the policy was trained with (its run's
``env_options`` and first variant) with the condition's on top:

- ``in_distribution``: those options alone, the draws of training;
- ``camera``: the camera's pose drawn per episode over the full ranges of domain randomisation
  (:data:`CAMERA`: eye ±15 cm, look-at ±5 cm, roll ±10°, field of view ±10°). The episodes' seeds
  are ones training never uses: a training run seeds its envs from its ``--seed`` (0 ..) and its
  warm start from ``--seed`` + 100 000, the default seed here is 1 000 000;
- ``unseen_phantoms``: procedural phantoms from the held-out seeds (``phantom="procedural_heldout"``,
  :mod:`sonobot.sim.procedural`);
- ``stiff``: the stiffness drawn in 8-12 N/mm, on the flat-topped built-in phantoms (``"flat"``: all
  but the dome). On the dome the task is unsolvable that stiff: the flat face, held vertical,
  spans 40 mm of a sphere of 72 mm radius, whose surface falls 2.8 mm under its ends, and 8 N/mm
  indents only 2.3 mm at the success band's 18 N, so the array never couples whole (the privileged
  controller imaged 1 of 6 dome episodes at 8-12 N/mm, 13 of 13 on the other phantoms);
- ``slippery_sticky``: the friction drawn in 0.3-0.5;
- ``moving``: moving phantoms; ``interference``: camera occlusion and pushes on the robot.

The policy acts alone: no assist finishes its command. The privileged controller
(:class:`sonobot.baselines.scripted.PrivilegedController`) reads the true target: it shows that
each condition stays solvable. It runs with its default settings (12 N, the image feedback) but
on moving phantoms (:data:`CONTROLLERS`), where it runs with those that labelled the shipped
policies' demonstrations (15 N, no image feedback, a 4 N touch to slide back with far from the
target): with the defaults it imaged 57 of 60 moving episodes, missing three moving domes that
those settings image; with those settings everywhere, 30 of 47 procedural phantoms (15 N on the
curved ones hit the 20 N limit), which the defaults image (40 of 40). Per condition and method: success rate,
path efficiency, time to image, force mean and std while imaging, safety stops.

Writes ``--json`` (default ``results/generalisation.json``)::

    {"policy": {"name", "ppo_steps", "imitation_steps", ...}, "conditions": {NAME: {"success_rate",
     "efficiency_mean", "time_to_image_s", "force_mean", "force_std", "safety_violations", "episodes"}},
     "privileged": {NAME: {...the same keys}}, ...}

and the Markdown table beside it (the same name, ``.md``). ``ppo_steps`` and ``imitation_steps``
come from the policy's run metadata (``run.json``, every member's for an ensemble, summed, and
that of the policy a fine-tune started from, its ``init_from``):
``timesteps`` is its PPO steps; the warm start records its episodes (``bc.episodes`` +
``bc.dagger_rounds`` x ``bc.dagger_episodes``), not their steps, so ``imitation_steps`` is their
bound, episodes x the steps of one episode at the time limit (``imitation_steps_bound``: true;
``imitation_episodes`` gives the count).

Every episode is cached as it ends in ``--cache-dir`` (one JSON per episode): an interrupted run
resumes where it stopped. The cache is keyed by the policy's path and the digest of its files,
by the env options of the condition, and by the versions of the motion model, of the procedural
phantoms' draw and of what the env's sensors give the acting side; the privileged controller's episodes by the options alone (and,
with pushes, by :data:`sonobot.baselines.scripted.PUSH_RESPONSE_VERSION`), so that two policies
trained on the same options share them. ``--workers N`` runs whole conditions
of both methods as Ray tasks (:mod:`sonobot.distributed`).
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

from sonobot.agents.rundir import warm_start_meta
from sonobot.baselines.scripted import PUSH_RESPONSE_VERSION, PrivilegedController, ScriptedConfig
from sonobot.config import add_config_arguments, config_from_args
from sonobot.distributed import add_spread_arguments, fan_out, spread_from_args
from sonobot.utils.timing import machine, write_json

CAMERA = {"camera_eye_m": 0.15, "camera_target_m": 0.05, "camera_roll_deg": 10.0, "camera_fov_deg": 10.0}
"""The camera condition's ranges (sonobot.sim.randomisation.RandomisationConfig): the issue's full ranges."""
CONDITIONS: dict[str, dict] = {
    "in_distribution": {},
    "camera": {"randomisation": CAMERA},
    "unseen_phantoms": {"phantom": "procedural_heldout"},
    "stiff": {"phantom": "flat", "randomisation": {"stiffness_range": [8.0, 12.0]}},
    "slippery_sticky": {"randomisation": {"friction_range": [0.3, 0.5]}},
    "moving": {"motion": "moving"},
    "interference": {"interference": "both"},
}
"""Env options of each condition, on top of the policy's training options."""
CONTROLLERS: dict[str, dict] = {"moving": {"press_force": 15.0, "max_press_boost": 0.0, "recover_force": 4.0}}
"""The privileged controller's settings (ScriptedConfig) where they are not its defaults: on moving
phantoms those that labelled the shipped policies' demonstrations (see the module's docstring)."""
METHODS = ("policy", "privileged")
KEYS = ("success_rate", "efficiency_mean", "time_to_image_s", "force_mean", "force_std", "safety_violations", "episodes")
"""What the JSON gives per condition and method (sonobot.evaluation.summarize)."""


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment generalisation``."""

    policy: str = "general"
    """A shipped policy's name (us_ppo, general, phantom1) or a checkpoint or ensemble folder."""
    episodes: int = 100
    """Episodes per condition and method."""
    seed: int = 1_000_000
    """Seed of the first episode of every condition (training uses 0 .. and 100 000 ..)."""
    conditions: tuple[Literal[tuple(CONDITIONS)], ...] = tuple(CONDITIONS)
    """Conditions to run."""
    methods: tuple[Literal[METHODS], ...] = METHODS
    """The policy alone and the privileged controller (both: the JSON's schema; one: a partial run that fills the cache)."""
    json: str = "results/generalisation.json"
    """The JSON to write (and the Markdown table beside it, .md)."""
    cache_dir: str = "runs/generalisation"
    """Per-episode results (re-run to resume)."""


def add_arguments(parser) -> None:
    add_spread_arguments(parser)  # whole conditions as Ray tasks
    add_config_arguments(parser, Config)


@functools.lru_cache(maxsize=2)
def _loaded_policy(name: str):
    """The policy `name`, loaded once per process."""
    from sonobot.agents.policy import policy_or_shipped

    return policy_or_shipped(name)


def training_record(policy) -> dict:
    """What the policy's run metadata records of its training: PPO steps and the imitation warm
    start, summed over an ensemble's members and along each one's ``init_from`` (a fine-tune
    adds the training of the policy it started from; see the module's docstring for imitation_steps)."""
    ppo = episodes = bound = 0
    for member in getattr(policy, "members", None) or [policy]:
        meta = json.loads((Path(member.path) / "run.json").read_text())
        while meta is not None:
            bc = meta["config"].get("bc") or {}
            n = int(bc.get("episodes", 0)) + int(bc.get("dagger_rounds", 0)) * int(bc.get("dagger_episodes", 0))
            env = dict(meta["config"].get("env_options") or {})
            per_episode = round(env.get("max_episode_seconds", 20.0) * env.get("agent_hz", 10.0))
            ppo, episodes, bound = ppo + int(meta["timesteps"]), episodes + n, bound + n * per_episode
            meta = warm_start_meta(meta)
    return {"ppo_steps": ppo, "imitation_steps": bound, "imitation_steps_bound": True, "imitation_episodes": episodes}


def controller_of(condition: str) -> ScriptedConfig:
    """The privileged controller's settings in `condition` (:data:`CONTROLLERS`)."""
    return ScriptedConfig(**CONTROLLERS.get(condition, {}))


def condition_options(base: dict, condition: str) -> dict:
    """The env options of `condition` on top of `base` (the policy's): a stiffness the
    condition draws replaces the base's own range."""
    extra = CONDITIONS[condition]
    options = dict(base, **extra)
    if "randomisation" in extra:
        options["randomisation"] = dict(base.get("randomisation") or {}, **extra["randomisation"])
        if "stiffness_range" in extra["randomisation"]:
            options["stiffness_range"] = None
    return options


@dataclass(frozen=True)
class CellJob:
    """Runs the episodes of one (method, condition) that its cache folder lacks, writing each as it
    ends; it pickles, so that cells can run as Ray tasks (:func:`sonobot.distributed.fan_out`)."""

    policy: str
    """The policy as --policy names it."""
    seeds: tuple[int, ...]
    """The cell's episode seeds."""

    def __call__(self, cell: tuple) -> None:
        import gymnasium as gym

        from sonobot.evaluation import run_episode

        method, condition, options, folder = cell
        controller_config = controller_of(condition)
        todo = [s for s in self.seeds if not (Path(folder) / f"{s}.json").exists()]
        if not todo:
            return
        if method == "policy":
            policy = _loaded_policy(self.policy)
            env = policy.make_env(**options, terminate_on_success=True)
            act = policy.act
        else:
            import sonobot.env  # noqa: F401

            env = gym.make("sonobot/UltrasoundScan-v0", **options, terminate_on_success=True)
            controller = PrivilegedController(env.unwrapped, controller_config)
            act = lambda obs, info: controller.act(info)  # noqa: E731
        try:
            for seed in todo:
                write_json(Path(folder) / f"{seed}.json", asdict(run_episode(env, act, seed)))
        finally:
            env.close()


def markdown_table(data: dict) -> str:
    """The policy alone beside the privileged controller, one line per condition."""
    def pct(v):
        return "—" if v is None else f"{100 * v:.0f}%"

    def num(v, fmt=".2f"):
        return "—" if v is None else format(v, fmt)

    lines = ["| condition | policy: success | efficiency | time to image (s) | force while imaging (N) | safety stops "
             "| privileged: success | efficiency | time to image (s) | force (N) | safety stops | episodes |",
             "|" + "---|" * 12]
    for name in data["conditions"] or data["privileged"]:
        row = []
        for part in ("conditions", "privileged"):
            c = data[part].get(name)
            if c is None:
                row += ["—"] * 5
                continue
            row += [pct(c["success_rate"]), num(c["efficiency_mean"]), num(c["time_to_image_s"], ".1f"),
                    f"{num(c['force_mean'], '.1f')} ± {num(c['force_std'], '.1f')}", str(c["safety_violations"])]
        episodes = (data["conditions"].get(name) or data["privileged"].get(name))["episodes"]
        lines.append(f"| {name} | " + " | ".join(row) + f" | {episodes} |")
    return "\n".join(lines) + "\n"


def run(args) -> int:
    from sonobot.agents.policy import policy_digest
    from sonobot.env.scan_env import SENSING_VERSION, scan_config
    from sonobot.evaluation import EpisodeResult, summarize
    from sonobot.sim.motion import MOTION_VERSION
    from sonobot.sim.procedural import VERSION as PROCEDURAL_VERSION

    cfg = config_from_args(args, Config)
    if cfg.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {cfg.episodes}")
    if not cfg.conditions or not cfg.methods:
        raise ValueError("--conditions and --methods must each name at least one")
    policy = _loaded_policy(cfg.policy)
    base = dict(policy.config.env_kwargs())
    identity = f"{policy.path}:{policy_digest(policy)}"
    cache, seeds, cells = Path(cfg.cache_dir), tuple(range(cfg.seed, cfg.seed + cfg.episodes)), []
    for condition in cfg.conditions:
        options = condition_options(base, condition)
        scan_config(None, options)  # refuses bad options before any episode
        acting = {"policy": options, "privileged": dict(options, action_mode="force")}
        for method in cfg.methods:
            who = identity if method == "policy" else f"privileged-controller:{json.dumps(asdict(controller_of(condition)), sort_keys=True)}"
            if method == "privileged" and options.get("interference") in ("push", "both"):
                who += f":push{PUSH_RESPONSE_VERSION}"
            key = json.dumps({"who": who, "options": acting[method], "sensing": SENSING_VERSION, "motion": MOTION_VERSION,
                              "procedural": PROCEDURAL_VERSION}, sort_keys=True)
            folder = cache / f"{method}__{condition}__{hashlib.sha1(key.encode()).hexdigest()[:10]}"
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "key.json").write_text(key)
            cells.append((method, condition, acting[method], str(folder)))
    t0 = time.perf_counter()
    from_cache = sum((Path(c[-1]) / f"{s}.json").exists() for c in cells for s in seeds)
    fan_out(CellJob(cfg.policy, seeds), cells, spread_from_args(args))
    out = {"policy": {"name": cfg.policy, **training_record(policy), "path": str(policy.path), "env_options": base},
           "conditions": {}, "privileged": {}}
    for method, condition, options, folder in cells:
        results = [EpisodeResult(**json.loads((Path(folder) / f"{s}.json").read_text())) for s in seeds]
        summary = summarize(results)
        out["conditions" if method == "policy" else "privileged"][condition] = {k: summary[k] for k in KEYS}
        print(f"{condition:<16} {method:<10} success {100 * summary['success_rate']:5.1f}%  time {summary['time_to_image_s']} s  "
              f"stops {summary['safety_violations']}")
    out.update(privileged_settings={c: CONTROLLERS.get(c, "defaults") for c in cfg.conditions}, seed=cfg.seed, episodes=cfg.episodes, condition_options={c: CONDITIONS[c] for c in cfg.conditions},
               acts="the policy alone (no assists); privileged: the privileged controller (reads the true target)",
               machine=machine(), episodes_from_cache=from_cache, wall_s=round(time.perf_counter() - t0, 1))
    write_json(cfg.json, out)
    table = Path(cfg.json).with_suffix(".md")
    table.write_text(markdown_table(out))
    print(f"wrote {cfg.json}, {table}")
    return 0
