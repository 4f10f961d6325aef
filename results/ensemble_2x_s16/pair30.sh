#!/bin/bash
# Session 16 (finished in session 17): a 30-round warm start with seed 1 on the 2x SR model
# (common.sh's general_2x: runs/general_2x_s1_r30) and the ensemble of it with the seed-0 one
# (results/dagger30_s16/run.sh: runs/general_2x_r30), then its Table I (ours, 30 trials per cell)
# on seeds 5000-5029 and 6000-6029 into results/ensemble_2x_s16/pair30/seed*/.
# Re-run to go on: a stopped warm start resumes at its next round.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
general_2x runs/general_2x_s1_r30 1 30 results/ensemble_2x_s16/pair30/bc_seed1_r30.json
E=runs/ensemble_2x_r30
ensemble_2x $E runs/general_2x_r30 runs/general_2x_s1_r30  # the first from results/dagger30_s16/run.sh
table1 $E results/ensemble_2x_s16/pair30 e2x30
echo "pair30.sh done $(date)"
