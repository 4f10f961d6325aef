#!/bin/bash
# Session 32: Table I (ours, 30 trials per cell, all 16 cells) of the centred configuration (session 23's best
# measured: runs/ensemble3_sweep_still, --ease-press --us-centre) with the desired force in the surface's frame
# (--force-frame surface, sonobot.control.surface), on the seed sets of results/motion_s24 (motion v2).
#
# Rule, set before the run: the surface frame joins the best configuration if, over the four seed sets 5000-8000, it
# leads the centred configuration in the world frame (results/motion_s24/centred) on the whole table (1,920 episodes)
# by at least two standard errors of the difference and is behind it on the whole table on no seed set.
# Then: python results/surface_s32/compare.py > results/surface_s32/compare.md
#
# Usage: results/surface_s32/run.sh SEED... (two calls side by side). From the environment: EXTRA, more options of ours
# (results/across_s32/run.sh sets --across-gain), and OUT, the folder of the seedSEED/ outputs (default results/surface_s32).
set -e
source "$(dirname "$0")/../swept_ensemble.sh"
for seed in "$@"; do
  sonobot experiment robustness --trials 30 --seed "$seed" --policy runs/ensemble3_sweep_still --methods ours \
    --ease-press --us-centre --force-frame surface ${EXTRA:-} --out-dir "${OUT:-results/surface_s32}/seed$seed" \
    --cache-dir runs/robustness_surface
done
