import sys, json, numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import USSearch, SearchConfig
pol = policy_or_shipped(None)
kw = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
env = pol.make_env(phantom="spine", terminate_on_success=True)
S = USSearch(SearchConfig(**kw))
obs, info = env.reset(seed=int(sys.argv[1]))
for k in range(200):
    a = S(pol.act(obs, info), info)
    obs, r, te, tr, info = env.step(a)
    w = env.unwrapped.world
    pp = w.probe_in_phantom()[:3, 3]*1e3
    if k % 3 == 0 or te or tr:
        c = "" if S.centre is None else f"amp={S.amplitude():.2f} g={S.growth(info['time_s']):.2f} c=({S.centre[0]*1e3:.0f},{S.centre[1]*1e3:.0f})w"
        print(f"t={info['time_s']:.1f} s={info['us_similarity']:.2f} F={info['normal_force']:.1f} ph=({pp[0]:.1f},{pp[1]:.1f},{pp[2]:.1f}) w=({info['probe_position'][0]*1e3:.0f},{info['probe_position'][1]*1e3:.0f}) a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f}) {c} succ={info['is_success']} {info['safety_violation']}")
    if te or tr: break
