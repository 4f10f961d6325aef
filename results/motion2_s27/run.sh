#!/bin/bash
# Session 27: the first ensemble member's 30-round warm start (seed 0, src/sonobot/pretrained/ensemble/README.md's
# command) run again on the current code, whose phantom motion is version 2 (sonobot.sim.motion, session 24): the
# shipped members were trained on version 1, whose shifts could teleport the phantom. The SR model is the shipped
# ensemble's (src/sonobot/pretrained/ensemble/sr.pt = runs/sr_2x/sr.pt). Re-run to go on: a stopped warm start
# resumes at its next round (results/data2x_s15/common.sh, general_2x).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
SR=src/sonobot/pretrained/ensemble/sr.pt
mkdir -p runs/sr_2x; [ -f runs/sr_2x/sr.pt ] || cp $SR runs/sr_2x/sr.pt
general_2x runs/general_2x_v2_r30 0 30 results/motion2_s27/bc_seed0_r30.json
echo "motion2_s27 run.sh done $(date)"
