"""Variants of the US search on tuning seeds: y scan that grows while nothing is seen."""
import sys, json, math, numpy as np
from sonobot.agents.policy import policy_or_shipped
from sonobot.agents.search import USSearch, SearchConfig
from sonobot.evaluation import run_episode

class Grow(USSearch):
    def __init__(self, cfg, seen=0.45, expand_s=3.0, max_growth=2.5, **kw):
        self.seen, self.expand_s, self.max_growth = seen, expand_s, max_growth
        super().__init__(cfg, **kw)
    def _restart(self):
        super()._restart(); self._seen_t = None
    def __call__(self, action, info):
        out = super().__call__(action, info)
        return out
    def set_point(self, t):
        c = self.config
        if self._seen_t is None: self._seen_t = t
        s3 = list(self._recent)[-3:]
        if s3 and np.mean(s3) >= self.seen: self._seen_t = t
        g = min(self.max_growth, 1.0 + (t - self._seen_t) / self.expand_s)
        phase = 2.0 * math.pi * (t - self._t0) / c.period_s
        scan = np.array([c.amplitude_mm[0] * math.sin(phase), g * c.amplitude_mm[1] * math.sin(2.0 * phase)])
        return self.centre + 1e-3 * self.amplitude() * scan

pol = policy_or_shipped(None)
env = pol.make_env(phantom="spine", terminate_on_success=True)
kw = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
gk = {k: kw.pop(k) for k in list(kw) if k in ("seen", "expand_s", "max_growth")}
if "amplitude_mm" in kw: kw["amplitude_mm"] = tuple(kw["amplitude_mm"])
search = Grow(SearchConfig(**kw), **gk) if gk else USSearch(SearchConfig(**kw))
act = lambda obs, info: search(pol.act(obs, info), info)
for k in range(int(sys.argv[2])):
    r = run_episode(env, act, int(sys.argv[1]) + k)
    print(json.dumps({"seed": r.seed, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm, "x": r.final_probe_x_mm, "y": r.final_probe_y_mm}), flush=True)
