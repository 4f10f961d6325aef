"""Session 24: a force-limit stop of session 23's best measured configuration (runs/ensemble3_sweep_still with the eased
press and the centring) on the moving dome, logged every 4th physics step from T s on, on version 1 of the motion model
(VERSION 1, read from git by jumps.py) or version 2 (2): the phantom's and the probe's positions (mm), the probe-phantom
contact points, their normal force (N) and mean normal. Run from the repository root:
python results/motion_s24/diag/spike.py 1 phantom3 moved 5000 8.4 > results/motion_s24/diag/spike_v1.txt"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sonobot.sim.world as W  # noqa: E402
from jumps import load_v1  # noqa: E402

version, phantom, cond, seed, t0 = int(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
if version == 1:
    W.PhantomMotion = load_v1().PhantomMotion  # the config classes are the same; only step() differs

from sonobot.agents.centre import CentreConfig, USCentrer  # noqa: E402
from sonobot.agents.ease import EaseConfig, PressEaser  # noqa: E402
from sonobot.agents.policy import policy_or_shipped  # noqa: E402
from sonobot.agents.search import searching_act  # noqa: E402
from sonobot.evaluation import run_episode  # noqa: E402
from sonobot.experiments.robustness import CONDITIONS  # noqa: E402

policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
act = searching_act(policy.act, USCentrer(CentreConfig()), PressEaser(EaseConfig()))
step, n, now = W.World.step, [0], [0.0]


def logged_step(self, torques):
    step(self, torques)
    n[0] += 1
    if now[0] >= t0 and n[0] % 4 == 0:
        cps = self.client.getContactPoints(self.robot, self.phantom_id, self.probe_link, -1)
        normal = np.round(np.mean([cp[7] for cp in cps], axis=0), 2).tolist() if cps else None
        pos, _ = self.probe_pose()
        print(f"  step {n[0]} phantom {np.round(self._phantom_transform()[:3, 3] * 1e3, 1).tolist()} probe {np.round(pos * 1e3, 1).tolist()} "
              f"contacts {len(cps)} normal force {sum(cp[9] for cp in cps):.1f} normal {normal}")


def logged_act(obs, info):
    now[0] = info["time_s"]
    a = act(obs, info)
    if now[0] >= t0:
        print(f"t={now[0]:.1f} F={np.round(info['contact_force'], 1).tolist()} action={np.round(a, 2).tolist()}")
    return a


W.World.step = logged_step
r = run_episode(env, logged_act, seed)
print(f"success {r.success}, safety {r.safety_violation}, steps {r.steps}, final offset {r.final_offset_mm} mm")
