#!/bin/bash
# Session 16: a second, independent warm start on the SR model trained on twice the episodes
# (results/data2x_s15/policy.sh's, with seed 1: runs/general_2x_s1, 20 DAgger rounds), and the
# ensemble of it with the 30-round warm start (results/dagger30_s16/run.sh: runs/general_2x_r30;
# sonobot ensemble: the mean of their actions, both reading runs/sr_2x), then Table I (ours, 30
# trials per cell) of the ensemble on seeds 5000-5029 and 6000-6029 (common.sh).
# Re-run to go on: a stopped warm start resumes at its next round.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
general_2x runs/general_2x_s1 1 20 results/ensemble_2x_s16/bc_seed1.json
E=runs/ensemble_2x
ensemble_2x $E runs/general_2x_r30 runs/general_2x_s1  # the first from results/dagger30_s16/run.sh
table1 $E results/ensemble_2x_s16 e2x
echo "ensemble_2x run.sh done $(date)"
