#!/bin/bash
# Session 17: the ensemble of all four warm starts on the SR model trained on twice the episodes
# (runs/sr_2x): seeds 0 and 1, each with 20 and with 30 DAgger rounds (results/data2x_s15/policy.sh:
# runs/general_2x; results/ensemble_2x_s16/run.sh: runs/general_2x_s1; results/dagger30_s16/run.sh:
# runs/general_2x_r30; results/ensemble_2x_s16/pair30.sh: runs/general_2x_s1_r30), acting with the
# mean of their four actions (sonobot ensemble), then its Table I (ours, 30 trials per cell) on
# seeds 5000-5029 and 6000-6029 (common.sh) into results/ensemble4_s17/seed*/.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
E=runs/ensemble4_2x
ensemble_2x $E runs/general_2x runs/general_2x_s1 runs/general_2x_r30 runs/general_2x_s1_r30
table1 $E results/ensemble4_s17 e4
echo "ensemble4 run.sh done $(date)"
