#!/bin/bash
# batch.sh POLICY... : for each policy folder (results/motion2_s27/assemble.sh), session 23's best measured configuration
# (the centring by the US image and the eased press, ../../track_s23/tuning/centred.py) with that policy on the cells
# below 90% on some seed set (phantom 2 moved and interference-moved, the dome interference-moved), tuning seeds
# 9000-9059, in blocks of 15 (../../rate_s26/tuning/rate.py, two processes side by side) into episodes/.
# runs/ensemble3_sweep_still is the configuration as reported (its phantom 2 blocks repeat
# ../../rate_s26/tuning/episodes/_phantom2_*). Then: python results/rate_s26/tuning/summary.py results/motion2_s27/tuning
cd "$(dirname "$0")/../../.."
P=results/track_s23/tuning/pair.sh; R=results/rate_s26/tuning/rate.py; D=results/motion2_s27/tuning/episodes
for policy in "$@"; do
  for cell in "phantom2 moved" "phantom2 interference-moved" "phantom3 interference-moved"; do
    for s in 9000 9030; do bash $P "{\"policy\": \"$policy\"}" $cell $s $D $R; done  # $cell: PHANTOM COND
  done
done
