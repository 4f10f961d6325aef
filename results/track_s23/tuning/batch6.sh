#!/bin/bash
# Session 23, batch 6: the module (sonobot.agents.centre with the edge of the shift range refused, defaults: 3 N/mm, match
# >= 0.5) through `sonobot experiment robustness`, on the moving cells of phantom 2 and the dome and the static dome,
# tuning seeds 9000-9059 (two processes of 30 seeds). The base of these seeds is batches 1-5's mode none.
cd "$(dirname "$0")/../../.."
for s in 9000 9030; do
  sonobot experiment robustness --trials 30 --seed $s --policy runs/ensemble3_sweep_still --methods ours --ease-press --us-centre \
    --phantoms phantom2 phantom3 --conditions moved interference-moved static --out-dir runs/track_s23/robustness_$s \
    --cache-dir runs/robustness_track > runs/track_s23/robustness_$s.log 2>&1 &
done
wait
