#!/bin/bash
# Session 26's blocks: 30 trials each in two processes of 15 (../../track_s23/tuning/pair.sh), tuning seeds 9000-9059.
cd "$(dirname "$0")/../../.."
P=results/track_s23/tuning/pair.sh; R=results/rate_s26/tuning/rate.py; D=results/rate_s26/tuning/episodes
for mode in "$@"; do
  for c in moved interference-moved; do
    for s in 9000 9030; do bash $P "$mode" phantom2 $c $s $D $R; done
  done
done
