#!/bin/bash
# Session 21, fourth version of the search: the grown scan across the array turns slower by its
# growth (SearchConfig.grow_slower; tuning/README.md, seeds 9000-9099 only). Fresh seeds
# 10000-10049 and 11000-11049 first, then the seeds of version 3 (3000-8000) for paired comparisons.
# It ran with the defaults of then; keep_along (version 5) is off here, as it was then.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
mkdir -p runs
for pair in "10000 11000" "3000 4000" "5000 6000" "7000 8000"; do
    for seed in $pair; do
        [ -f results/us_search_s21/v4_seed$seed/spine.json ] && continue
        sonobot experiment spine --episodes 50 --seed $seed --us-search --us-search-settings '{"keep_along": 0}' --out-dir results/us_search_s21/v4_seed$seed > runs/us_search_v4_$seed.log 2>&1 &
    done
    wait
done
