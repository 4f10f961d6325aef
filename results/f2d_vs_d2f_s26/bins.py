"""F2D against D2F per 10k-step bin, with the spread over training seeds, from run.sh's
results/f2d_vs_d2f_s26/f2d_vs_d2f.json (each seed's curve, `reward_curve_per_seed`), beside the 3-seed study of
sessions 3-7 (results/f2d_vs_d2f.json). Run from the repository root:
python results/f2d_vs_d2f_s26/bins.py > results/f2d_vs_d2f_s26/bins.md"""

import json
from pathlib import Path

import numpy as np


def per_seed(study: dict, arm: str) -> np.ndarray:
    """(seeds, bins) mean episode rewards of one arm."""
    return np.array(study[arm]["reward_curve_per_seed"], dtype=float)


def main() -> None:
    new = json.loads(Path("results/f2d_vs_d2f_s26/f2d_vs_d2f.json").read_text())
    old = json.loads(Path("results/f2d_vs_d2f.json").read_text())
    f, d = per_seed(new, "f2d"), per_seed(new, "d2f")
    print(f"F2D against D2F, {f.shape[0]} / {d.shape[0]} training seeds, budget {new['budget_steps']} steps; "
          f"`f2d_higher_reward_at_every_budget`: {new['f2d_higher_reward_at_every_budget']}\n")
    print("| bin (k steps) | F2D mean ± SE | D2F mean ± SE | F2D − D2F ± SE | in SE | F2D seeds above the D2F mean | 3-seed study (sessions 3-7), F2D / D2F |")
    print("|---|---|---|---|---|---|---|")
    for b in range(min(f.shape[1], d.shape[1])):
        fb, db = f[:, b], d[:, b]
        sf, sd = fb.std(ddof=1) / np.sqrt(fb.size), db.std(ddof=1) / np.sqrt(db.size)
        diff, se = fb.mean() - db.mean(), float(np.hypot(sf, sd))
        was = f"{old['f2d']['reward_curve_mean'][b]:.1f} / {old['d2f']['reward_curve_mean'][b]:.1f}" if b < len(old["f2d"]["reward_curve_mean"]) else "—"
        print(f"| {10 * b}-{10 * (b + 1)} | {fb.mean():.1f} ± {sf:.1f} | {db.mean():.1f} ± {sd:.1f} | {diff:+.1f} ± {se:.1f} | "
              f"{diff / se:+.1f} | {int((fb > db.mean()).sum())} of {fb.size} | {was} |")
    print("\nSuccess (evaluation episodes per seed):", ", ".join(
        f"{arm} {' / '.join(f'{100 * v:.0f}%' for v in new[arm]['success_rate_per_seed'])}" for arm in ("f2d", "d2f")))
    print("Train wall time per run (s):", ", ".join(f"{arm} {' / '.join(f'{v:.0f}' for v in new[arm]['train_wall_s'])}" for arm in ("f2d", "d2f")))


if __name__ == "__main__":
    main()
