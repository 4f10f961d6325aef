"""python sim_vs_offset.py PHANTOM : the privileged controller held on a static PHANTOM at press forces and aim
offsets (mm along world x and y); mean similarity over steps 60-100 and the fraction of steps >= 0.65, seeds 0-5."""
import sys
import numpy as np
import gymnasium as gym
import sonobot  # noqa: F401
from sonobot.baselines.scripted import PrivilegedController, ScriptedConfig

phantom = sys.argv[1]
forces = [float(f) for f in (sys.argv[2].split(",") if len(sys.argv) > 2 else ["9", "12", "15"])]
offsets = [(0, 0), (3, 0), (-3, 0), (0, 3), (0, -3), (5, 0), (0, 5)]
env = gym.make("sonobot/UltrasoundScan-v0", phantom=phantom, motion="static")
for f in forces:
    for dx, dy in offsets:
        sims = []
        for seed in range(6):
            ctl = PrivilegedController(env.unwrapped, ScriptedConfig(press_force=f, aim_offset=(dx * 1e-3, dy * 1e-3), max_press_boost=0.0))
            obs, info = env.reset(seed=seed)
            for k in range(100):
                obs, r, term, trunc, info = env.step(ctl.act(info))
                if k >= 60:
                    sims.append(info["us_similarity"])
                if term or trunc:
                    break
        s = np.array(sims)
        print(f"F={f:4.1f} off=({dx:+d},{dy:+d}) mean={s.mean():.3f} p(>=0.65)={np.mean(s >= 0.65):.2f} n={len(s)}", flush=True)
