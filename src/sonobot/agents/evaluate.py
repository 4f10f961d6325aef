"""``sonobot evaluate``: a policy over seeded episodes → success rate, efficiency, time to
image, force while imaging, safety violations (JSON). Without --policy: the shipped one.
``--us-search`` finishes the policy's command with the search of :mod:`sonobot.agents.search`,
``--ease-press`` with the easing of :mod:`sonobot.agents.ease` (after the search, given both)."""

from __future__ import annotations

from dataclasses import asdict

from sonobot.agents.ease import add_ease_arguments, ease_config_from_args, easer_for
from sonobot.agents.policy import POLICY_HELP, policy_or_shipped
from sonobot.agents.search import add_search_arguments, search_config_from_args, search_for, searching_act
from sonobot.agents.train import add_env_arguments, env_options_from_args
from sonobot.evaluation import evaluate
from sonobot.utils.timing import write_json


def add_arguments(parser) -> None:
    parser.add_argument("--policy", default=None, help=POLICY_HELP)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first episode (training uses 0..)")
    parser.add_argument("--json", metavar="FILE", default=None)
    add_search_arguments(parser)
    add_ease_arguments(parser)
    add_env_arguments(parser)


def run(args) -> int:
    config, ease = search_config_from_args(args), ease_config_from_args(args)
    policy = policy_or_shipped(args.policy)
    search = search_for(policy, config) if args.us_search else None
    easer = easer_for(policy, ease) if args.ease_press else None
    env = policy.make_env(**env_options_from_args(args), terminate_on_success=True)
    summary, _ = evaluate(env, searching_act(policy.act, search, easer), args.episodes, args.seed)
    env.close()
    summary.update(policy=str(policy.path), seed=args.seed, us_search=None if search is None else asdict(search.config),
                   ease_press=None if easer is None else asdict(easer.config))
    for k, v in summary.items():
        print(f"{k:<20} {v}")
    write_json(args.json, summary)
    return 0
