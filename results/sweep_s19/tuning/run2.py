import sys, json, numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.sweep import SweepConfig
from sonobot.evaluation import evaluate
phantom, motion, interf, force, period, seed = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
pol = policy_or_shipped("ensemble")
env = pol.make_env(phantom=phantom, terminate_on_success=True, motion=motion, interference=interf)
sw = SweepConfig(force, period) if force > 0 else None
act = (lambda o, i: sw.apply(pol.act(o, i), i, 15.0)) if sw else pol.act
s, res = evaluate(env, act, 30, seed, progress=False)
print(json.dumps({"args": sys.argv[1:], **{k: s[k] for k in ("success_rate", "time_to_image_s", "safety_violations", "miss_offset_mm")}}))
