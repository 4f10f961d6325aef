"""Session 31 scratch: session 30's glide (../../glide_s30/tuning/glide.py) with looks, for the far chase of the centred
configuration (../../track_s23/tuning/centred.py).

The glide lightened the press to a touch once the policy had commanded near the lateral bound in contact for a while,
and lost images near the target, where the policy still commands near the bound and a light touch shows no image
(the dome at 4 N: no image on the target; results/gate_s31/tuning/simdist.txt: at full press the similarity is
0.58-0.85 within 4 mm, at most 0.58 in nine of ten steps beyond 7 mm). The hopper glides in bursts of `glide_s`, each
followed by a look of `look_s` at the policy's own press; a look whose similarity (after its first step, while the press
builds up) reaches `gate` ends the chase, and so does any full-press step at or above it: then no glide for `hold_s`
(longer than the env's 1 s hold). It reads only the policy's action, the contact, the time and the similarity.

python hop.py SETTINGS PHANTOM COND SEED0 N OUT.json : SETTINGS Hopper fields (JSON), the SCRIPT of
results/track_s23/tuning/pair.sh."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "glide_s30" / "tuning"))
from centred import centred, cli  # noqa: E402
from glide import Glider  # noqa: E402


class Hopper(Glider):
    def __init__(self, above=0.7, after_s=0.5, release=0.4, touch=0.1, glide_s=0.5, look_s=0.3, gate=0.55, hold_s=1.5):
        self.above, self.after_s, self.release, self.touch = above, after_s, release, touch
        self.glide_s, self.look_s, self.gate, self.hold_s = glide_s, look_s, gate, hold_s
        self.steps = 0
        self._reset(-np.inf)

    def _reset(self, t):
        self._since, self._t_last, self._hold_until, self._was_light = None, t, -np.inf, False

    def __call__(self, action, info):
        t = float(info["time_s"])
        if t <= self._t_last or not info["in_contact"]:
            self._reset(t)  # a new episode, or free air
            return action
        self._t_last = t
        lateral = float(np.hypot(action[0], action[1]))
        # the similarity of a step after a full-press one: a good view ends the chase
        if not self._was_light and float(info["us_similarity"]) >= self.gate:
            self._hold_until, self._since = t + self.hold_s, None
        if lateral < self.release or t < self._hold_until:
            self._since = None
        elif lateral > self.above and self._since is None:
            self._since = t
        light = False
        if self._since is not None and t - self._since >= self.after_s:
            phase = (t - self._since - self.after_s) % (self.glide_s + self.look_s)
            light = phase < self.glide_s - 1e-9
        self._was_light = light
        return self.lighten(action) if light else action


if __name__ == "__main__":
    cli(lambda settings, phantom, cond: centred(phantom, cond, extra=(Hopper(**settings),)))
