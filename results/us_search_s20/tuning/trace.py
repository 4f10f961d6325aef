import sys, json, numpy as np
sys.path.insert(0, "/tmp/land")
from proto import Search
from sonobot.agents.policy import policy_or_shipped
pol = policy_or_shipped(None)
kw = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
env = pol.make_env(phantom="spine", terminate_on_success=True)
S = Search(pol, **kw)
obs, info = env.reset(seed=int(sys.argv[1]))
for k in range(200):
    a = S(obs, info)
    obs, r, te, tr, info = env.step(a)
    w = env.unwrapped.world
    pp = w.probe_in_phantom()[:3, 3]*1e3; tg = np.asarray(w.phantom.target_surface_point)*1e3
    if k % 5 == 0 or te or tr:
        print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} act={int(S.active)} s={info['us_similarity']:.2f} F={info['normal_force']:.1f} ph=({pp[0]-tg[0]:.1f},{pp[1]-tg[1]:.1f}) a={np.round(a,2)}")
    if te or tr: break
