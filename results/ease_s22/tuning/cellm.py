"""python cellm.py JSON PHANTOM COND SEED0 N OUT.json : the shipped ensemble with PressEaser(EaseConfig(**JSON)) (JSON 'null': none)."""
import json, sys
from dataclasses import asdict
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

settings, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
policy = policy_or_shipped("ensemble")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
easer = None if settings is None else PressEaser(EaseConfig(**settings))
act = policy.act if easer is None else (lambda obs, info: easer(policy.act(obs, info), info))
res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
json.dump(res, open(out, "w"))
print(sys.argv[1], phantom, cond, seed0, sum(r["success"] for r in res), "/", n)
