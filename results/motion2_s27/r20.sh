#!/bin/bash
# Session 27: the 30-round warm start of run.sh (runs/general_2x_v2_r30) does not finish within the session on this VM
# (its rounds take about 1.6 times as long as session 17's), so this finishes a 20-round warm start from it: rounds
# 0-20 of a 30-round warm start are those of a 20-round one (results/dagger30_s16/run.sh). It waits until run.sh's
# progress.json says 21 rounds done, copies that warm start (runs/m2_ws21), stops run.sh, and finishes the 20-round
# run from the copy (runs/general_2x_v2_r20: config.json the 30-round run's with 20 rounds and its own folder).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source results/data2x_s15/common.sh
R30=runs/general_2x_v2_r30 R=runs/general_2x_v2_r20 WS=runs/m2_ws21
if [ ! -f $WS/progress.json ]; then
  until python -c "import json, sys; sys.exit(json.load(open('$R30/warm_start/progress.json'))['rounds_done'] < 21)" 2>/dev/null; do sleep 10; done
  cp -a $R30/warm_start $WS.partial && mv $WS.partial $WS
  pkill -f "run-dir $R30" || true
fi
if [ ! -d $R ]; then
  mkdir -p $R
  python - <<PY
import json
c = json.load(open("$R30/config.json"))
c["bc"]["dagger_rounds"], c["run_dir"] = 20, "$R"
json.dump(c, open("$R/config.json", "w"), indent=2)
PY
  cp $R30/sr.pt $R/sr.pt
  cp -a $WS $R/warm_start
fi
general_2x $R 0 20 results/motion2_s27/bc_seed0_r20.json
echo "motion2_s27 r20.sh done $(date)"
