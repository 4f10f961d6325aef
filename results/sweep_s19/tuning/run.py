import sys, json, math, numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import evaluate, summarize
phantom, motion, interf, amp, period, axis = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), sys.argv[6]
seed = int(sys.argv[7]) if len(sys.argv) > 7 else 5000
n = int(sys.argv[8]) if len(sys.argv) > 8 else 30
pol = policy_or_shipped("ensemble")
env = pol.make_env(phantom=phantom, terminate_on_success=True, motion=motion, interference=interf)
state = {"t0": None}
def act(obs, info):
    a = pol.act(obs, info).copy()
    t = info.get("time_s", 0.0)
    if t == 0.0 or "time_s" not in info:
        state["t0"] = None
    if amp > 0 and info.get("in_contact"):
        if state["t0"] is None:
            state["t0"] = t
        ph = 2 * math.pi * (t - state["t0"]) / period
        if axis in ("x", "xy"):
            a[0] += amp * math.sin(ph)
        if axis in ("y", "xy"):
            a[1] += amp * (math.cos(ph) if axis == "xy" else math.sin(ph))
    return np.clip(a, -1, 1)
s, res = evaluate(env, act, n, seed, progress=False)
print(json.dumps({"args": sys.argv[1:], **{k: s[k] for k in ("success_rate", "time_to_image_s", "safety_violations", "miss_offset_mm")}}))
