import sys, json, numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.sweep import SweepConfig
phantom, motion, sweep = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
pol = policy_or_shipped("ensemble")
env = pol.make_env(phantom=phantom, terminate_on_success=False, motion=motion)
sw = SweepConfig(3.0, 8.0)
W = 20  # steps = 2 s
speeds = []
for seed in range(9000, 9008):
    obs, info = env.reset(seed=seed)
    pos, contact_seen = [], False
    for k in range(199):
        a = pol.act(obs, info)
        if sweep: a = sw.apply(a, info, 15.0)
        obs, r, term, trunc, info = env.step(a)
        pos.append(np.array(info["probe_position"][:2]))
        contact_seen |= info["in_contact"]
        if contact_seen and len(pos) > W and info["time_s"] > 9.0:
            speeds.append(1e3 * np.linalg.norm(pos[-1] - pos[-1 - W]) / 2.0)
        if term or trunc: break
s = np.array(speeds)
print(phantom, motion, "sweep" if sweep else "plain", "n", s.size, "pct10/25/50/75/90 mm/s", np.percentile(s, [10, 25, 50, 75, 90]).round(2).tolist(), "frac<4", round(float((s < 4).mean()), 2), "frac<6", round(float((s < 6).mean()), 2))
