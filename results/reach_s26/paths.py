"""python paths.py PHANTOM COND SEED0 N [ACTION] : where the target goes in N seeded Table I episodes, driven by a
constant F2D ACTION (N, world; default 0 0 0: the probe stays in free air). One line per episode: seed, the phantom's
rest (x, y, mm, world), the largest motion offset (mm), and the target's range in world x and y (mm) over the 20 s.
The phantom's motion draws do not depend on the actions (checked by running two actions)."""
import sys
import numpy as np
import gymnasium as gym
import sonobot  # noqa: F401
from sonobot.experiments.robustness import CONDITIONS

phantom, cond, seed0, n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
action = np.array([float(v) for v in sys.argv[5:8]] if len(sys.argv) > 7 else [0.0, 0.0, 0.0], np.float32)
env = gym.make("sonobot/UltrasoundScan-v0", phantom=phantom, image_size=32, **CONDITIONS[cond])
for seed in range(seed0, seed0 + n):
    obs, info = env.reset(seed=seed)
    w = env.unwrapped.world
    rest = w.phantom_rest[:2] * 1e3
    tx, ty, off = [], [], []
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(action)
        done = term or trunc
        t = info["target_position"] * 1e3
        tx.append(t[0]); ty.append(t[1]); off.append(float(np.hypot(*w.motion.offset[:2])) * 1e3)
    print(f"{seed} rest=({rest[0]:.0f},{rest[1]:.0f}) max_off={max(off):.1f} tx=[{min(tx):.0f},{max(tx):.0f}] "
          f"ty=[{min(ty):.0f},{max(ty):.0f}] steps={len(tx)} end=({tx[-1]:.1f},{ty[-1]:.1f})", flush=True)
