#!/bin/bash
# Session 22, the deciding run of the eased press (sonobot.agents.ease, its defaults, chosen on
# the tuning seeds 9000-9119 of results/ease_s22/tuning/): Table I (ours, 30 trials per cell) of
# the shipped ensemble with --ease-press on seeds 5000, 6000, 7000 and 8000. The plain ensemble's
# cells on the same seeds are results/ensemble3_s17/seed{5000,6000,7000} and
# results/sweep_s19/plain/seed8000; seeds 5000's dome cells are run again plain, to check that the
# plain ensemble repeats at HEAD.
#
# Rule, set before the run: Table I is reported with --ease-press if, over the four seed sets,
# (1) on the dome (phantom 3, its four cells, 480 episodes) the easer leads by at least two
# standard errors of the difference, and (2) over the whole table (1,920 episodes) it is behind
# on no seed set. Then: python results/ease_s22/compare.py > results/ease_s22/compare.md
#
# Usage: results/ease_s22/run.sh SEED... (two calls side by side: 5000 7000, and 6000 8000)
set -e
cd "$(dirname "$0")/../.."
for seed in "$@"; do
  sonobot experiment robustness --trials 30 --seed "$seed" --policy ensemble --methods ours --ease-press \
    --out-dir "results/ease_s22/seed$seed" --cache-dir runs/robustness_ease
  if [ "$seed" = 5000 ]; then
    sonobot experiment robustness --trials 30 --seed 5000 --policy ensemble --methods ours --phantoms phantom3 \
      --out-dir results/ease_s22/plain_seed5000 --cache-dir runs/robustness_ease
  fi
done
