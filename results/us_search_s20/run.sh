#!/bin/bash
# Session 20: the shipped phantom-1 policy (not retrained on the spine) alone and with the
# US-similarity search (sonobot.agents.search, defaults chosen on tuning seeds 9000-9019,
# tuning/), on the spine's committed seeds 3000-3049 and on a second set, 4000-4049.
# It ran at 96e9dac with the defaults of then; the settings below give that first version with
# the later code (checked: tuning/mod2.py and `sonobot evaluate --phantom spine --us-search
# --us-search-settings ... --seed 9000 --episodes 3` repeat its tuning episodes exactly;
# grow_slower and keep_along, added in session 21, are off as they were then).
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
V1='{"max_growth": 1, "hold_press": false, "grow_slower": false, "keep_along": 0}'
sonobot experiment spine --episodes 50 --seed 3000 --us-search --us-search-settings "$V1" --out-dir results/us_search_s20/seed3000 > runs/us_search_3000.log 2>&1 &
sonobot experiment spine --episodes 50 --seed 4000 --us-search --us-search-settings "$V1" --out-dir results/us_search_s20/seed4000 > runs/us_search_4000.log 2>&1 &
wait
