"""python cell.py MODE PHANTOM COND SEED0 N OUT.json : the best Table I configuration so far (the shipped
ensemble with session 19's gated sweep, runs/ensemble3_sweep_still, and session 22's eased press) with a
prototype lateral finisher MODE applied to the model's command before the sweep and the easer.

MODE (a JSON object): {"kind": "none"} | {"kind": "gain", "g": G} (the lateral command times G in
contact) | {"kind": "int", "ki": KI, "tau": TAU} (a leaky integral of the lateral command in contact,
time constant TAU s, added with gain KI per s) | {"kind": "ff", "k": K} (the probe's own lateral
velocity in contact, K N·s/m, fed forward) | {"kind": "centre", "k": K, "cmin": C} (the lesion's offset
along the array from the US image: the template's column profile matched to the image's over shifts of
up to 12.5 mm; where the match's correlation is at least C, K (action units per mm) times that offset
is added to the x command)."""
import json, math, sys
from pathlib import Path
from dataclasses import asdict
import numpy as np
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped, swept
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

sys.path.insert(0, str(Path(__file__).parent))
from lateral import lateral_offset  # noqa: E402

mode, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
easer = PressEaser(EaseConfig())
DT = 0.1
state = {}

def track(a, info):
    kind = mode["kind"]
    if info.get("time_s", 1) <= 0.11:
        state.clear()
    if not info["in_contact"]:
        state.clear()
        return a
    a = np.array(a, dtype=np.float32)
    if kind == "gain":
        a[:2] = np.clip(a[:2] * mode["g"], -1, 1)
    elif kind == "int":
        i = state.get("i", np.zeros(2)) * math.exp(-DT / mode["tau"]) + a[:2] * DT
        state["i"] = i
        a[:2] = np.clip(a[:2] + mode["ki"] * i, -1, 1)
    elif kind == "ff":
        xy = np.asarray(info["probe_position"])[:2].copy()
        if "pxy" in state:
            a[:2] = np.clip(a[:2] + mode["k"] * (xy - state["pxy"]) / DT / 15.0, -1, 1)
        state["pxy"] = xy
    elif kind == "centre" and env.unwrapped.us_image.any():
        dx, corr = lateral_offset(env.unwrapped.us_image, env.unwrapped._matcher().template)
        state["last"] = (dx, corr)
        if corr >= mode["cmin"]:
            a[0] = np.clip(a[0] - mode["k"] * dx, -1, 1)
    return a

def act(obs, info):
    return easer(swept(policy, track(np.mean([m.predict(obs) for m in policy.members], axis=0).astype(np.float32), info), info), info)

res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
json.dump(res, open(out, "w"))
print(json.dumps(mode), phantom, cond, seed0, sum(r["success"] for r in res), "/", n, flush=True)
