"""python trace.py PHANTOM COND SEED [EVERY] : one Table I episode of session 23's best measured configuration
(runs/ensemble3_sweep_still, the centring by the US image and the eased press), every EVERY-th step and the last:
contact, occlusion, push, similarity, measured force (N), probe position (mm), probe minus target (mm), the phantom's
motion offset (mm) and the action."""
import sys
import numpy as np
from sonobot.agents.centre import CentreConfig, USCentrer
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import searching_act
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

phantom, cond, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
every = int(sys.argv[4]) if len(sys.argv) > 4 else 1
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
act = searching_act(policy.act, USCentrer(CentreConfig()), PressEaser(EaseConfig()))
n = [0]
def traced(obs, info):
    a = act(obs, info)
    n[0] += 1
    w = env.unwrapped.world
    if n[0] % every == 0 or info.get("safety_violation"):
        d = (info["probe_position"] - info["target_position"]) * 1e3
        p = info["probe_position"] * 1e3
        f = info["contact_force"]
        off = w.motion.offset * 1e3 if getattr(w, 'motion', None) is not None else np.zeros(3)
        print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} occ={int(w.occluded)} push={int(w.pushing)} s={info['us_similarity']:.2f} "
              f"F=({f[0]:.1f},{f[1]:.1f},{f[2]:.1f}) p=({p[0]:.0f},{p[1]:.0f},{p[2]:.0f}) p-t=({d[0]:.1f},{d[1]:.1f}) "
              f"ph=({off[0]:.0f},{off[1]:.0f}) a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f})")
    return a
r = run_episode(env, traced, seed)
print(r.success, r.safety_violation, r.steps, r.final_offset_mm)
