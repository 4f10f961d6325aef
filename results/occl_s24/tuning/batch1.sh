#!/bin/bash
# Batch 1: the bound of holding while occluded (privileged flag), phantom 2 interference-moved, seeds 9000-9059.
cd "$(dirname "$0")/../../.."
d=runs/occl_s24
for s in 9000 9030; do
  for m in '{"kind": "none"}' '{"kind": "hold", "air": false, "press": 0.5}' '{"kind": "hold", "air": true, "press": 0.5}'; do
    results/track_s23/tuning/pair.sh "$m" phantom2 interference-moved $s $d results/occl_s24/tuning/hold.py
  done
done
