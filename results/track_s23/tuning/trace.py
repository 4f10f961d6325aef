"""python trace.py PHANTOM COND SEED [EVERY] [CENTRE_JSON] [world|reading] [ENV_JSON] : one Table I episode of the best configuration
(runs/ensemble3_sweep_still with the eased press), with sonobot.agents.centre's USCentrer (CentreConfig
fields as JSON; 'null': none; default: the defaults) after the policy, step by step: the probe's offset
from the target (mm), the US image's reading along the array and its match, the similarity, the action.
With "world" (session 25), instead of the reading along the array: the camera's occlusion and a push, the
measured force (N), the probe's position (mm) and the phantom's motion offset (mm). ENV_JSON (session 32): env
options over the cell's, e.g. '{"force_frame": "surface"}'."""
import json, sys
from pathlib import Path
import numpy as np
from sonobot.agents.centre import CentreConfig
from sonobot.evaluation import run_episode
sys.path.insert(0, str(Path(__file__).resolve().parent))
from centred import centred  # noqa: E402

phantom, cond, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
every = int(sys.argv[4]) if len(sys.argv) > 4 else 1
settings = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
world = len(sys.argv) > 6 and sys.argv[6] == "world"
env_options = json.loads(sys.argv[7]) if len(sys.argv) > 7 else {}
env, act = centred(phantom, cond, None if settings is None else CentreConfig(**settings), **env_options)
n = [0]
def traced(obs, info):
    a = act(obs, info)
    n[0] += 1
    if n[0] % every == 0 or info.get("safety_violation"):
        d = (info["probe_position"] - info["target_position"]) * 1e3
        if world:
            w, f, p = env.unwrapped.world, info["contact_force"], info["probe_position"] * 1e3
            off = w.motion.offset * 1e3
            print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} occ={int(w.occluded)} push={int(w.pushing)} "
                  f"s={info['us_similarity']:.2f} F=({f[0]:.1f},{f[1]:.1f},{f[2]:.1f}) p=({p[0]:.0f},{p[1]:.0f},{p[2]:.0f}) "
                  f"p-t=({d[0]:.1f},{d[1]:.1f}) ph=({off[0]:.0f},{off[1]:.0f}) a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f})")
            return a
        print(f"t={info['time_s']:.1f} c={int(info['in_contact'])} s={info['us_similarity']:.2f} |F|={np.linalg.norm(info['contact_force']):.1f} "
              f"p-t=({d[0]:.1f},{d[1]:.1f}) read={1e3 * info['us_lateral_offset'][0]:.1f} m={info['us_lateral_match']:.2f} "
              f"a=({a[0]:.2f},{a[1]:.2f},{a[2]:.2f})")
    return a
r = run_episode(env, traced, seed)
print(r.success, r.safety_violation, r.steps, r.final_offset_mm)
