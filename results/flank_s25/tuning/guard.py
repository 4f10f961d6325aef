"""python guard.py MODE PHANTOM COND SEED0 N OUT.json : session 23's best measured configuration (runs/ensemble3_sweep_still
with the centring by the US image and the eased press) with a prototype flank guard applied last, on N seeded episodes.

MODE (JSON): {"kind": "none"} | {"kind": "guard", "drop": D, "lift": L, "incl": I} | {"kind": "climb", "drop": D,
"press": P, "incl": I}. While the probe touches, its face is more than D mm below the highest point of the current
contact, and the measured lateral force exceeds I times the normal one (I = 0 when left out): "guard" commands (0, 0, L)
(L > 0 lifts the probe off); "climb" commands twice the measured lateral force (towards the top of a convex surface)
and a press of P (fractions of the 15 N bound). It reads only the contact, the probe's position and the measured force.
"""
import json, sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import block, centred  # noqa: E402

mode, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
st = {"t": -1.0, "zmax": None, "n": 0}

def guard(a, info):
    t = float(info["time_s"])
    if t <= st["t"]:
        st["zmax"] = None
    st["t"] = t
    if mode["kind"] == "none":
        return a
    if not info["in_contact"]:
        st["zmax"] = None
        return a
    z = float(info["probe_position"][2]) * 1e3
    st["zmax"] = z if st["zmax"] is None else max(st["zmax"], z)
    f = np.asarray(info["contact_force"], dtype=float)
    lat, nrm = float(np.hypot(f[0], f[1])), abs(float(f[2]))
    if z < st["zmax"] - mode["drop"] and lat > mode.get("incl", 0.0) * nrm:
        st["n"] += 1
        if mode["kind"] == "climb":
            out = np.array([2 * f[0] / 15, 2 * f[1] / 15, -mode["press"]], dtype=np.float32)
            return np.clip(out, -1, 1)
        return np.array([0.0, 0.0, mode["lift"]], dtype=np.float32)
    return a

env, act = centred(phantom, cond, extra=(guard,))
imaged = block(env, act, seed0, n, out)
print(json.dumps(mode), phantom, cond, seed0, imaged, "/", n, "guard steps", st["n"], flush=True)
