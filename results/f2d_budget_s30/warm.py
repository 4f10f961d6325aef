"""Fill the checkpoint-reward caches of runs/f2d_vs_d2f_s26 ahead of run.sh, in as many processes as there are cores:

    python results/f2d_budget_s30/warm.py BUDGETS [RUNS]     e.g. warm.py 35000,40000 f2d__s0,d2f__s0

(BUDGETS comma-separated steps; RUNS comma-separated run names, default all sixteen). It evaluates each checkpoint as
the experiment command's --budget-episodes 10 does (the same function, `sonobot.experiments.learning.checkpoint_reward`,
10 episodes from seed 1000) and skips checkpoints that are not there yet or already cached.
"""

import sys
from pathlib import Path

from sonobot.experiments.learning import checkpoint_at, checkpoint_reward

ROOT = Path("runs/f2d_vs_d2f_s26")
budgets = [int(b) for b in sys.argv[1].split(",")]
runs = sys.argv[2].split(",") if len(sys.argv) > 2 else [f"{a}__s{s}" for a in ("f2d", "d2f") for s in range(8)]
for budget in budgets:
    for run in runs:
        ckpt = checkpoint_at(ROOT / run, budget, 5000)
        if ckpt is not None:
            print(run, budget, round(checkpoint_reward(ckpt, 10, 1000), 2), flush=True)
