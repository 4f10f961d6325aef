"""python trace.py PHANTOM COND SEED,SEED,... : episodes of session 23's best measured configuration (runs/ensemble3_sweep_still
with the centring and the eased press), every 0.5 s: whether the camera is occluded (the world's flag), the contact, the
similarity, the probe's offset from the target along and across its array and in height (mm), and the action. Run from
the repository root: python results/occl_s24/tuning/trace.py phantom2 interference-moved 5004,5015,6012,6023 >
results/occl_s24/tuning/trace.txt"""
import sys

import numpy as np
from sonobot.agents.centre import CentreConfig, USCentrer
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import searching_act
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS
phantom, cond = sys.argv[1], sys.argv[2]
seeds = [int(s) for s in sys.argv[3].split(",")]
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
act = searching_act(policy.act, USCentrer(CentreConfig()), PressEaser(EaseConfig()))
for seed in seeds:
    log = []
    def traced(obs, info):
        a = act(obs, info)
        w = env.unwrapped.world
        pos, R = w.probe_pose()
        d = info["probe_position"] - info["target_position"]
        along, across = float(d @ R[:, 0]) * 1e3, float(d @ R[:, 1]) * 1e3
        log.append(dict(t=round(info["time_s"], 1), occ=int(w.occluded), c=int(info["in_contact"]), s=round(info["us_similarity"], 2),
                        al=round(along, 1), ac=round(across, 1), dz=round(float(d[2]) * 1e3, 1), a=np.round(a, 2).tolist()))
        return a
    r = run_episode(env, traced, seed)
    print(f"== seed {seed}: success {r.success} {r.safety_violation} steps {r.steps} offset {r.final_offset_mm}")
    for e in log[::5]:
        print(f"t={e['t']:4.1f} occ={e['occ']} c={e['c']} s={e['s']:.2f} along={e['al']:6.1f} across={e['ac']:6.1f} dz={e['dz']:6.1f} a={e['a']}")
