#!/bin/bash
# Session 30: the glide (glide.py) on the three weakest cells' 180 tuning episodes (seeds 9000-9059), as the
# explorations of sessions 28-29: blocks of 30 through results/track_s23/tuning/pair.sh, then summary.py.
set -e
cd "$(dirname "$0")/../../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
settings="${1:-{\"above\": 0.7, \"after_s\": 0.5, \"release\": 0.4\}}"
for cell in "phantom3 interference-moved" "phantom2 interference-moved" "phantom2 moved"; do
    for s in 9000 9030; do
        bash results/track_s23/tuning/pair.sh "$settings" $cell $s results/glide_s30/tuning/episodes results/glide_s30/tuning/glide.py
    done
done
python results/rate_s26/tuning/summary.py results/glide_s30/tuning > results/glide_s30/tuning/summary.txt
