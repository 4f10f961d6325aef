"""Session 34: one Table I episode of the best configuration by the rules ("across": results/track_s23/tuning/centred.py's
centred configuration in the surface frame with the gain across the array), step by step: contact, the camera's
occlusion and a push, the similarity, the measured force (N) and its norm, the probe's position (mm), its offset from
the target (mm), the phantom's motion offset (mm), the probe face's centre in the phantom's frame (mm; phantom 2's
plateau spans |x| <= 44 mm, |y| <= 36 mm) and the action.
python results/fresh_s33/trace.py PHANTOM COND SEED, e.g. phantom2 moved 12018 (a force-limit stop at step 79)."""
import sys
from pathlib import Path

import numpy as np

from sonobot.evaluation import run_episode

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ease_s33" / "tuning"))
from ease import make  # noqa: E402  (the configuration with the easer and the gain at their defaults)

phantom, cond, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
env, act = make({"across": {}}, phantom, cond)


def traced(obs, info):
    a = act(obs, info)
    w, f, p = env.unwrapped.world, info["contact_force"], info["probe_position"] * 1e3
    d, off = (info["probe_position"] - info["target_position"]) * 1e3, w.motion.offset * 1e3
    loc = w.probe_in_phantom()[:3, 3] * 1e3
    print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} occ={int(w.occluded)} push={int(w.pushing)} s={info['us_similarity']:.2f} "
          f"F=({f[0]:.1f},{f[1]:.1f},{f[2]:.1f}) |F|={np.linalg.norm(f):.1f} p=({p[0]:.0f},{p[1]:.0f},{p[2]:.0f}) "
          f"p-t=({d[0]:.1f},{d[1]:.1f}) ph=({off[0]:.0f},{off[1]:.0f}) "
          f"loc=({loc[0]:.0f},{loc[1]:.0f},{loc[2]:.0f}) a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f})")
    return a


r = run_episode(env, traced, seed)
print(r.success, r.safety_violation, r.steps, r.final_offset_mm)
