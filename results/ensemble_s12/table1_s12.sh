#!/bin/bash
# Session 12: Table I (ours) of the shipped ensemble policy, seeds 5000-5029, as for the general policy.
# `--policy ensemble` was session 12's ensemble until session 18 replaced it: to re-run this, check
# out src/sonobot/pretrained/ensemble of commit a445c46 first.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment robustness --trials 30 --policy ensemble --methods ours --out-dir results/robustness_ensemble --cache-dir runs/robustness
