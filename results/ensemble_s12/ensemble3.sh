#!/bin/bash
# Session 12: a third member (results/general_dagger/run_s12.sh 2: seed 2) and the mean of the
# three, Table I on seeds 5000-5029 and 6000-6029 (the two in parallel).
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
results/general_dagger/run_s12.sh 2
[ -e runs/ensemble3/ensemble.json ] || sonobot ensemble general runs/general_dagger/checkpoints/step_0 \
    runs/general_dagger_seed2/checkpoints/step_0 --out runs/ensemble3
T=(experiment robustness --trials 30 --policy runs/ensemble3 --methods ours --cache-dir runs/robustness)
sonobot "${T[@]}" --seed 5000 --out-dir results/ensemble_s12/ensemble3_seed5000 > runs/ensemble3_5000.log 2>&1 &
sonobot "${T[@]}" --seed 6000 --out-dir results/ensemble_s12/ensemble3_seed6000 > runs/ensemble3_6000.log 2>&1 &
wait
echo "ensemble3 done $(date)"
