#!/bin/bash
# Session 33: Table I (ours, 30 trials per cell, all 16 cells, motion v2) on two seed sets no configuration has been run
# on, 11000 and 12000, for
#   eased   - the best configuration by the rules (session 22's: runs/ensemble3_sweep_still, --ease-press; its Table I
#             on seeds 5000-8000 is results/motion_s24/eased, 95.2%);
#   across  - the best measured (session 32's, results/across_s32, 98.3% on seeds 5000-8000): with the centring by the US
#             image, the surface frame and the gain across the array (--us-centre --force-frame surface --across-gain);
#   surface - the same without the gain (results/surface_s32, 97.3%).
# Sessions 23-32 each tested one step of that stack against the step before it, and each missed its rule by a little;
# this run tests the stack as a whole on fresh seeds.
#
# Rule, set before the run: "across" becomes the best configuration by the rules if, over the two seed sets, it leads
# "eased" on the whole table (960 episodes each) by at least two standard errors of the difference and is behind it
# on the whole table on neither seed set. "surface" is run for what the gain does on these seeds, under no rule.
# Then: python results/fresh_s33/compare.py > results/fresh_s33/compare.md
# Session 34 added the depth-camera baseline (CONFIG baseline, all 16 cells) on the same seeds, for Table I's
# comparison of the best configuration by the rules with it: python results/fresh_s33/table1.py.
#
# Session 34 also added CONFIG gated (the surface frame and the centring with the gain across the array gated by the
# contact's tilt, max_tilt_deg 8, and without the eased press; results/gated_s34/run.sh) and OUT, the folder of the
# CONFIG/seedSEED outputs (default results/fresh_s33).
#
# Usage: results/fresh_s33/run.sh CONFIG SEED... (two calls side by side)
set -e
source "$(dirname "$0")/../swept_ensemble.sh"
config="$1"; shift
ours=(--policy runs/ensemble3_sweep_still --methods ours --ease-press)
case "$config" in
  eased) opts=("${ours[@]}") ;;
  surface) opts=("${ours[@]}" --us-centre --force-frame surface) ;;
  across) opts=("${ours[@]}" --us-centre --force-frame surface --across-gain) ;;
  gated) opts=(--policy runs/ensemble3_sweep_still --methods ours --us-centre --force-frame surface --across-gain
               --across-settings '{"max_tilt_deg": 8}') ;;
  baseline) opts=(--methods baseline) ;;
  *) echo "unknown CONFIG $config (eased | surface | across | gated | baseline)" >&2; exit 2 ;;
esac
for seed in "$@"; do
  sonobot experiment robustness --trials 30 --seed "$seed" "${opts[@]}" --out-dir "${OUT:-results/fresh_s33}/$config/seed$seed" \
    --cache-dir "runs/robustness_fresh_$config"
done
