#!/bin/bash
# Session 17 (to finish in session 18): a third 30-round warm start on the SR model trained on
# twice the episodes, seed 2 (common.sh's general_2x: runs/general_2x_s2_r30), and the ensemble
# of the three 30-round warm starts, seeds 0, 1 and 2 (results/dagger30_s16/run.sh:
# runs/general_2x_r30; results/ensemble_2x_s16/pair30.sh: runs/general_2x_s1_r30), then its
# Table I (ours, 30 trials per cell) on seeds 5000-5029 and 6000-6029 into
# results/ensemble3_s17/seed*/. It asks whether the pair of 30-round policies (pooled 93.4%)
# gains from a third member of the same kind, where adding the two 20-round ones did not.
# Re-run to go on: a stopped warm start resumes at its next round.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
general_2x runs/general_2x_s2_r30 2 30 results/ensemble3_s17/bc_seed2_r30.json
E=runs/ensemble3_2x_r30
ensemble_2x $E runs/general_2x_r30 runs/general_2x_s1_r30 runs/general_2x_s2_r30
table1 $E results/ensemble3_s17 e3x30
echo "ensemble3_s17 run.sh done $(date)"
