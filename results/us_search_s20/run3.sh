#!/bin/bash
# Session 20, third version of the search: it holds the normal command the policy settled with
# (SearchConfig.hold_press; tuning/README.md, seeds 9000-9099). Fresh seeds 7000-7049 and
# 8000-8049 first, then the seeds of runs 1 and 2 again (3000-6000) for paired comparisons.
# It ran with the defaults of then; grow_slower and keep_along (session 21) are off here, as they were then.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
for pair in "7000 8000" "5000 6000" "3000 4000"; do
    for seed in $pair; do
        [ -f results/us_search_s20/v3_seed$seed/spine.json ] && continue
        sonobot experiment spine --episodes 50 --seed $seed --us-search --us-search-settings '{"grow_slower": false, "keep_along": 0}' --out-dir results/us_search_s20/v3_seed$seed > runs/us_search_v3_$seed.log 2>&1 &
    done
    wait
done
