"""``sonobot evaluate``: a policy over seeded episodes → success rate, efficiency, time to
image, force while imaging, safety violations (JSON). Without --policy: the shipped one.
The assists' switches (:mod:`sonobot.agents.finishers`: ``--sweep``, ``--us-search``,
``--us-centre``, ``--ease-press``, ``--across-gain``, in that order) wrap the policy's env stack
in those assists (:mod:`sonobot.env.assists`). ``--force-frame surface`` takes the desired
force in the surface's frame (:mod:`sonobot.control.surface`)."""

from __future__ import annotations

from functools import partial

from sonobot.agents.finishers import FINISHERS, add_finisher_arguments, assist_list, check_fits, finisher_configs, finisher_settings
from sonobot.agents.policy import POLICY_HELP, policy_or_shipped
from sonobot.agents.train import add_env_arguments, env_options_from_args
from sonobot.distributed import add_spread_arguments, episode_runner, spread_from_args
from sonobot.env.assists import apply_assists
from sonobot.evaluation import evaluate
from sonobot.utils.timing import machine, write_json
from sonobot.viz.record import recording, write_run


def add_arguments(parser) -> None:
    parser.add_argument("--policy", default=None, help=POLICY_HELP)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first episode (training uses 0..)")
    parser.add_argument("--json", metavar="FILE", default=None)
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="write summary.json, episodes.csv, traces.csv (and the --video episodes) here, for `sonobot report DIR`")
    parser.add_argument("--video", type=int, default=0, metavar="K", help="record the first K episodes as MP4 into --out (default 0)")
    add_finisher_arguments(parser)
    add_env_arguments(parser)
    add_spread_arguments(parser)


def policy_episodes(policy_name, configs: dict, env_options: dict, policy=None) -> tuple:
    """The env and ``act`` of an evaluation: the policy `policy_name` (a folder, a shipped name or
    None: the default; `policy`: it loaded already) on its env stack wrapped in the assists of
    `configs`, success ending the episode; a recipe that pickles, so that Ray workers build their
    own (:mod:`sonobot.distributed`)."""
    policy = policy or policy_or_shipped(policy_name)
    env = policy.make_env(**env_options, terminate_on_success=True)
    return apply_assists(env, assist_list(configs)), policy.act


def run(args) -> int:
    configs = finisher_configs(args)
    policy = policy_or_shipped(args.policy)
    check_fits(policy, configs)  # refuses assists that do not fit the policy before any episode runs
    env_options = env_options_from_args(args)
    if args.out is not None:  # recorded episodes run here, in this process
        env, act = policy_episodes(args.policy, configs, env_options, policy)
        recorder = recording(env, args, policy, list(configs))
        try:
            summary, results = evaluate(recorder, act, args.episodes, args.seed)
        finally:
            env.close()
    else:
        recorder = recording(None, args, policy, list(configs))  # refuses --video without --out
        make = partial(policy_episodes, args.policy, configs, env_options)
        summary, results = evaluate(None, None, args.episodes, args.seed, runner=episode_runner(make, spread_from_args(args)))
    summary.update(policy=str(policy.path), seed=args.seed, env_options=env_options, **{f.name: None for f in FINISHERS})
    summary.update(finisher_settings(configs))
    summary["machine"] = machine()
    for k, v in summary.items():
        print(f"{k:<20} {v}")
    write_json(args.json, summary)
    if recorder is not None:
        write_run(args.out, summary, results, recorder.traces, label=recorder.label, made=recorder.heading)
    return 0
