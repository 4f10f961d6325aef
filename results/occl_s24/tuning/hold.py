"""python hold.py MODE PHANTOM COND SEED0 N OUT.json : session 23's best measured configuration (the shipped ensemble
with the gated sweep, runs/ensemble3_sweep_still, the centring by the US image and the eased press) with a prototype
finisher MODE that holds the command while the camera is occluded, applied to the policy's command before the centring
and the easer. Prototype: it reads the world's occlusion flag (privileged), to bound what a detector could gain.

MODE (JSON): {"kind": "none"} | {"kind": "hold", "air": A, "press": P} : while occluded and the probe touches, the
lateral command is zero and the normal command the mean of the policy's over the last P s of unoccluded contact (the
policy's own when there was none); with A true, in free air too the lateral command is zero (the normal command the
policy's). {"kind": "dead", "press": P, "window": W, "tau": T} : dead reckoning, while occluded and the probe touches,
the lateral command is the mean of the policy's over the last W s of unoccluded contact, decaying with time constant T s
since the occlusion began (the drift's correlation time is 2 s), the normal command as in "hold"."""
import json, sys
from dataclasses import asdict
from collections import deque
import numpy as np
from sonobot.agents.centre import CentreConfig, USCentrer
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import searching_act
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

mode, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
state = {"t": -1.0, "press": deque(), "lat": deque(), "since": None}


def hold(a, info):
    t = float(info["time_s"])
    if t <= state["t"]:
        state["press"].clear()
        state["lat"].clear()
    state["t"] = t
    if mode["kind"] == "none":
        return a
    occluded = env.unwrapped.world.occluded
    press, lat = state["press"], state["lat"]
    if not info["in_contact"]:
        press.clear()
        lat.clear()
    if not occluded:
        state["since"] = None
        if info["in_contact"]:
            press.append(float(a[2]))
            lat.append(np.asarray(a[:2], dtype=float))
            while len(press) > max(1, int(round(mode["press"] * 10))):
                press.popleft()
            while len(lat) > max(1, int(round(mode.get("window", 0.5) * 10))):
                lat.popleft()
        return a
    if state["since"] is None:
        state["since"] = t
    out_ = np.array(a, dtype=np.float32)
    if info["in_contact"]:
        out_[:2] = 0.0
        if mode["kind"] == "dead" and lat:
            out_[:2] = np.mean(lat, axis=0) * np.exp(-(t - state["since"]) / mode["tau"])
        if press:
            out_[2] = np.mean(press)
    elif mode.get("air"):
        out_[:2] = 0.0
    return out_


act = searching_act(policy.act, hold, USCentrer(CentreConfig()), PressEaser(EaseConfig()))
res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
json.dump(res, open(out, "w"))
print(json.dumps(mode), phantom, cond, seed0, sum(r["success"] for r in res), "/", n, flush=True)
