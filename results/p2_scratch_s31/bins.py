"""Pipeline p2 against ours, both trained by PPO from scratch with the options of the F2D arm of
results/f2d_vs_d2f_s26/run.sh (run.sh here): the mean episode reward per 10k-step bin of training episodes with its
standard error over seeds, and the share of training episodes that reached a coupled US image (learning_curve's `coupled`:
the force and US state that p2 adds are zero until then). p2's runs: runs/p2__s<seed>/ here (curves.csv
and wall_time.csv copied from runs/p2_scratch_s31); ours: results/f2d_vs_d2f_s26/runs/f2d__s<seed>/, the same first
seeds. Run from the repository root: python results/p2_scratch_s31/bins.py > results/p2_scratch_s31/bins.md"""

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "f2d_vs_d2f_s26"))
from bins import bin_labels, segment_end, table  # noqa: E402

from sonobot.experiments.learning import learning_curve  # noqa: E402

HERE = Path("results/p2_scratch_s31")
OURS = Path("results/f2d_vs_d2f_s26")


def main() -> None:
    res = json.loads((HERE / "pipelines.json").read_text())
    steps, seeds = res["study"]["steps"], res["study"]["seeds"]
    ours8 = json.loads((OURS / "seeds8" / "f2d_vs_d2f.json").read_text())
    runs = {"ours": [OURS / "runs" / f"f2d__s{s}" for s in range(seeds)], "p2": [HERE / "runs" / f"p2__s{s}" for s in range(seeds)]}
    edges = np.arange(0, steps + 1, 10_000, dtype=float)
    labels = bin_labels(list(edges))
    print(f"p2 against ours, PPO from scratch, {seeds} training seeds per pipeline (0-{seeds - 1}), {steps} steps\n")
    print("Mean episode reward of the training episodes per 10k-step bin:\n")
    curves = {a: [learning_curve(r, edges, segment_end(r, steps)) for r in rs] for a, rs in runs.items()}
    table({a: np.array([c["episode_reward"] for c in cs]) for a, cs in curves.items()}, labels, [], arms=(("ours", "ours"), ("p2", "p2")))
    print("\nShare of training episodes with a coupled US image, mean over seeds (each seed's):\n")
    shares = {a: np.array([c["coupled"] for c in cs]) for a, cs in curves.items()}
    print("| bin (k steps) | ours | p2 |\n|---|---|---|")
    for b, label in enumerate(labels):
        cells = [f"{100 * v[:, b].mean():.0f}% ({' / '.join(f'{100 * x:.0f}' for x in v[:, b])})" for v in (shares["ours"], shares["p2"])]
        print(f"| {label} | {cells[0]} | {cells[1]} |")
    ours_success = ours8["f2d"]["success_rate_per_seed"][:seeds]
    print(f"\nSuccess of the final policy ({res['study']['episodes']} evaluation episodes from seed {res['study']['eval_seed']} "
          f"per seed): ours {' / '.join(f'{100 * v:.0f}%' for v in ours_success)}, "
          f"p2 {' / '.join(f'{100 * v:.0f}%' for v in res['p2']['success_rate_per_seed'])}")
    print(f"Safety stops in p2's {seeds * res['study']['episodes']} evaluation episodes: {res['p2']['safety_violations']}")
    print(f"Train wall time per run (s): p2 {' / '.join(f'{v:.0f}' for v in res['p2']['train_wall_s'])}")


if __name__ == "__main__":
    main()
