#!/bin/bash
# Session 15: the shipped general policy's warm start (src/sonobot/pretrained/general/README.md,
# same options and seed) on the SR model trained on twice the episodes (run.sh: runs/sr_2x), then
# its Table I (ours, 30 trials per cell) on seeds 5000-5029 and 6000-6029, each seed set in two
# halves run side by side (common.sh). Re-run to go on: a stopped warm start resumes at its next round.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
general_2x runs/general_2x 0 20 results/data2x_s15/bc.json
table1 runs/general_2x/checkpoints/step_0 results/data2x_s15 2x
echo "policy.sh done $(date)"
