#!/bin/bash
# Session 31: the hopper (hop.py) on the three weakest cells' 180 tuning episodes (seeds 9000-9059), as the
# explorations of sessions 28-30: blocks of 30 through results/track_s23/tuning/pair.sh, then summary.py.
# run.sh [SETTINGS]: Hopper fields as JSON (default: its defaults). Run with '{"gate": 0.55}',
# '{"above": 0.9, "after_s": 1.0, "gate": 0.55}' and '{"above": 0.9, "after_s": 0.5, "gate": 0.5}'; then churn.py.
set -e
cd "$(dirname "$0")/../../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
settings="${1:-{\}}"
for cell in "phantom3 interference-moved" "phantom2 interference-moved" "phantom2 moved"; do
    for s in 9000 9030; do
        bash results/track_s23/tuning/pair.sh "$settings" $cell $s results/gate_s31/tuning/episodes results/gate_s31/tuning/hop.py
    done
done
python results/rate_s26/tuning/summary.py results/gate_s31/tuning > results/gate_s31/tuning/summary.txt
