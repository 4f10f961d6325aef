import sys, json, numpy as np, gymnasium as gym, sonobot
from sonobot.baselines.scripted import PrivilegedController, ScriptedConfig
phantom = sys.argv[1]; xs = [int(v) for v in sys.argv[2].split(",")]; seed = int(sys.argv[3])
for dx in xs:
  for dy in range(-12, 13, 2):
    env = gym.make("sonobot/UltrasoundScan-v0", phantom=phantom, motion="static", max_episode_seconds=10)
    ctl = PrivilegedController(env.unwrapped, ScriptedConfig(aim_offset=(dx/1000, dy/1000), max_press_boost=0.0))
    obs, info = env.reset(seed=seed)
    s = []
    for t in range(85):
        obs, r, term, trunc, info = env.step(ctl.act(info))
        if t >= 65: s.append(info["us_similarity"])
    env.close()
    print(json.dumps({"dx": dx, "dy": dy, "s": round(float(np.mean(s)), 3), "yaw": float(info["phantom_pose"][2])}), flush=True)
