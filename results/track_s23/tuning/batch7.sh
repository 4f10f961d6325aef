#!/bin/bash
# Session 23, batch 7: the module's version 2 (the profiles matched over the columns coupled in both: on the dome's slope
# the edge of contact no longer drives the reading), defaults as batch 6, on the moving cells of phantom 2 and the dome
# and the static dome, tuning seeds 9000-9059 (two processes of 30 seeds).
cd "$(dirname "$0")/../../.."
for s in 9000 9030; do
  sonobot experiment robustness --trials 30 --seed $s --policy runs/ensemble3_sweep_still --methods ours --ease-press --us-centre \
    --phantoms phantom2 phantom3 --conditions moved interference-moved static --out-dir runs/track_s23/robustness_v2_$s \
    --cache-dir runs/robustness_track > runs/track_s23/robustness_v2_$s.log 2>&1 &
done
wait
