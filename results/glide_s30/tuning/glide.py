"""Session 30 scratch: a glide for the far chase of the centred configuration (../../track_s23/tuning/centred.py).

results/far_s29/far.txt: in the moving dome's misses the policy commands towards the target near the lateral bound for
most of the episode, and the probe, pressed at 6-14 N into tissue, slides at about 15 mm/s (friction takes part of the
lateral command; the admittance's free speed at the bound is 30 mm/s) while the target gets away. The glider, applied
after the easer, lightens the press to `touch` (a fraction of the bound, i.e. of 15 N) once the probe has been in
contact with the lateral command above `above` of the bound for `after_s` seconds running, and gives the press back
when the lateral command falls below `release` of the bound (the policy's command shrinks near the target) or the
probe leaves the surface. It reads only the policy's action, the contact and the time.

python glide.py SETTINGS PHANTOM COND SEED0 N OUT.json : SETTINGS Glider fields (JSON), the SCRIPT of
results/track_s23/tuning/pair.sh."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402


class Glider:
    def __init__(self, above=0.9, after_s=1.0, release=0.6, touch=0.1):
        self.above, self.after_s, self.release, self.touch = above, after_s, release, touch
        self._since, self._t_last, self.gliding, self.steps = None, -np.inf, False, 0

    def __call__(self, action, info):
        t = float(info["time_s"])
        lateral = float(np.hypot(action[0], action[1]))
        if t <= self._t_last or not info["in_contact"]:
            self._since, self.gliding = None, False  # a new episode, or free air
        self._t_last = t
        if not info["in_contact"]:
            return action
        if lateral < self.release:
            self._since, self.gliding = None, False
        elif lateral > self.above and self._since is None:
            self._since = t
        if self._since is not None and t - self._since >= self.after_s:
            self.gliding = True
        return self.lighten(action) if self.gliding else action

    def lighten(self, action):
        """The action with no more press than the light touch (also results/gate_s31/tuning/hop.py's)."""
        self.steps += 1
        out = np.array(action, dtype=np.float32)
        out[2] = max(float(out[2]), -self.touch)
        return out


if __name__ == "__main__":
    cli(lambda settings, phantom, cond: centred(phantom, cond, extra=(Glider(**settings),)))
