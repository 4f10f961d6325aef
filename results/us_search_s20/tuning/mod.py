import sys, json
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import USSearch, searching_act
from sonobot.evaluation import run_episode
pol = policy_or_shipped(None)
env = pol.make_env(phantom="spine", terminate_on_success=True)
act = searching_act(pol.act, USSearch())
for k in range(int(sys.argv[2])):
    r = run_episode(env, act, int(sys.argv[1]) + k)
    print(json.dumps({"seed": r.seed, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm}), flush=True)
