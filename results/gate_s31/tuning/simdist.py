"""Session 31 scratch: the US similarity against the probe's distance to the target, in contact, in the base (centred)
configuration's episodes. python simdist.py PHANTOM COND SEED... → per-distance-bin similarity quantiles; simdist.txt
here is the last seven lines of `python results/gate_s31/tuning/simdist.py phantom3 interference-moved 9008 9021 9028
9047 9051 9057 9000 9001 9002 9003` (six misses and four imaged episodes of the base)."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred  # noqa: E402

phantom, cond, seeds = sys.argv[1], sys.argv[2], [int(s) for s in sys.argv[3:]]
env, act = centred(phantom, cond)
rows = []
for seed in seeds:
    obs, info = env.reset(seed=seed)
    done = False
    while not done:
        a = act(obs, info)
        obs, _, term, trunc, info = env.step(a)
        done = term or trunc
        if info["in_contact"]:
            d = np.asarray(info["probe_position"])[:2] - np.asarray(info["target_position"])[:2]
            rows.append((seed, 1e3 * float(np.hypot(*d)), float(info["us_similarity"]), float(-info["contact_force"][2]),
                         float(np.hypot(a[0], a[1]))))
    print(seed, info["is_success"], flush=True)
r = np.array(rows)
for lo, hi in ((0, 2), (2, 4), (4, 7), (7, 10), (10, 15), (15, 25), (25, 100)):
    m = (r[:, 1] >= lo) & (r[:, 1] < hi)
    if m.any():
        q = np.percentile(r[m, 2], [10, 50, 90])
        print(f"{lo:>3}-{hi:<3} mm  n={m.sum():5d}  sim p10/50/90 {q[0]:.2f} {q[1]:.2f} {q[2]:.2f}  force med {np.median(r[m, 3]):.1f}  lat cmd med {np.median(r[m, 4]):.2f}")
