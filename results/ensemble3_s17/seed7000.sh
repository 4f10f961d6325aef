#!/bin/bash
# Session 18: a third seed set, 7000-7029, for the ensemble of the three 30-round warm starts
# (run.sh: runs/ensemble3_2x_r30) and the shipped ensemble (`--policy ensemble`: session 12's when
# this ran, at commit a445c46; the three replaced it after), Table I (ours,
# 30 trials per cell) into results/ensemble3_s17/seed7000/ and results/ensemble3_s17/shipped/seed7000/.
# On seeds 5000-5029 and 6000-6029 the three lead the shipped ensemble by 0.6 and 3.8 points
# (pooled 2.2, 1.8 standard errors). Set before these runs: the three replace the shipped ensemble
# if, over all three seed sets (1440 episodes each), they lead it by at least two standard errors
# of the difference and are behind it on none of the three sets (compare7000.py prints both).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
SEEDS=7000 table1 runs/ensemble3_2x_r30 results/ensemble3_s17 e3x30
SEEDS=7000 table1 ensemble results/ensemble3_s17/shipped ship
echo "ensemble3_s17 seed7000.sh done $(date)"
