"""``sonobot evaluate``: a policy over seeded episodes → success rate, efficiency, time to
image, force while imaging, safety violations (JSON). Without a policy: the shipped one.

The few settings a run needs most are options; the env options and the assists go through a
TOML file (``--config FILE``) or ``--set KEY=VALUE`` (:mod:`sonobot.config`), e.g.::

    sonobot evaluate --policy ensemble --episodes 30 --set env.phantom=random --set env.force_frame=surface \\
        --set 'assists=["sweep", "us_centre", "ease_press", "across_gain"]'

``env`` holds options of :class:`sonobot.env.scan_env.ScanConfig`; ``assists`` lists the assists
(:mod:`sonobot.env.assists`) that finish the policy's command, the first acting first: a name, or
a table ``{name = "us_search", ...settings}``. Every setting is checked before any episode runs."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Any

from sonobot.agents.finishers import check_fits
from sonobot.agents.policy import policy_or_shipped
from sonobot.config import add_config_arguments, config_from_args
from sonobot.distributed import add_spread_arguments, episode_runner, spread_from_args
from sonobot.env.assists import apply_assists, assist_config
from sonobot.env.scan_env import scan_config
from sonobot.evaluation import evaluate
from sonobot.utils.timing import check_writable, check_writable_folder, machine, write_json
from sonobot.viz.record import recording, write_run


@dataclass(frozen=True)
class EvaluateConfig:
    """Settings of ``sonobot evaluate``."""

    policy: str | None = None
    """A shipped policy's name (us_ppo, general, phantom1) or a checkpoint or ensemble folder; none: the default shipped one."""
    episodes: int = 100
    """Seeded episodes (episode k runs seed + k)."""
    seed: int = 1000
    """Seed of the first episode (training uses 0..)."""
    json: str | None = None
    """Write the summary to this JSON file (checked writable before the first episode)."""
    out: str | None = None
    """Write summary.json, episodes.csv, traces.csv (and the video episodes) into this folder, for `sonobot report DIR`."""
    video: int = 0
    """Record the first K episodes as MP4 into `out`."""
    env: dict = field(default_factory=dict)
    """Env options (ScanConfig fields: phantom, motion, interference, max_episode_seconds, force_frame, ...); file or --set env.KEY=VALUE."""
    assists: tuple[Any, ...] = ()
    """Assists that finish the policy's command, first acting first: names or tables {name = ..., settings} (sonobot.env.assists); file or --set."""


SHOWN = ("policy", "episodes", "seed", "json", "out", "video")
"""The settings that are options of their own; the rest: --config / --set."""


def add_arguments(parser) -> None:
    add_spread_arguments(parser)
    add_config_arguments(parser, EvaluateConfig, skip=tuple(f for f in EvaluateConfig.__dataclass_fields__ if f not in SHOWN))


def assist_entries(assists) -> list[dict[str, Any]]:
    """The list of :func:`sonobot.env.assists.apply_assists` of the setting `assists` (a name stands
    for the assist with its default settings); ValueError naming a bad entry."""
    if not isinstance(assists, (list, tuple)):
        raise ValueError(f"assists must be a list of names or tables, got {assists!r}")
    entries = [{"name": a} if isinstance(a, str) else a for a in assists]
    for entry in entries:
        assist_config(entry)
    return entries


def policy_episodes(policy_name, assists: list, env_options: dict, policy=None) -> tuple:
    """The env and ``act`` of an evaluation: the policy `policy_name` (a folder, a shipped name or
    None: the default; `policy`: it loaded already) on its env stack wrapped in `assists`, success
    ending the episode; a recipe that pickles, so that Ray workers build their own
    (:mod:`sonobot.distributed`)."""
    policy = policy or policy_or_shipped(policy_name)
    env = policy.make_env(**env_options, terminate_on_success=True)
    return apply_assists(env, assists), policy.act


def run(args) -> int:
    cfg = config_from_args(args, EvaluateConfig)
    if cfg.episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {cfg.episodes}")
    assists = assist_entries(cfg.assists)
    check_writable(cfg.json, "--json")
    policy = policy_or_shipped(cfg.policy)
    names = [a["name"] for a in assists]
    check_fits(policy, dict.fromkeys(names))  # assists set forces: refused on a D2F policy before any episode
    env_options = dict(cfg.env)
    check_writable_folder(cfg.out, "--out")
    if cfg.out is not None:  # recorded episodes run here, in this process
        env, act = policy_episodes(cfg.policy, assists, env_options, policy)
        recorder = recording(env, args, policy, names)
        try:
            summary, results = evaluate(recorder, act, cfg.episodes, cfg.seed)
        finally:
            env.close()
    else:
        recorder = recording(None, args, policy, names)  # refuses video without out
        scan_config(None, env_options)  # refuses bad env options before any worker starts
        make = partial(policy_episodes, cfg.policy, assists, env_options)
        summary, results = evaluate(None, None, cfg.episodes, cfg.seed, runner=episode_runner(make, spread_from_args(args)))
    summary.update(policy=str(policy.path), seed=cfg.seed, env_options=env_options, assists=assists, machine=machine())
    for k, v in summary.items():
        print(f"{k:<20} {v}")
    write_json(cfg.json, summary)
    if recorder is not None:
        write_run(cfg.out, summary, results, recorder.traces, label=recorder.label, made=recorder.heading)
    return 0
