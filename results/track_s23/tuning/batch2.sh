#!/bin/bash
# Session 23, batch 2: the three prototypes that batch 1 left at or above the base, and the base, on the other moving cells
# that miss 90% (phantom 2 interference-moved, the dome moved and interference-moved), tuning seeds 9000-9059.
cd "$(dirname "$0")/../../.."
for c in "phantom2 interference-moved" "phantom3 interference-moved" "phantom3 moved"; do
  for m in '{"kind": "none"}' '{"kind": "int", "ki": 1.0, "tau": 1.0}' '{"kind": "gain", "g": 1.5}' '{"kind": "ff", "k": 250}'; do
    for s in 9000 9030; do results/track_s23/tuning/pair.sh "$m" $c $s runs/track_s23; done
  done
done
