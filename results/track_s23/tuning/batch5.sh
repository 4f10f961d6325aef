#!/bin/bash
# Session 23, batch 5: centre with min match 0.6 where 0.5 lost (the dome moved) and gained (phantom 2 moved), and
# centre k 0.2 / cmin 0.5 against the base on the static cells of phantom 2 and the dome and on phantom 1 and the spine moved.
cd "$(dirname "$0")/../../.."
c6='{"kind": "centre", "k": 0.2, "cmin": 0.6}'; c5='{"kind": "centre", "k": 0.2, "cmin": 0.5}'; none='{"kind": "none"}'
for s in 9000 9030; do results/track_s23/tuning/pair.sh "$c6" phantom3 moved $s runs/track_s23; done
for s in 9000 9030; do results/track_s23/tuning/pair.sh "$c6" phantom2 moved $s runs/track_s23; done
for p in phantom2 phantom3; do for m in "$none" "$c5"; do
  for s in 9000 9030; do results/track_s23/tuning/pair.sh "$m" $p static $s runs/track_s23; done
done; done
for p in phantom1 spine; do for m in "$none" "$c5"; do results/track_s23/tuning/pair.sh "$m" $p moved 9000 runs/track_s23; done; done
