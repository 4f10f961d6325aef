#!/bin/bash
# Session 19, after run.sh: the sweep gated on stillness. run.sh's sweep lifted the static
# phantoms' cells (94.3 -> 98.3% over its three seed sets) but cost the moving ones (91.8 ->
# 89.7%), and a probe that follows a drifting phantom moves faster than one held on a still
# phantom (tuning_still/: 2 s windowed probe speed, and the gated sweep on seeds 9000-9059). So
# here the same sweep (3 N, 8 s) acts only while the probe has moved less than 5 mm/s over the
# last 2 s (runs/ensemble3_sweep_still), Table I (ours, 30 trials per cell) on seeds 5000, 6000
# and 7000 (those of run.sh) and on a fresh set, 8000-8029, into results/sweep_s19/still/seed<seed>/;
# the plain ensemble on 8000 into results/sweep_s19/plain/seed8000/ (on the other three:
# results/ensemble3_s17/). Set before these runs, as the gate was designed after run.sh's results
# on seeds 5000-7000 were seen: the gated sweep ships in --policy ensemble if, over all four seed
# sets (1920 episodes each), it leads the plain ensemble by at least two standard errors of the
# difference and is behind it on none of the four (compare_still.py prints both).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble runs/ensemble3_2x_r30 --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
SEEDS="8000 5000 6000 7000" table1 runs/ensemble3_sweep_still results/sweep_s19/still still
SEEDS=8000 table1 runs/ensemble3_2x_r30 results/sweep_s19/plain e3x30
echo "sweep_s19 run_still.sh done $(date)"
