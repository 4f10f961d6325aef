"""F2D against D2F with the spread over training seeds, from run.sh's outputs: the command's ten bins of its budget
(results/f2d_vs_d2f_s26/f2d_vs_d2f.json, each seed's curve in `reward_curve_per_seed`), and 10k-step bins, the width
of the 3-seed 100k study of sessions 3-7 (results/f2d_vs_d2f.json) and of session 20's first bin, from each run's
episodes (results/f2d_vs_d2f_s26/runs/<arm>__s<seed>/curves.csv, copied from runs/f2d_vs_d2f_s26). Run from the
repository root: python results/f2d_vs_d2f_s26/bins.py > results/f2d_vs_d2f_s26/bins.md, or with the OUT folder of
`run.sh STEPS SEEDS OUT` (session 29), whose json it reads and whose first SEEDS seeds' runs it takes:
python results/f2d_vs_d2f_s26/bins.py results/f2d_vs_d2f_s26/seeds5 > results/f2d_vs_d2f_s26/seeds5/bins.md"""

import json
import sys
from pathlib import Path

import numpy as np

from sonobot.experiments.learning import learning_curve

HERE = Path("results/f2d_vs_d2f_s26")
ARMS = ("f2d", "d2f")


def bin_labels(edges: list[float]) -> list[str]:
    """"a-b" in k steps for each bin between `edges`."""
    return [f"{a / 1e3:g}-{b / 1e3:g}" for a, b in zip(edges[:-1], edges[1:])]


def table(curves: dict[str, np.ndarray], labels: list[str], old: list[str], what: str = "bin",
          arms: tuple[tuple[str, str], tuple[str, str]] = (("f2d", "F2D"), ("d2f", "D2F"))) -> None:
    """One row per column of the (seeds x columns) curves, labelled `labels` under "`what` (k steps)": each arm's mean
    and standard error over seeds, and the difference, for the two `arms` (key in `curves`, name in the header; also
    the tables of results/f2d_budget_s30/budget.py and results/p2_scratch_s31/bins.py)."""
    (a, na), (b, nb) = arms
    print(f"| {what} (k steps) | {na} mean ± SE | {nb} mean ± SE | {na} − {nb} ± SE | in SE | {na} seeds above the {nb} mean |"
          + (" 3-seed study (sessions 3-7), F2D / D2F |" if old else ""))
    print("|---|---|---|---|---|---|" + ("---|" if old else ""))
    f, d = curves[a], curves[b]
    for b, label in enumerate(labels):
        fb, db = f[:, b], d[:, b]
        sf, sd = fb.std(ddof=1) / np.sqrt(fb.size), db.std(ddof=1) / np.sqrt(db.size)
        diff, se = fb.mean() - db.mean(), float(np.hypot(sf, sd))
        print(f"| {label} | {fb.mean():.1f} ± {sf:.1f} | {db.mean():.1f} ± {sd:.1f} | "
              f"{diff:+.1f} ± {se:.1f} | {diff / se:+.1f} | {int((fb > db.mean()).sum())} of {fb.size} |"
              + (f" {old[b]} |" if old else ""))


def segment_end(run: Path, steps: int) -> float:
    """The timestep at which the run's training stopped for a budget of `steps`: the first segment end in its
    wall_time.csv at or past it (a run taken on to a larger budget has more episodes than the study at `steps` saw)."""
    ends = [float(line.split(",")[0]) for line in (run / "wall_time.csv").read_text().split()]
    return min((e for e in ends if e >= steps), default=np.inf)


def main() -> None:
    new = json.loads((Path(sys.argv[1]) if len(sys.argv) > 1 else HERE).joinpath("f2d_vs_d2f.json").read_text())
    old = json.loads(Path("results/f2d_vs_d2f.json").read_text())
    steps, centres = new["study"]["steps"], new["budget_steps"]
    width = 2 * centres[0]
    print(f"F2D against D2F, {new['study']['seeds']} training seeds per arm, {steps} steps; "
          f"`f2d_higher_reward_at_every_budget`: {new['f2d_higher_reward_at_every_budget']}\n")
    print(f"The command's bins ({width / 1e3:g}k steps, `reward_curve_per_seed`):\n")
    table({a: np.array(new[a]["reward_curve_per_seed"], float) for a in ARMS}, bin_labels([width * i for i in range(len(centres) + 1)]), [])
    edges = [float(e) for e in range(0, steps + 1, 10_000)]
    seed = lambda run: int(run.name.split("__s")[1])  # noqa: E731
    runs = {a: sorted((r for r in HERE.glob(f"runs/{a}__s*") if seed(r) < new["study"]["seeds"]), key=seed) for a in ARMS}
    print("\n10k-step bins (each run's curves.csv):\n")
    table({a: np.array([learning_curve(r, np.array(edges), segment_end(r, steps))["episode_reward"] for r in runs[a]])
           for a in ARMS}, bin_labels(edges),
          [f"{old['f2d']['reward_curve_mean'][b]:.1f} / {old['d2f']['reward_curve_mean'][b]:.1f}" for b in range(len(edges) - 1)])
    print("\nSuccess (evaluation episodes per seed):", ", ".join(
        f"{a} {' / '.join(f'{100 * v:.0f}%' for v in new[a]['success_rate_per_seed'])}" for a in ARMS))
    print("Safety stops in the evaluation episodes:", ", ".join(f"{a} {new[a]['safety_violations']}" for a in ARMS))
    print("Train wall time per run (s):", ", ".join(f"{a} {' / '.join(f'{v:.0f}' for v in new[a]['train_wall_s'])}" for a in ARMS))


if __name__ == "__main__":
    main()
