#!/bin/bash
# Session 27: the 30-round warm start of run.sh (runs/general_2x_v2_r30) does not finish within the session on this VM
# (its rounds take about 1.6 times as long as session 17's), so this finishes a 20-round warm start from it: rounds
# 0-20 of a 30-round warm start are those of a 20-round one (results/dagger30_s16/run.sh). It waits until run.sh's
# progress.json says 21 rounds done, copies that warm start (runs/m2_ws21), stops run.sh, and finishes the 20-round
# run from the copy (runs/general_2x_v2_r20, common.sh's from_warm_start).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
R30=runs/general_2x_v2_r30 R=runs/general_2x_v2_r20 WS=runs/m2_ws21
if [ ! -f $WS/progress.json ]; then
  until python -c "import json, sys; sys.exit(json.load(open('$R30/warm_start/progress.json'))['rounds_done'] < 21)" 2>/dev/null; do sleep 10; done
  cp -a $R30/warm_start $WS.partial && mv $WS.partial $WS
  pkill -f "run-dir $R30" || true
fi
from_warm_start $R30 $R 20 $WS
general_2x $R 0 20 results/motion2_s27/bc_seed0_r20.json
echo "motion2_s27 r20.sh done $(date)"
