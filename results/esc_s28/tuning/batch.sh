#!/bin/bash
# [SCRIPT=results/esc_s28/tuning/boost.py] batch.sh SETTINGS [CELL...]: esc.py (or SCRIPT) with SETTINGS on tuning
# seeds 9000-9059 of each cell ("PHANTOM COND"; default phantom 2 moved), in blocks of 15, two processes side by side,
# into episodes/. Then python results/rate_s26/tuning/summary.py results/esc_s28/tuning
cd "$(dirname "$0")/../../.."
P=results/track_s23/tuning/pair.sh; R=${SCRIPT:-results/esc_s28/tuning/esc.py}; D=results/esc_s28/tuning/episodes
s="$1"; shift; [ $# -gt 0 ] || set -- "phantom2 moved"
for cell in "$@"; do for s0 in 9000 9030; do bash $P "$s" $cell $s0 $D $R; done; done
