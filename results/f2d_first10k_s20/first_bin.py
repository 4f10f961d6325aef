"""Each training seed's mean episode reward over its first 10k PPO steps, F2D against D2F,
from the run directories of run.sh (runs/f2d_first10k/<arm>__s<seed>/curves.csv), and the
same for the 3-seed 100k study's first bin (results/f2d_vs_d2f.json) for comparison.
Run from the repository root: python results/f2d_first10k_s20/first_bin.py"""

import json
from pathlib import Path

import numpy as np

from sonobot.experiments.learning import learning_curve

ROOT = Path("runs/f2d_first10k")
BINS = np.array([0.0, 10_000.0])


def main() -> None:
    per_arm = {}
    for arm in ("f2d", "d2f"):
        runs = sorted(ROOT.glob(f"{arm}__s*"), key=lambda p: int(p.name.split("__s")[1]))
        per_arm[arm] = np.array([learning_curve(r, BINS)["episode_reward"][0] for r in runs])
    print("| arm | seeds | mean episode reward, steps 0-10k, per seed | mean | std | standard error |")
    print("|---|---|---|---|---|---|")
    for arm, v in per_arm.items():
        print(f"| {arm} | {v.size} | {' / '.join(f'{x:.1f}' for x in v)} | {v.mean():.1f} | {v.std():.1f} | {v.std(ddof=1) / np.sqrt(v.size):.1f} |")
    f, d = per_arm["f2d"], per_arm["d2f"]
    se = np.sqrt(f.var(ddof=1) / f.size + d.var(ddof=1) / d.size)
    print(f"\nF2D minus D2F: {f.mean() - d.mean():+.1f} reward points, standard error {se:.1f} ({(f.mean() - d.mean()) / se:+.1f} SE)")
    old = json.loads(Path("results/f2d_vs_d2f.json").read_text())
    print(f"the 100k study's first bin (3 seeds): F2D {old['f2d']['reward_curve_mean'][0]}, D2F {old['d2f']['reward_curve_mean'][0]}")


if __name__ == "__main__":
    main()
