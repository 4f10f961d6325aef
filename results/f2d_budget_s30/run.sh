#!/bin/bash
# Session 30: the reward of the policy each F2D and D2F run has reached at every 5k-step budget (its checkpoint, 10
# deterministic episodes from seed 1000), on the eight seeds per arm of results/f2d_vs_d2f_s26/run.sh 100000 8 (which
# this command finishes first if a run is short of 100k: same options). The evaluations are cached in the run
# directories, so a re-run picks up where it stopped; warm.py fills them ahead in a second process. Then budget.py.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment f2d-vs-d2f --steps 100000 --seeds 8 --episodes 10 --checkpoint-every 5000 \
    --sr src/sonobot/pretrained/sr.pt --root runs/f2d_vs_d2f_s26 --out-dir results/f2d_budget_s30 --budget-episodes 10
python results/f2d_budget_s30/budget.py results/f2d_budget_s30 > results/f2d_budget_s30/budget.md
