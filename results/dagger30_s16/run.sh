#!/bin/bash
# Session 16: the general policy's warm start on the SR model trained on twice the episodes
# (results/data2x_s15/policy.sh: runs/general_2x) with 30 DAgger rounds instead of 20, i.e. half as
# many again of the policy's own episodes for its reader; then its Table I (ours, 30 trials per
# cell) on seeds 5000-5029 and 6000-6029, each seed set in two halves run side by side.
#
# Rounds 0-20 of a 30-round warm start (the demonstrations, then DAgger rounds 1-20) are those of
# the 20-round one: round k's episodes are seeded by seed + 10000 k and its fit by seed + k, whatever
# the number of rounds. So where a copy of the 20-round run's warm start was taken after its round
# 20 (runs/general_2x_ws21: its runs/general_2x/warm_start, copied once progress.json said 21 rounds
# done, before the run removed it), this run starts from that copy and runs rounds 21-30 only; a
# resumed warm start gives the same policy as one that never stopped. Without the copy it runs all
# 30 rounds.
# Re-run to go on: a stopped warm start resumes at its next round.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
H=results/dagger30_s16
R=runs/general_2x_r30
WS=runs/general_2x_ws21
[ ! -d $R/checkpoints/step_0 ] && [ -f $WS/progress.json ] && from_warm_start runs/general_2x $R 30 $WS
general_2x $R 0 30 $H/bc.json
table1 $R/checkpoints/step_0 $H r30
echo "dagger30 run.sh done $(date)"
