"""``sonobot evaluate``: a policy over seeded episodes → success rate, efficiency, time to
image, force while imaging, safety violations (JSON). Without --policy: the shipped one."""

from __future__ import annotations

from sonobot.agents.policy import POLICY_HELP, policy_or_shipped
from sonobot.agents.train import add_env_arguments, env_options_from_args
from sonobot.evaluation import evaluate
from sonobot.utils.timing import write_json


def add_arguments(parser) -> None:
    parser.add_argument("--policy", default=None, help=POLICY_HELP)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first episode (training uses 0..)")
    parser.add_argument("--json", metavar="FILE", default=None)
    add_env_arguments(parser)


def run(args) -> int:
    policy = policy_or_shipped(args.policy)
    env = policy.make_env(**env_options_from_args(args), terminate_on_success=True)
    summary, _ = evaluate(env, policy.act, args.episodes, args.seed)
    env.close()
    summary.update(policy=str(policy.path), seed=args.seed)
    for k, v in summary.items():
        print(f"{k:<20} {v}")
    write_json(args.json, summary)
    return 0
