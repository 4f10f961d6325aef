#!/bin/bash
# Session 23: the best Table I configuration so far (the shipped ensemble with session 19's gated sweep and session 22's
# eased press, results/ease_s22/swept) with the target centred along the probe's array by the US image
# (--us-centre, sonobot.agents.centre, its defaults: 3 N per mm of the reading, match >= 0.5; chosen on the tuning seeds
# 9000-9059, tuning/), Table I (ours, 30 trials per cell) on seeds 5000, 6000, 7000 and 8000, the sets ease_s22 ran.
# The reading is version 2 (the profiles matched over the columns coupled in both images). A first run of this script
# with version 1 was stopped after 10 of its 64 cells (phantom 1's and phantom 2's static cells of seeds 5000 and 6000,
# none of the moving cells the rule reads) when version 1's reading on the dome's slope was found to follow the edge of
# contact; its cells were moved out of the cache (runs/track_s23/v1_stopped) and are not reported.
#
# Rule, set before the run: the centring joins the best configuration if, over the four seed sets, it leads it on the
# moving cells (moved and interference-moved, 960 episodes) by at least two standard errors of the difference and is
# behind it on the whole table on no seed set. Then: python results/track_s23/compare.py > results/track_s23/compare.md
#
# Usage: results/track_s23/run.sh SEED... (two calls side by side: 5000 7000, and 6000 8000)
set -e
cd "$(dirname "$0")/../.."
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
for seed in "$@"; do
  sonobot experiment robustness --trials 30 --seed "$seed" --policy runs/ensemble3_sweep_still --methods ours --ease-press --us-centre \
    --out-dir "results/track_s23/seed$seed" --cache-dir runs/robustness_ease
done
