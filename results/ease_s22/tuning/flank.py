import sys, numpy as np, gymnasium as gym
import sonobot.env  # noqa
from sonobot.baselines.scripted import PrivilegedController
from sonobot.agents.ease import PressEaser
def path(ease, seed=3, out_s=2.0, back_s=2.0):
    env = gym.make("sonobot/UltrasoundScan-v0", phantom="phantom3", max_episode_seconds=30.0)
    obs, info = env.reset(seed=seed)
    ctrl = PrivilegedController(env.unwrapped)
    easer = PressEaser(bound=15.0) if ease else None
    ys = []
    while info["time_s"] < 6.0:
        obs, _, term, trunc, info = env.step(ctrl.act(info))
    t1 = info["time_s"]
    while info["time_s"] < t1 + out_s + back_s:
        side = 1.0 if info["time_s"] < t1 + out_s else -1.0
        a = np.float32([0.0, (15.0 if side > 0 else float(sys.argv[2])) * side, -15.0])
        if easer is not None and side < 0: a = easer(a, info)
        obs, _, term, trunc, info = env.step(a)
        d = (info["probe_position"] - info["target_position"]) * 1e3
        ys.append((round(info["time_s"],1), round(d[1],1), round(d[2],1), int(info["in_contact"]), round(float(-info["contact_force"][2]),1), info["safety_violation"]))
        if term or trunc: break
    env.close()
    return ys
for e in (False, True):
    pass
for e in (False, True):
    ys = path(e, out_s=float(sys.argv[1]))
    print(e, [y[:5] for y in ys[::4]], ys[-1])
