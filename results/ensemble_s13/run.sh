#!/bin/bash
# Session 13: the fine-tune without demonstrations (results/general_dagger_nodemo/run_s13.sh,
# seed 3) on fresh seeds, and as an ensemble member: general + it, and the shipped ensemble's
# two members + it; Table I (ours, 30 trials per cell) on seeds 5000-5029 and 6000-6029, two
# runs at a time. Re-run to resume (cells are cached in runs/robustness).
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
results/general_dagger_nodemo/run_s13.sh 3
ND=runs/general_nodemo_seed3/checkpoints/step_0
[ -e runs/ensemble_nd2/ensemble.json ] || sonobot ensemble general $ND --out runs/ensemble_nd2
[ -e runs/ensemble_nd3/ensemble.json ] || sonobot ensemble general runs/general_dagger/checkpoints/step_0 $ND --out runs/ensemble_nd3
T=(experiment robustness --trials 30 --methods ours --cache-dir runs/robustness)
O=results/ensemble_s13
sonobot "${T[@]}" --policy $ND --seed 6000 --out-dir $O/nodemo_seed6000 > runs/s13_nd_6000.log 2>&1 &
sonobot "${T[@]}" --policy runs/ensemble_nd2 --seed 5000 --out-dir $O/nd2_seed5000 > runs/s13_nd2_5000.log 2>&1 &
wait
sonobot "${T[@]}" --policy runs/ensemble_nd2 --seed 6000 --out-dir $O/nd2_seed6000 > runs/s13_nd2_6000.log 2>&1 &
sonobot "${T[@]}" --policy runs/ensemble_nd3 --seed 5000 --out-dir $O/nd3_seed5000 > runs/s13_nd3_5000.log 2>&1 &
wait
sonobot "${T[@]}" --policy runs/ensemble_nd3 --seed 6000 --out-dir $O/nd3_seed6000 > runs/s13_nd3_6000.log 2>&1
echo "session 13 ensembles done $(date)"
