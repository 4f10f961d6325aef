"""Prototype: the US search added to the policy's command (for moving phantoms)."""
import sys, json, math, time, numpy as np
from collections import deque
from sonobot.agents.policy import load_policy
from sonobot.evaluation import run_episode

class Follow:
    def __init__(self, policy, K=1500.0, ax=0.010, ay=0.008, period=3.0, beta=0.2, tau=0.05, vmax=0.015, rmax=0.015,
                 s_goal=0.75, s_floor=0.4, a_min=0.15, contact_s=1.0, lag=3, hz=10.0):
        self.p = policy; self.__dict__.update(dict(K=K, ax=ax, ay=ay, T=period, beta=beta, tau=tau, vmax=vmax, rmax=rmax,
            s_goal=s_goal, s_floor=s_floor, a_min=a_min, contact_s=contact_s, lag=lag, dt=1/hz))
        self.reset(); self.t_last = -1
    def reset(self):
        self.t_c = None; self.d = None; self.cmds = deque(maxlen=self.lag + 1); self.pairs = deque(maxlen=int(self.T/self.dt)); self.recent = deque(maxlen=10)
    def __call__(self, obs, info):
        a = np.array(self.p.act(obs, info), dtype=np.float32)
        t = float(info["time_s"])
        if t <= self.t_last: self.reset()
        self.t_last = t
        if not info["in_contact"]:
            self.reset(); return a
        if self.t_c is None: self.t_c = t
        if t - self.t_c < self.contact_s: return a
        if self.d is None: self.d = np.zeros(2); self.t0 = t
        s = float(info["us_similarity"]); self.recent.append(s)
        sr = float(np.mean(self.recent))
        amp = float(np.clip((self.s_goal - sr)/(self.s_goal - self.s_floor), self.a_min, 1.0))
        if len(self.cmds) >= self.lag:
            self.pairs.append((self.cmds[-self.lag], s))
        n = int(self.T/self.dt)
        if len(self.pairs) >= n:
            O = np.array([h[0] for h in self.pairs]); S = np.convolve([h[1] for h in self.pairs], np.ones(3)/3, mode='same')
            w = np.exp((S - S.max())/self.tau); w /= w.sum()
            step = self.beta*(w @ O - self.d)
            nn = np.linalg.norm(step)
            if nn > self.vmax*self.dt: step *= self.vmax*self.dt/nn
            self.d = self.d + step; r = np.linalg.norm(self.d)
            if r > self.rmax: self.d *= self.rmax/r
        ph = 2*math.pi*(t - self.t0)/self.T
        off = self.d + amp*np.array([self.ax*math.sin(ph), self.ay*math.sin(2*ph)])
        self.cmds.append(off.copy())
        a[:2] = np.clip(a[:2] + self.K*off/15.0, -1, 1)
        return a

if __name__ == "__main__":
    pol = load_policy(sys.argv[1])
    phantom, motion, interf, seed0, n = sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), int(sys.argv[6])
    kw = json.loads(sys.argv[7]) if len(sys.argv) > 7 else {}
    env = pol.make_env(phantom=phantom, motion=motion, interference=interf, terminate_on_success=True)
    off = kw.pop("off", None)
    act = pol.act if off else Follow(pol, **kw)
    ok = 0; t0 = time.time()
    for k in range(n):
        r = run_episode(env, act, seed0 + k)
        ok += r.success
        print(json.dumps({"seed": seed0+k, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm, "viol": r.safety_violation}), flush=True)
    print("SUCCESS", ok/n, "wall", round(time.time()-t0), flush=True)
