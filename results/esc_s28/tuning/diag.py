"""python diag.py SETTINGS PHANTOM COND SEED0 N : whether esc.py's slope estimate points up the similarity: over the
steps where it acts in N episodes, the share whose estimated slope has the sign that points towards the target across
the array (the probe at +d mm across: the slope should be < 0), by how far across the probe is."""
import json, sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred  # noqa: E402
from esc import ESC  # noqa: E402
from sonobot.evaluation import run_episode  # noqa: E402

settings, phantom, cond, seed0, n = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
esc = ESC(**settings)
env, act = centred(phantom, cond, extra=(esc,))
rows = []
def traced(obs, info):
    a = act(obs, info)
    if esc.log:
        d = (info["probe_position"] - info["target_position"])[:2] * 1e3
        rows.append((float(np.dot(d, esc.across)), esc.slope))
    return a
for k in range(n):
    run_episode(env, traced, seed0 + k)
r = np.array(rows)
for lo, hi in [(0, 1.5), (1.5, 3), (3, 5), (5, 10)]:
    sel = (np.abs(r[:, 0]) >= lo) & (np.abs(r[:, 0]) < hi)
    ok = np.sign(r[sel, 1]) == -np.sign(r[sel, 0])
    print(f"|across| {lo}-{hi} mm: {sel.sum()} steps, slope points to the target in {ok.mean():.2f}")
