#!/bin/bash
# Session 11: ship the rebuilt runs/ours_search20 as --policy general and measure its Table I (ours).
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
cp runs/ours_search20/checkpoints/step_0/{model.zip,vecnormalize.pkl,run.json,sr.pt} src/sonobot/pretrained/general/
T=(experiment robustness --trials 30 --cache-dir runs/robustness --policy general --methods ours)
sonobot "${T[@]}" --phantoms phantom1 phantom2 --out-dir runs/table1_a > runs/table1_a.log 2>&1 &
sonobot "${T[@]}" --phantoms phantom3 spine --out-dir runs/table1_b > runs/table1_b.log 2>&1 &
wait
sonobot "${T[@]}" --out-dir results/robustness_general
echo "table1 done $(date)"
