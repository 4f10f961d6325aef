"""python centre_diag.py PHANTOM COND SEED0 N OUT.npz : how well lateral.lateral_offset reads the probe's
offset along the array (world x) in the base configuration's episodes (cell.py's mode none): per
coupled step the true offset (x, y, mm), the reading, its correlation and the similarity."""
import sys
from pathlib import Path
import numpy as np
from sonobot.agents.ease import EaseConfig, PressEaser
from sonobot.agents.policy import policy_or_shipped
from sonobot.evaluation import run_episode
from sonobot.experiments.robustness import CONDITIONS
sys.path.insert(0, str(Path(__file__).parent))
from lateral import band_rows, lateral_offset, lateral_offset_band  # noqa: E402

phantom, cond, seed0, n, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
policy = policy_or_shipped("runs/ensemble3_sweep_still")
env = policy.make_env(phantom=phantom, terminate_on_success=True, **CONDITIONS[cond])
easer = PressEaser(EaseConfig())
rows = []
def act(obs, info):
    u = env.unwrapped
    if u.us_image.any():
        t = u._matcher().template
        dx, corr = lateral_offset(u.us_image, t)
        bdx, bcorr = lateral_offset_band(u.us_image, t, band_rows(t))
        off = (np.asarray(info["probe_position"]) - np.asarray(info["target_position"]))[:2] * 1e3
        rows.append([*off, dx, corr, info["us_similarity"], bdx, bcorr])
    return easer(policy.act(obs, info), info)
for i in range(n):
    run_episode(env, act, seed0 + i)
r = np.array(rows)
np.save(out, r)
for name, col in (("whole image", 2), ("the template's depth band", 5)):
    print(name)
    err = r[:, col] - r[:, 0]
    for lo, hi in ((0, 2), (2, 4), (4, 6), (6, 10), (10, 30)):
        m = (np.abs(r[:, 1]) >= lo) & (np.abs(r[:, 1]) < hi)
        for c in (0.0, 0.5, 0.6):
            k = m & (r[:, col + 1] >= c)
            if k.sum():
                print(f"  |dy| {lo}-{hi} mm corr>={c}: n={k.sum()} of {m.sum()}, reading error median {np.median(np.abs(err[k])):.2f} mm, "
                      f"p90 {np.percentile(np.abs(err[k]), 90):.2f}; |dx| median {np.median(np.abs(r[k, 0])):.2f}")
