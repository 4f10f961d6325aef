#!/bin/bash
# Session 20, second version of the search (the scan across the array grows while nothing is
# seen: SearchConfig.seen_similarity / grow_s / max_growth, chosen on tuning seeds 9000-9099,
# tuning/README.md). Fresh seeds 5000-5049 and 6000-6049, then the first version's seeds
# 3000-3049 and 4000-4049 again (their failures' median end, seen in run 1, suggested the change).
# It ran at c6b77b6; the settings below give that second version with the later code.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
for pair in "5000 6000" "3000 4000"; do
    for seed in $pair; do
        sonobot experiment spine --episodes 50 --seed $seed --us-search --us-search-settings '{"hold_press": false, "grow_slower": false, "keep_along": 0}' --out-dir results/us_search_s20/v2_seed$seed > runs/us_search_v2_$seed.log 2>&1 &
    done
    wait
done
