"""The best measured Table I configuration (session 23): the shipped ensemble with session 19's gated sweep
(runs/ensemble3_sweep_still), the centring by the US image and the eased press, for the tuning scripts that run it
(trace.py here, results/flank_s25/tuning/guard.py, results/rate_s26/tuning/rate.py), and `cli`, the command line of
the scripts that pair.sh runs (results/esc_s28/tuning/esc.py and boost.py, results/smooth_s29/tuning/smooth.py,
results/chase_s29/tuning/chase.py)."""
import json
import sys
from dataclasses import asdict
from sonobot.agents.centre import CentreConfig, USCentrer
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import searching_act
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS


def centred(phantom, cond, centre=CentreConfig(), extra=(), policy="runs/ensemble3_sweep_still", wrap=None, ease=EaseConfig(),
            **env_options):
    """(env, act) of Table I's cell PHANTOM COND with the configuration: `centre` the centrer's settings (None: no
    centrer), `extra` finishers applied after the easer, `policy` the policy folder in place of the shipped ensemble
    with the gated sweep, `wrap` a function of the policy's own ``act(obs, info)`` giving the act the finishers follow
    (results/esc_s28/tuning/boost.py), `ease` the easer's settings (results/chase_s29/tuning/chase.py),
    `env_options` overriding the cell's env options."""
    policy = policy_or_shipped(policy)
    env = policy.make_env(phantom=phantom, terminate_on_success=True, **dict(CONDITIONS[cond], **env_options))
    act = policy.act if wrap is None else wrap(policy.act)
    return env, searching_act(act, None if centre is None else USCentrer(centre), PressEaser(ease), *extra)


def block(env, act, seed0, n, out):
    """N seeded episodes from SEED0, written as a JSON list to OUT; returns the number imaged."""
    res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
    json.dump(res, open(out, "w"))
    return sum(r["success"] for r in res)


def cli(make):
    """SETTINGS PHANTOM COND SEED0 N OUT.json from the command line: `make(settings, phantom, cond)` gives (env, act) for
    SETTINGS (JSON); N episodes from SEED0 are written to OUT and the number imaged printed after the arguments."""
    settings, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), *sys.argv[2:4], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
    env, act = make(settings, phantom, cond)
    print(json.dumps(settings), phantom, cond, seed0, block(env, act, seed0, n, out), "/", n, flush=True)
