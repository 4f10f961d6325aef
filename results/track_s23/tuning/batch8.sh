#!/bin/bash
# Session 23, batch 8 (after the deciding run; exploration, not decided): across.py's search across the array on top of
# the centring, and the centring alone (null), on phantom 2's moving cells, seeds 9000-9059 (two processes of 15 per block).
cd "$(dirname "$0")/../../.."
for c in moved interference-moved; do for m in null '{}'; do for s in 9000 9030; do
  tag="$(echo "$m" | tr -dc 'a-z0-9{}' | tr '{}' 'ss')"
  python results/track_s23/tuning/across.py "$m" phantom2 $c $s 15 "runs/track_s23/across_${tag}_phantom2_${c}_$s.json" &
  python results/track_s23/tuning/across.py "$m" phantom2 $c $((s + 15)) 15 "runs/track_s23/across_${tag}_phantom2_${c}_$((s + 15)).json" &
  wait
done; done; done
