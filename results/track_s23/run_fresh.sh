#!/bin/bash
# Session 23, after run.sh: the fresh seed set 10000-10029 (session 22's, run by it without the centring:
# results/ease_s22/fresh/swept) with the centring added, Table I (ours, 30 trials per cell). A check out of sample of
# the four seed sets run.sh's rule was decided on; no rule. Then: python results/track_s23/compare_fresh.py > results/track_s23/compare_fresh.md
#
# Usage: results/track_s23/run_fresh.sh PHANTOM... (two calls side by side: phantom1 phantom2, and phantom3 spine; their
# cells go to the shared cache), then results/track_s23/run_fresh.sh all (the table of all four, from the cache)
set -e
cd "$(dirname "$0")/../.."
if [ "$1" = all ]; then phantoms=(phantom1 phantom2 phantom3 spine); out=results/track_s23/fresh/seed10000
else phantoms=("$@"); out="runs/track_s23/fresh_$1"; fi
sonobot experiment robustness --trials 30 --seed 10000 --policy runs/ensemble3_sweep_still --methods ours --ease-press --us-centre \
  --phantoms "${phantoms[@]}" --out-dir "$out" --cache-dir runs/robustness_ease
