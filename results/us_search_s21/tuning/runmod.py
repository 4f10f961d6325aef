import sys, json, numpy as np
sys.path.insert(0, "/tmp/land")
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import SearchConfig, searching_act
from sonobot.evaluation import run_episode
from sonobot.agents.search import USSearch
pol = policy_or_shipped(None)
env = pol.make_env(phantom="spine", terminate_on_success=True)
seeds = [int(s) for s in sys.argv[1].split(",")] if "," in sys.argv[1] else list(range(int(sys.argv[1]), int(sys.argv[1]) + int(sys.argv[2])))
opts = json.loads(sys.argv[3]); kw = opts.pop("cfg", {})
if "amplitude_mm" in kw: kw["amplitude_mm"] = tuple(kw["amplitude_mm"])
S = USSearch(SearchConfig(**kw))
act = searching_act(pol.act, S)
n = 0
for s in seeds:
    r = run_episode(env, act, s); n += r.success
    print(json.dumps({"seed": s, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm, "x": r.final_probe_x_mm, "y": r.final_probe_y_mm}), flush=True)
print("TOTAL", n, len(seeds))
