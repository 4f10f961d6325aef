import sys, json, numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import USSearch, SearchConfig, searching_act
from sonobot.evaluation import run_episode
pol = policy_or_shipped(None)
env = pol.make_env(phantom="spine", terminate_on_success=True)
kw = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
if "amplitude_mm" in kw: kw["amplitude_mm"] = tuple(kw["amplitude_mm"])
search = USSearch(SearchConfig(**kw))
class Rec:
    def __call__(self, obs, info):
        a = search(pol.act(obs, info), info)
        if search.searching and self.start is None:
            w = env.unwrapped.world; self.start = (w.probe_in_phantom()[:3, 3]*1e3).round(1).tolist(); self.t = info["time_s"]
        return a
rec = Rec()
for k in range(int(sys.argv[2])):
    rec.start = None; rec.t = None
    r = run_episode(env, rec, int(sys.argv[1]) + k)
    print(json.dumps({"seed": r.seed, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm, "x": r.final_probe_x_mm, "y": r.final_probe_y_mm, "start": rec.start, "t_start": rec.t}), flush=True)
