#!/bin/bash
# Session 34: Table I (ours, 30 trials per cell, all 16 cells, motion v2) on seeds 5000-8000 for "gated": the best
# configuration by the rules since session 33 ("across": results/across_s32 on these seeds) without the eased press and
# with its gain across the array gated by the contact's tilt (AcrossConfig.max_tilt_deg 8, session 33), so that the gain
# acts on phantom 2's flat top and not on the dome's flank. Tuning (seeds 9000-9059, results/ease_s33/tuning/summary.txt):
# 170 of the weakest cells' 180 episodes against 167 for "across" (results/across_s32/tuning).
#
# Rule, set before the run (sessions 23-24's): "gated" becomes the best configuration by the rules if, over the four
# seed sets 5000-8000, it leads "across" on the moving cells (960 episodes) by at least two standard errors of the
# difference and is behind it on the whole table on no seed set.
# Then: python results/gated_s34/compare.py > results/gated_s34/compare.md
#
# Usage: results/gated_s34/run.sh SEED... (two calls side by side): results/fresh_s33/run.sh gated, written here
exec env OUT=results/gated_s34 "$(dirname "$0")/../fresh_s33/run.sh" gated "$@"
