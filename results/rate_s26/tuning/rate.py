"""python rate.py MODE PHANTOM COND SEED0 N OUT.json : session 23's best measured configuration (runs/ensemble3_sweep_still
with the centring by the US image and the eased press) on N seeded Table I episodes, with the env options of MODE
(JSON, e.g. {"agent_hz": 20}: the policy acts twice as often; {} is the configuration as reported).

The policy's action is a desired contact force, which means the same at any agent rate; at 20 Hz the camera frame it
acts on is 50 ms old instead of 100 ms. Every time-based setting (the success hold, the episode's 20 s, the sweep's gate,
the easer's window) is in seconds, so it is unchanged."""
import json, sys
from dataclasses import asdict
from sonobot.agents.centre import CentreConfig, USCentrer
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import searching_act
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

mode, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **dict(CONDITIONS[cond], **mode))
act = searching_act(policy.act, USCentrer(CentreConfig()), PressEaser(EaseConfig()))
res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
json.dump(res, open(out, "w"))
print(json.dumps(mode), phantom, cond, seed0, sum(r["success"] for r in res), "/", n, flush=True)
