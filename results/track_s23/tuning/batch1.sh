#!/bin/bash
# Session 23, batch 1: the prototypes on phantom 2 moved, tuning seeds 9000-9059.
cd "$(dirname "$0")/../../.."
for m in '{"kind": "none"}' '{"kind": "gain", "g": 1.5}' '{"kind": "gain", "g": 2.0}' '{"kind": "int", "ki": 1.0, "tau": 1.0}' \
         '{"kind": "int", "ki": 2.0, "tau": 1.0}' '{"kind": "int", "ki": 1.0, "tau": 2.0}' '{"kind": "ff", "k": 250}'; do
  for s in 9000 9030; do results/track_s23/tuning/pair.sh "$m" phantom2 moved $s runs/track_s23; done
done
