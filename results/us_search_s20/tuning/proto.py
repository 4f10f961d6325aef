"""Prototype: US-similarity search taking over the lateral command once the policy settles."""
import sys, json, math, time, numpy as np
from collections import deque
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import run_episode

class Search:
    def __init__(self, policy, K=1500.0, ax=0.003, ay=0.008, period=6.0, eta=2e-5, vmax=0.004, rmax=0.03,
                 s_goal=0.75, s_floor=0.4, a_min=0.15, still_v=5.0, still_w=2.0, hz=10.0, mode='regress', tau=0.05, beta=0.1):
        self.p, self.K, self.ax, self.ay, self.T, self.eta, self.vmax, self.rmax = policy, K, ax, ay, period, eta, vmax, rmax
        self.s_goal, self.s_floor, self.a_min, self.still_v, self.still_w, self.dt = s_goal, s_floor, a_min, still_v, still_w, 1/hz
        self.mode, self.tau, self.beta = mode, tau, beta
        self.reset()
    def reset(self):
        self.track = deque(); self.active = False; self.c = None; self.win = deque(maxlen=int(self.T/self.dt)); self.recent = deque(maxlen=10); self.t_last = -1
    def __call__(self, obs, info):
        a = np.array(self.p.act(obs, info), dtype=np.float32)
        t = float(info["time_s"]); 
        if t <= self.t_last: self.reset()
        self.t_last = t
        xy = np.asarray(info["probe_position"], float)[:2]
        if not info["in_contact"]:
            self.reset(); self.t_last = t; return a
        if not self.active:
            self.track.append((t, xy))
            while len(self.track) > 1 and self.track[1][0] <= t - self.still_w + 1e-9: self.track.popleft()
            t0, xy0 = self.track[0]
            if t - t0 >= self.still_w - 1e-9 and 1e3*np.linalg.norm(xy - xy0) < self.still_v*(t - t0):
                self.active, self.c, self.t0 = True, xy.copy(), t; self.c0 = xy.copy()
            else:
                return a
        s = float(info["us_similarity"]) if info.get("us_coupled", True) else 0.0
        self.win.append((xy.copy(), s)); self.recent.append(s)
        if len(self.win) == self.win.maxlen:
            P = np.array([w[0] for w in self.win]); S = np.array([w[1] for w in self.win])
            dP = P - P.mean(0); dS = S - S.mean()
            if self.mode == 'regress':
                C = dP.T @ dP + 1e-7*np.eye(2)
                g = np.linalg.solve(C, dP.T @ dS)
                step = self.eta * g
            else:
                Ss = np.convolve(S, np.ones(3)/3, mode='same')
                w = np.exp((Ss - Ss.max())/self.tau); w /= w.sum()
                step = self.beta * (w @ P - self.c)
            n = np.linalg.norm(step)
            if n > self.vmax*self.dt: step *= self.vmax*self.dt/n
            self.c = self.c + step
            d = self.c - self.c0; nd = np.linalg.norm(d)
            if nd > self.rmax: self.c = self.c0 + d*self.rmax/nd
        sr = float(np.mean(self.recent))
        amp = float(np.clip((self.s_goal - sr)/(self.s_goal - self.s_floor), self.a_min, 1.0))
        ph = 2*math.pi*(t - self.t0)/self.T
        target = self.c + amp*np.array([self.ax*math.sin(ph), self.ay*math.sin(2*ph)])
        a[:2] = np.clip(self.K*(target - xy)/15.0, -1, 1)
        return a

if __name__ == "__main__":
    pol = policy_or_shipped(sys.argv[1] if sys.argv[1] != "shipped" else None)
    phantom, seed0, n = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    kw = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
    env = pol.make_env(phantom=phantom, terminate_on_success=True)
    act = Search(pol, **kw) if kw.get("off") is None else pol.act
    kw.pop("off", None)
    ok = 0; t0 = time.time()
    for k in range(n):
        r = run_episode(env, act, seed0 + k)
        ok += r.success
        print(json.dumps({"seed": seed0+k, "success": r.success, "t": r.time_to_image_s, "off": r.final_offset_mm, "x": r.final_probe_x_mm, "y": r.final_probe_y_mm, "viol": r.safety_violation}), flush=True)
    print("SUCCESS", ok/n, "wall", round(time.time()-t0), flush=True)
