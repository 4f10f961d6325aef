"""``sonobot evaluate``: a policy over seeded episodes → success rate, efficiency, time to
image, force while imaging, safety violations (JSON). Without --policy: the shipped one.
The assists' switches (:mod:`sonobot.agents.finishers`: ``--sweep``, ``--us-search``,
``--us-centre``, ``--ease-press``, ``--across-gain``, in that order) wrap the policy's env stack
in those assists (:mod:`sonobot.env.assists`). ``--force-frame surface`` takes the desired
force in the surface's frame (:mod:`sonobot.control.surface`)."""

from __future__ import annotations

from sonobot.agents.finishers import FINISHERS, add_finisher_arguments, assist_list, check_fits, finisher_configs, finisher_settings
from sonobot.agents.policy import POLICY_HELP, policy_or_shipped
from sonobot.agents.train import add_env_arguments, env_options_from_args
from sonobot.env.assists import apply_assists
from sonobot.evaluation import evaluate
from sonobot.utils.timing import machine, write_json


def add_arguments(parser) -> None:
    parser.add_argument("--policy", default=None, help=POLICY_HELP)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first episode (training uses 0..)")
    parser.add_argument("--json", metavar="FILE", default=None)
    add_finisher_arguments(parser)
    add_env_arguments(parser)


def run(args) -> int:
    configs = finisher_configs(args)
    policy = policy_or_shipped(args.policy)
    check_fits(policy, configs)
    env_options = env_options_from_args(args)
    env = policy.make_env(**env_options, terminate_on_success=True)
    try:
        env = apply_assists(env, assist_list(configs))
        summary, _ = evaluate(env, policy.act, args.episodes, args.seed)
    finally:
        env.close()
    summary.update(policy=str(policy.path), seed=args.seed, env_options=env_options, **{f.name: None for f in FINISHERS})
    summary.update(finisher_settings(configs))
    summary["machine"] = machine()
    for k, v in summary.items():
        print(f"{k:<20} {v}")
    write_json(args.json, summary)
    return 0
