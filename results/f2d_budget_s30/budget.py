"""Session 30: the table of the reward each F2D and D2F run's policy has reached at every checkpoint budget.

The experiment's training curves (and results/f2d_vs_d2f_s26/bins.py) average the training episodes that end in a bin
of steps: the stochastic policy while it learns, in the first bin mostly the untrained one. ``--budget-episodes N``
evaluates instead each run's checkpoint at every checkpoint budget, deterministically, in the run's own training env
(phantom 1, stiffness drawn from 1-6 N/mm per episode, unknown to the agent), on the same N episodes for every run
(reset seeds 1000 ..), the episode reward summed to the time limit or a safety stop. This prints, per budget, the mean
over seeds of each seed's mean episode reward, ± the standard error over seeds:

    python results/f2d_budget_s30/budget.py OUT     (OUT: the folder of the command's f2d_vs_d2f.json)
"""

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "f2d_vs_d2f_s26"))
from bins import table  # noqa: E402


def main(out: Path) -> None:
    summary = json.loads((out / "f2d_vs_d2f.json").read_text())
    per_seed = {arm: np.array(summary[arm]["checkpoint_reward_per_seed"], float) for arm in ("f2d", "d2f")}
    seeds = per_seed["f2d"].shape[0]
    print(f"The policy each run has reached at every budget: its checkpoint, deterministic, {summary['checkpoint_episodes']} "
          f"episodes (reset seeds {summary['study']['eval_seed']} ..), {seeds} training seeds per arm; "
          f"`f2d_higher_checkpoint_reward_at_every_budget`: {summary['f2d_higher_checkpoint_reward_at_every_budget']}\n")
    table(per_seed, [f"{step / 1000:g}" for step in summary["checkpoint_steps"]], [], what="budget")
    print("\nPer seed (0 ..), F2D // D2F:\n")
    for k, step in enumerate(summary["checkpoint_steps"]):
        print(f"- {step / 1000:g}k: " + " / ".join(f"{v:.1f}" for v in per_seed["f2d"][:, k]) + " // "
              + " / ".join(f"{v:.1f}" for v in per_seed["d2f"][:, k]))


if __name__ == "__main__":
    main(Path(sys.argv[1]))
