"""One spine episode of the search, every third step: python trace3.py SEED '{SearchConfig fields}'.
Each line: the step's info (time, similarity, normal force, the probe in the world), the probe in
the phantom frame, the action that follows it, and the search's scan size, growth and centre."""
import json
import sys

from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import SearchConfig, USSearch
from sonobot.evaluation import run_episode

policy = policy_or_shipped(None)
env = policy.make_env(phantom="spine", terminate_on_success=True)
search = USSearch(SearchConfig(**(json.loads(sys.argv[2]) if len(sys.argv) > 2 else {})))
steps = []


def traced(obs, info):
    a = search(policy.act(obs, info), info)
    steps.append(info["time_s"])
    if len(steps) % 3 == 1:
        pp = env.unwrapped.world.probe_in_phantom()[:3, 3] * 1e3
        w = info["probe_position"] * 1e3
        c = "" if search.centre is None else (f"amp={search.amplitude():.2f} g={search.growth(info['time_s']):.2f} "
                                              f"c=({search.centre[0] * 1e3:.0f},{search.centre[1] * 1e3:.0f})w")
        print(f"t={info['time_s']:.1f} s={info['us_similarity']:.2f} F={info['normal_force']:.1f} ph=({pp[0]:.1f},{pp[1]:.1f},{pp[2]:.1f}) "
              f"w=({w[0]:.0f},{w[1]:.0f}) a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f}) {c} succ={info['is_success']}")
    return a


r = run_episode(env, traced, int(sys.argv[1]))
print(f"success={r.success} time_to_image={r.time_to_image_s} final=({r.final_probe_x_mm},{r.final_probe_y_mm}) mm")
