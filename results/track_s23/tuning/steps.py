"""python steps.py PHANTOM COND SEED0 N OUT.npz : per-step log of cell.py's base configuration (mode
none): time, contact, similarity, the probe's and the target's world x-y (mm), episode index."""
import sys
import numpy as np
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

phantom, cond, seed0, n, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
easer = PressEaser(EaseConfig())
rows, k = [], [0]
def act(obs, info):
    a = easer(policy.act(obs, info), info)
    rows.append([k[0], info["time_s"], info["in_contact"], info["us_similarity"], *(np.asarray(info["probe_position"])[:2] * 1e3),
                 *(np.asarray(info["target_position"])[:2] * 1e3), *a])
    return a
ok = []
for i in range(n):
    k[0] = i
    ok.append(run_episode(env, act, seed0 + i).success)
np.savez(out, rows=np.array(rows, dtype=float), success=np.array(ok))
print(phantom, cond, seed0, sum(ok), "/", n)
