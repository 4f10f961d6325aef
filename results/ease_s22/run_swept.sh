#!/bin/bash
# Session 22, after run.sh met its rule: the eased press together with session 19's sweep gated on
# stillness (3 N turning once per 8 s while the probe moved under 5 mm/s over 2 s; on still
# phantoms it lifted every static cell to >= 90%, on moving ones it cost 1.1 points:
# docs/results.md, session 19). Neither setting was changed: Table I (ours, 30 trials per cell) of
# the shipped ensemble with that sweep and --ease-press on seeds 5000, 6000, 7000 and 8000, the
# sets that run.sh and session 19's run_still.sh ran.
#
# Rule, set before the run: Table I is reported with both if, over the four seed sets, they lead
# the eased press alone on the static cells (static and interference-static, 960 episodes) by at
# least two standard errors of the difference and are behind it on the whole table on no seed set.
# Then: python results/ease_s22/compare_swept.py > results/ease_s22/compare_swept.md
#
# Usage: results/ease_s22/run_swept.sh SEED... (two calls side by side: 5000 7000, and 6000 8000)
set -e
cd "$(dirname "$0")/../.."
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
for seed in "$@"; do
  sonobot experiment robustness --trials 30 --seed "$seed" --policy runs/ensemble3_sweep_still --methods ours --ease-press \
    --out-dir "results/ease_s22/swept/seed$seed" --cache-dir runs/robustness_ease
done
