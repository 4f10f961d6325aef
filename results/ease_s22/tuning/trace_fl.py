"""Trace one Table I episode of the shipped ensemble: python trace_fl.py PHANTOM COND SEED [every]."""
import sys, time
import numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

phantom, cond, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
every = int(sys.argv[4]) if len(sys.argv) > 4 else 1
policy = policy_or_shipped("ensemble")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
n = [0]
def traced(obs, info):
    a = policy.act(obs, info)
    n[0] += 1
    if n[0] % every == 0 or info.get("safety_violation"):
        w = info["probe_position"] * 1e3; tg = info["target_position"] * 1e3; f = info["contact_force"]
        print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} s={info['us_similarity']:.2f} F=({f[0]:.1f},{f[1]:.1f},{f[2]:.1f}) |F|={np.linalg.norm(f):.1f} "
              f"p-t=({w[0]-tg[0]:.1f},{w[1]-tg[1]:.1f},{w[2]-tg[2]:.1f}) a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f}) sv={info['safety_violation']}")
    return a
t0 = time.time()
r = run_episode(env, traced, seed)
print(r.success, r.safety_violation, r.steps, r.final_offset_mm, f"{time.time()-t0:.1f}s")
