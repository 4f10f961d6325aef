#!/bin/bash
# Session 32: Table I (ours, 30 trials per cell, all 16 cells) of the centred configuration in the surface frame
# (results/surface_s32/run.sh) with the policy's command across the probe's array times 1.6 in contact (--across-gain,
# sonobot.agents.across; the gain chosen on the tuning seeds, results/across_s32/tuning/), on the seed sets of
# results/surface_s32 (motion v2).
#
# Rule, set before the run (sessions 23-24's): the gain across the array joins the best configuration if, over the four
# seed sets 5000-8000, it leads the centred configuration in the surface frame (results/surface_s32) on the moving cells
# (960 episodes) by at least two standard errors of the difference and is behind it on the whole table on no seed set.
# Then: python results/across_s32/compare.py > results/across_s32/compare.md
#
# Usage: results/across_s32/run.sh SEED... (two calls side by side): results/surface_s32/run.sh with --across-gain
exec env EXTRA=--across-gain OUT=results/across_s32 "$(dirname "$0")/../surface_s32/run.sh" "$@"
