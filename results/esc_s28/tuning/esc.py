"""Session 28 scratch: extremum seeking across the probe's array, where the US image gives no sign (session 23:
phantom 2's near misses end ~3 mm across the array). While the probe touches and the image matches the template
(us_lateral_match >= MIN_MATCH), a lateral force dither of AMP N (period PERIOD s) is added across the array; the
similarity's high-passed part, correlated with the probe's high-passed position across the array, estimates the slope
of the similarity there, and GAIN N per unit slope (1/mm) pushes up it.

python esc.py SETTINGS PHANTOM COND SEED0 N OUT.json : the centred configuration (../../track_s23/tuning/centred.py)
with the finisher after the easer (SETTINGS: JSON of ESC's keyword arguments; {} = no finisher).
python esc.py SETTINGS PHANTOM COND SEED trace : one episode step by step."""
import json, math, sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402


class ESC:
    def __init__(self, amp=2.0, period=1.0, gain=10.0, tau=1.0, avg=2.0, min_match=0.3, hz=10.0, force_scale=15.0):
        self.amp, self.period, self.gain, self.min_match, self.scale = amp, period, gain, min_match, force_scale
        self.a_hp, self.a_avg = 1 / (tau * hz), 1 / (avg * hz)
        self.t_last, self.log, self.slope = math.inf, None, None
        """log: (y, yh, sh, slope, f) of the last step it acted on, None where it did not act."""
        self.reset()

    def reset(self):
        self.s_mean = self.y_mean = None
        self.sy = self.yy = 0.0
        self.axis = np.array([1.0, 0.0])

    @property
    def across(self):
        """The unit vector across the array in the world's xy plane."""
        return np.array([-self.axis[1], self.axis[0]])

    def __call__(self, action, info):
        t = float(info["time_s"])
        if t < self.t_last:
            self.reset()
        self.t_last = t
        lat = np.asarray(info["us_lateral_offset"], float)[:2]
        if np.linalg.norm(lat) > 1e-6:
            self.axis = lat / np.linalg.norm(lat) * (1 if lat[0] >= 0 else -1)  # the array's axis, not the offset's sign
        across = self.across
        match = float(info["us_lateral_match"])
        if not info["in_contact"]:
            self.s_mean = None
            self.sy = 0.0
            self.log = None
            return action
        if not math.isfinite(match) or match < self.min_match:
            self.log = None
            return action
        s, y = float(info["us_similarity"]), 1e3 * float(np.dot(np.asarray(info["probe_position"], float)[:2], across))
        if self.s_mean is None:
            self.s_mean, self.y_mean = s, y
        self.s_mean += (s - self.s_mean) * self.a_hp
        self.y_mean += (y - self.y_mean) * self.a_hp
        sh, yh = s - self.s_mean, y - self.y_mean
        self.sy += (sh * yh - self.sy) * self.a_avg
        self.yy += (yh * yh - self.yy) * self.a_avg
        slope = self.slope = self.sy / max(self.yy, 0.25)  # per mm
        f = self.amp * math.sin(2 * math.pi * t / self.period) + self.gain * slope
        f = float(np.clip(f, -6.0, 6.0))
        out = np.array(action, dtype=np.float32)
        out[:2] = np.clip(out[:2] + (f / self.scale) * across, -1.0, 1.0)
        self.log = (y, yh, sh, slope, f)
        return out


def trace(settings, phantom, cond, seed):
    """One episode step by step: the probe's offset, across the array too, and the finisher's log."""
    from sonobot.evaluation import run_episode

    esc = ESC(**settings) if settings else None
    env, act = centred(phantom, cond, extra=(esc,) if esc else ())

    def traced(obs, info):
        a = act(obs, info)
        d = (info["probe_position"] - info["target_position"]) * 1e3
        acr = np.dot(d[:2], esc.across) if esc else float("nan")
        lg = " ".join(f"{v:.2f}" for v in esc.log) if esc and esc.log else "-"
        print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} s={info['us_similarity']:.2f} m={info['us_lateral_match']:.2f} "
              f"p-t=({d[0]:.1f},{d[1]:.1f}) across={acr:.1f} esc[y yh sh slope f]={lg}")
        return a
    r = run_episode(env, traced, seed)
    print(r.success, r.safety_violation, r.steps, r.final_offset_mm)


if __name__ == "__main__":
    if sys.argv[5] == "trace":
        trace(json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]))
    else:
        cli(lambda settings, phantom, cond: centred(phantom, cond, extra=(ESC(**settings),) if settings else ()))
