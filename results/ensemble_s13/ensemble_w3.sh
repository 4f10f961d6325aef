#!/bin/bash
# Session 13: the shipped ensemble extended by the weak-cell fine-tune (runs/general_weak_seed4,
# results/general_dagger_nodemo/run_weak_s13.sh): the mean of three; Table I on seeds 5000-5029
# and 6000-6029 (in parallel, niced). Re-run to resume (cells are cached).
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
[ -e runs/ensemble_w3/ensemble.json ] || sonobot ensemble ensemble runs/general_weak_seed4/checkpoints/step_0 --out runs/ensemble_w3
T=(experiment robustness --trials 30 --methods ours --cache-dir runs/robustness --policy runs/ensemble_w3)
nice sonobot "${T[@]}" --seed 5000 --out-dir results/ensemble_s13/w3_seed5000 > runs/s13_w3_5000.log 2>&1 &
nice sonobot "${T[@]}" --seed 6000 --out-dir results/ensemble_s13/w3_seed6000 > runs/s13_w3_6000.log 2>&1 &
wait
echo "w3 done $(date)"
