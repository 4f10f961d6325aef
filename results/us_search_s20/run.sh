#!/bin/bash
# Session 20: the shipped phantom-1 policy (not retrained on the spine) alone and with the
# US-similarity search (sonobot.agents.search, defaults chosen on tuning seeds 9000-9019,
# tuning/), on the spine's committed seeds 3000-3049 and on a second set, 4000-4049.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment spine --episodes 50 --seed 3000 --us-search --out-dir results/us_search_s20/seed3000 > runs/us_search_3000.log 2>&1 &
sonobot experiment spine --episodes 50 --seed 4000 --us-search --out-dir results/us_search_s20/seed4000 > runs/us_search_4000.log 2>&1 &
wait
