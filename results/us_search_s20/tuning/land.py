import sys, json, numpy as np, gymnasium as gym, sonobot
from sonobot.baselines.scripted import PrivilegedController, ScriptedConfig
phantom = sys.argv[1]; axis = sys.argv[2]
offs = np.arange(-24, 25, 4)
res = {}
for d in offs:
    vals = []
    for seed in range(2):
        env = gym.make("sonobot/UltrasoundScan-v0", phantom=phantom, motion="static", max_episode_seconds=10)
        ao = (d/1000, 0.0) if axis == "x" else (0.0, d/1000)
        ctl = PrivilegedController(env.unwrapped, ScriptedConfig(aim_offset=ao, max_press_boost=0.0))
        obs, info = env.reset(seed=seed)
        s = []
        for t in range(90):
            obs, r, term, trunc, info = env.step(ctl.act(info))
            if t >= 60: s.append(info["us_similarity"])
        vals.append(float(np.mean(s)))
        env.close()
    res[int(d)] = np.round(vals, 3).tolist()
    print(phantom, axis, d, res[int(d)], flush=True)
