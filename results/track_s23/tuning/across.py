"""python across.py JSON PHANTOM COND SEED0 N OUT.json : exploration after the deciding run (session 23, not decided):
the best configuration with the centring (sonobot.agents.centre, the module) and a prototype search across the array,
where the image gives no sign. While the probe touches, the along-array reading is good (match >= 0.5, under
`along_mm`) and the mean similarity of the last three steps is below the threshold, a bias across the array (world
y) ramps at `rate` N/s up to `max_n`, reversing when the similarity falls `drop` below where this direction began;
at or above the threshold the bias is held; it is dropped in free air. JSON: those fields ({} : the defaults below;
null: no search, the centring alone)."""
import json, sys
from dataclasses import asdict
import numpy as np
from sonobot.agents.centre import USCentrer
from sonobot.agents.ease import PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import searching_act
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS

settings, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
cfg = {"rate": 8.0, "max_n": 4.0, "along_mm": 2.0, "drop": 0.05, "threshold": 0.65, **(settings or {})}
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
DT = 0.1


class Across:
    def __init__(self):
        self.reset()

    def reset(self):
        self.b, self.d, self.ref, self.sims, self.t = 0.0, 1.0, None, [], -1.0

    def __call__(self, a, info):
        if info["time_s"] <= self.t or not info["in_contact"]:
            self.reset()
        self.t = info["time_s"]
        if not info["in_contact"]:
            return a
        self.sims.append(info["us_similarity"])
        s3 = float(np.mean(self.sims[-3:]))
        along = abs(1e3 * float(info["us_lateral_offset"][0]))
        if info["us_lateral_match"] >= 0.5 and along < cfg["along_mm"] and s3 < cfg["threshold"]:
            if self.ref is None:
                self.ref = s3
            elif s3 < self.ref - cfg["drop"]:
                self.d, self.ref = -self.d, s3
            self.b = float(np.clip(self.b + self.d * cfg["rate"] * DT, -cfg["max_n"], cfg["max_n"]))
        out = np.array(a, dtype=np.float32)
        out[1] = np.clip(out[1] + self.b / 15.0, -1, 1)
        return out


finishers = [USCentrer(force_scale=15.0)] + ([Across()] if settings is not None else []) + [PressEaser()]
act = searching_act(policy.act, *finishers)
res = [asdict(run_episode(env, act, seed0 + k)) for k in range(n)]
json.dump(res, open(out, "w"))
print(json.dumps(settings), phantom, cond, seed0, sum(r["success"] for r in res), "/", n, flush=True)
