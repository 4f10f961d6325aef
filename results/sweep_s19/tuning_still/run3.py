"""One Table I cell (30 trials) of a policy folder: python run3.py POLICY PHANTOM MOTION INTERFERENCE SEED (one JSON line)."""
import json
import sys

from sonobot.agents.policy import load_policy
from sonobot.evaluation import evaluate

policy, phantom, motion, interference, seed = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
pol = load_policy(policy)
env = pol.make_env(phantom=phantom, terminate_on_success=True, motion=motion, interference=interference)
s, _ = evaluate(env, pol.act, 30, seed, progress=False)
print(json.dumps({"args": sys.argv[1:], **{k: s[k] for k in ("success_rate", "time_to_image_s", "safety_violations", "miss_offset_mm")}}))
