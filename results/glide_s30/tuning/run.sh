#!/bin/bash
# Session 30: the glide (glide.py) on the three weakest cells' 180 tuning episodes (seeds 9000-9059), as the
# explorations of sessions 28-29: blocks of 30 through results/track_s23/tuning/pair.sh (weak.sh there), then summary.py.
settings="${1:-{\"above\": 0.7, \"after_s\": 0.5, \"release\": 0.4\}}"
bash "$(dirname "$0")/../../track_s23/tuning/weak.sh" "$settings" results/glide_s30/tuning results/glide_s30/tuning/glide.py
