#!/bin/bash
# weak.sh SETTINGS DIR SCRIPT (sessions 30-31): SCRIPT (pair.sh's) with SETTINGS on the three weakest cells' 180 tuning
# episodes (seeds 9000-9059, blocks of 30 through pair.sh), written to DIR/episodes, then DIR/summary.txt
# (results/rate_s26/tuning/summary.py); DIR and SCRIPT relative to the repository root.
set -e
cd "$(dirname "$0")/../../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
here=results/track_s23/tuning
for cell in "phantom3 interference-moved" "phantom2 interference-moved" "phantom2 moved"; do
    for s in 9000 9030; do
        bash "$here/pair.sh" "$1" $cell $s "$2/episodes" "$3"
    done
done
python results/rate_s26/tuning/summary.py "$2" > "$2/summary.txt"
