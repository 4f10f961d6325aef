#!/bin/bash
# The blocks of README.md, each 30 trials in two processes of 15 (../../track_s23/tuning/pair.sh); session 25 ran them
# on this CPU's own kernels (before sonobot.utils.kernels), so rerun all of them, the base included, to compare.
cd "$(dirname "$0")/../../.."
P=results/track_s23/tuning/pair.sh; G=results/flank_s25/tuning/guard.py; D=runs/flank_s25
for mode in '{"kind": "none"}' '{"kind": "guard", "drop": 15, "lift": 0.3}' '{"kind": "guard", "drop": 30, "lift": 0.3}' \
            '{"kind": "climb", "drop": 15, "press": 0.3, "incl": 0.5}' '{"kind": "guard", "drop": 15, "lift": 0.3, "incl": 0.5}'; do
  for s in 9000 9030 9060 9090; do bash $P "$mode" phantom3 interference-moved $s $D $G; done
  for s in 9000 9030; do bash $P "$mode" phantom2 interference-moved $s $D $G; done
done
for mode in '{"kind": "none"}' '{"kind": "guard", "drop": 15, "lift": 0.3}'; do
  for s in 9000 9030; do bash $P "$mode" phantom3 moved $s $D $G; done
done
