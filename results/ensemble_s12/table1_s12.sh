#!/bin/bash
# Session 12: Table I (ours) of the shipped ensemble policy, seeds 5000-5029, as for the general policy.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment robustness --trials 30 --policy ensemble --methods ours --out-dir results/robustness_ensemble --cache-dir runs/robustness
