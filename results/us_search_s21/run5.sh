#!/bin/bash
# Session 21, fifth version of the search: the scan along the array keeps its size until a
# view reaches the similarity goal (SearchConfig.keep_along; tuning/README.md, seeds
# 9000-9299 only). Fresh seeds 12000-12049 and 13000-13049 first, then the seeds of version 4
# (3000-8000, 10000, 11000) for paired comparisons.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
mkdir -p runs
for pair in "12000 13000" "3000 4000" "5000 6000" "7000 8000" "10000 11000"; do
    for seed in $pair; do
        [ -f results/us_search_s21/v5_seed$seed/spine.json ] && continue
        sonobot experiment spine --episodes 50 --seed $seed --us-search --out-dir results/us_search_s21/v5_seed$seed > runs/us_search_v5_$seed.log 2>&1 &
    done
    wait
done
