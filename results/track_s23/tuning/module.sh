#!/bin/bash
# module.sh VERSION : the module (sonobot.agents.centre, --us-centre, its defaults) on the best configuration through
# `sonobot experiment robustness`, on the moving cells of phantom 2 and the dome and their static cells, tuning seeds
# 9000-9059 (two processes of 30 seeds); VERSION names the reading the code at hand has (v1, v2) and its output folders.
cd "$(dirname "$0")/../../.."
for s in 9000 9030; do
  sonobot experiment robustness --trials 30 --seed $s --policy runs/ensemble3_sweep_still --methods ours --ease-press --us-centre \
    --phantoms phantom2 phantom3 --conditions moved interference-moved static --out-dir "runs/track_s23/robustness_$1_$s" \
    --cache-dir "runs/track_s23/robustness_track_$1" > "runs/track_s23/robustness_$1_$s.log" 2>&1 &
done
wait
