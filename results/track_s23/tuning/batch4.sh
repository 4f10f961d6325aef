#!/bin/bash
# Session 23, batch 4: the base and centre k 0.2, cmin 0.5 (batch 3's best) on the other moving cells below 90%, seeds 9000-9059.
cd "$(dirname "$0")/../../.."
for c in "phantom2 interference-moved" "phantom3 interference-moved" "phantom3 moved"; do
  for m in '{"kind": "none"}' '{"kind": "centre", "k": 0.2, "cmin": 0.5}'; do
    for s in 9000 9030; do results/track_s23/tuning/pair.sh "$m" $c $s runs/track_s23; done
  done
done
