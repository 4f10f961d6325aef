#!/bin/bash
# Session 12: the general policy and the mean of general + its fine-tune on fresh seeds
# (6000-6029, every Table I cell), to check the seed-5000 comparison; the two run in parallel.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
ALL=()
for p in phantom1 phantom2 phantom3 spine; do for c in static interference-static moved interference-moved; do ALL+=("$p/$c"); done; done
sonobot experiment robustness --trials 30 --seed 6000 --policy general --methods ours \
    --out-dir results/ensemble_s12/general_seed6000 --cache-dir runs/robustness > runs/fresh_general.log 2>&1 &
python results/ensemble_s12/ensemble_cells.py results/ensemble_s12/mean_seed6000.json --seed 6000 "${ALL[@]}" > runs/fresh_mean.log 2>&1 &
wait
echo "fresh seeds done $(date)"
