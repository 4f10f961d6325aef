#!/bin/bash
# Session 23, batch 3: the lesion centred along the array from the US image (kind centre), phantom 2 moved, seeds 9000-9059.
cd "$(dirname "$0")/../../.."
results/track_s23/tuning/pair.sh '{"kind": "centre", "k": 0.1, "cmin": 0.5}' phantom2 moved 9030 runs/track_s23
for m in '{"kind": "centre", "k": 0.2, "cmin": 0.5}' '{"kind": "centre", "k": 0.3, "cmin": 0.5}' '{"kind": "centre", "k": 0.2, "cmin": 0.4}'; do
  for s in 9000 9030; do results/track_s23/tuning/pair.sh "$m" phantom2 moved $s runs/track_s23; done
done
