#!/bin/bash
# Session 19: the shipped ensemble (the three 30-round warm starts, runs/ensemble3_2x_r30) with a
# sweep (sonobot.agents.sweep: 3 N of lateral force turning once per 8 s, added while the probe
# touches), Table I (ours, 30 trials per cell) on seeds 5000-5029, 6000-6029 and 7000-7029 into
# results/sweep_s19/seed<seed>/, against the same ensemble without the sweep
# (results/ensemble3_s17/seed<seed>/, the same seeds). The 3 N and 8 s were chosen on the tuning
# seeds 9000-9059 (tuning/: the scratch scripts and their output; one look at seeds 5000 too, on the
# static dome, before the tuning moved to 9000), never on the two other sets.
# Set before these runs: the sweep ships in --policy ensemble if, over all three seed sets (1440
# episodes each), the swept ensemble leads the plain one by at least two standard errors of the
# difference and is behind it on none of the three sets (compare.py prints both).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
[ -e runs/ensemble3_sweep/ensemble.json ] || sonobot ensemble runs/ensemble3_2x_r30 --out runs/ensemble3_sweep --sweep-force 3 --sweep-period 8
SEEDS="5000 6000 7000" table1 runs/ensemble3_sweep results/sweep_s19 sweep
echo "sweep_s19 run.sh done $(date)"
