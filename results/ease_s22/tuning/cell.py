"""python cell.py MODE PHANTOM COND SEED0 N OUT.json : the shipped ensemble with a wrapper MODE."""
import json, sys
import numpy as np
from dataclasses import asdict
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

mode, phantom, cond, seed0, n, out = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
policy = policy_or_shipped("ensemble")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])

state = {}
def act(obs, info):
    a = np.array(policy.act(obs, info), dtype=np.float32)
    occl = env.unwrapped.world.occluded
    if mode == "comply" and occl and info["in_contact"]:
        a[:2] = 0.0
    elif mode.startswith("damp") and info["in_contact"]:
        sims = state.setdefault("sims", [])
        sims.append(info["us_similarity"])
        if np.mean(sims[-3:]) >= 0.6: a[:2] *= float(mode[4:] or 0.3)
    elif mode.startswith("ff"):
        xy = np.asarray(info["probe_position"])[:2].copy()
        if info["in_contact"] and "pxy" in state:
            v = (xy - state["pxy"]) / 0.1
            a[:2] = np.clip(a[:2] + 500.0 * float(mode[2:]) * v / 15.0, -1, 1)
        if info["in_contact"]:
            state["pxy"] = xy
        else:
            state.pop("pxy", None)
    elif mode.startswith("stuck") and info["in_contact"]:
        xs = state.setdefault("xy", [])
        xs.append(np.asarray(info["probe_position"])[:2].copy())
        moved = np.linalg.norm(xs[-1] - xs[max(0, len(xs) - 6)]) / (0.1 * max(1, min(5, len(xs) - 1)))
        if np.hypot(a[0], a[1]) > 0.8 and moved < 0.010: a[2] *= float(mode[5:] or 0.5)
    elif mode.startswith("ease") and info["in_contact"]:
        if np.hypot(a[0], a[1]) > 0.8: a[2] *= float(mode[4:] or 0.5)
    elif mode == "hold" and occl:
        if "last" in state: a[:2] = state["last"][:2]
    if not occl:
        state["last"] = a.copy()
    if info.get("time_s", 1) <= 0.11: state.clear()
    return a
res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
json.dump(res, open(out, "w"))
print(mode, phantom, cond, seed0, sum(r["success"] for r in res), "/", n)
