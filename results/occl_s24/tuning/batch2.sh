#!/bin/bash
# Batch 2: dead reckoning while occluded (privileged flag), phantom 2 interference-moved, seeds 9000-9059.
cd "$(dirname "$0")/../../.."
d=runs/occl_s24
for s in 9000 9030; do
  results/track_s23/tuning/pair.sh '{"kind": "dead", "press": 0.5, "window": 0.5, "tau": 2.0}' phantom2 interference-moved $s $d results/occl_s24/tuning/hold.py
done
